// Direction graph construction, path tracing (vertex-exclusive Dijkstra) and
// the layer distance used by the greedy insertion order.
#include "velum/layout/direction_graph.hpp"
#include "velum/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>
#include <string>

#include "velum/core/errors.hpp"

namespace velum {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQuarter = kPi / 2;

// A resumable Dijkstra on the direction graph that settles at most one node
// per vertex (so every tree path is a simple path in the mesh) and does not
// expand boundary vertices other than the start.
class Search {
public:
  Search(const DirectionGraph& g, const Topology& t, const TraceConstraints& c, int start,
         const std::vector<char>* excluded_vertex)
      : g_(g), t_(t), c_(c), excluded_(excluded_vertex), start_(start) {
    const int n = g.num_nodes();
    dist_.assign(n, kInf);
    parent_.assign(n, -1);
    parent_edge_.assign(n, -1);
    taken_.assign(g.num_vertices, -1);
    dist_[start] = 0;
    heap_.emplace(0.0, start);
  }

  // Pops until a boundary vertex other than the start is settled (returns its
  // node) or the heap is empty (-1). Nodes with key >= limit stay queued.
  int run_to_boundary() {
    while (!heap_.empty()) {
      const int n = pop();
      if (n < 0) continue;
      if (n / 4 != start_ / 4 && is_end(n / 4)) return n;
    }
    return -1;
  }
  // Continues until the smallest key reaches `limit` or the best loop found.
  void run_until(double limit) {
    while (!heap_.empty() && heap_.top().first < std::min(limit, best_loop_)) pop();
  }

  double best_loop() const { return best_loop_; }
  int loop_last() const { return loop_last_; }
  int loop_edge() const { return loop_edge_; }
  double dist(int n) const { return dist_[n]; }
  // Nodes from the start to n.
  std::vector<int> chain(int n) const {
    std::vector<int> out;
    for (int x = n; x >= 0; x = parent_[x]) out.push_back(x);
    std::reverse(out.begin(), out.end());
    return out;
  }
  int parent_edge(int n) const { return parent_edge_[n]; }

private:
  bool node_blocked(int n) const { return !c_.blocked_node.empty() && c_.blocked_node[n]; }
  bool edge_blocked(int e) const { return !c_.blocked_edge.empty() && c_.blocked_edge[e]; }
  bool is_end(int v) const { return t_.boundary_vertex[v] || (!c_.end_vertex.empty() && c_.end_vertex[v]); }

  // Settles the top of the heap; returns the node or -1 when it was stale.
  int pop() {
    const auto [d, n] = heap_.top();
    heap_.pop();
    if (d > dist_[n]) return -1;
    const int v = n / 4;
    if (taken_[v] >= 0) return -1;
    taken_[v] = n;
    if (v != start_ / 4 && is_end(v)) return n;  // paths end at the boundary
    for (const DirectionArc& a : g_.out(n)) {
      if (edge_blocked(a.edge)) continue;
      const int w = a.to / 4;
      const double nd = d + a.cost;
      if (a.to == start_) {
        if (parent_[n] >= 0 && parent_[n] != start_ && a.edge != parent_edge_[n] && nd < best_loop_) {
          best_loop_ = nd;
          loop_last_ = n;
          loop_edge_ = a.edge;
        }
        continue;
      }
      if (taken_[w] >= 0 || node_blocked(a.to)) continue;
      if (excluded_ && (*excluded_)[w]) continue;
      if (nd < dist_[a.to]) {
        dist_[a.to] = nd;
        parent_[a.to] = n;
        parent_edge_[a.to] = a.edge;
        heap_.emplace(nd, a.to);
      }
    }
    return n;
  }

  const DirectionGraph& g_;
  const Topology& t_;
  const TraceConstraints& c_;
  const std::vector<char>* excluded_;
  int start_;
  std::vector<double> dist_;
  std::vector<int> parent_, parent_edge_, taken_;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap_;
  double best_loop_ = kInf;
  int loop_last_ = -1, loop_edge_ = -1;
};

}  // namespace

const char* to_string(TraceStatus s) {
  switch (s) {
    case TraceStatus::ok: return "ok";
    case TraceStatus::seed_blocked: return "seed_blocked";
    case TraceStatus::seed_on_boundary: return "seed_on_boundary";
    case TraceStatus::no_path: return "no_path";
  }
  return "?";
}

DirectionGraph build_direction_graph(const TriMesh& m, const Topology& t, const CrossField& field,
                                     const DirectionGraphOptions& options) {
  const int nv = m.num_vertices(), ne = t.num_edges();
  if (field.e1.rows() != nv || field.e2.rows() != nv || field.normal.rows() != nv || field.theta.size() != nv)
    throw InvalidInputError("build_direction_graph: the field has " + std::to_string(field.e1.rows()) +
                            " frames (e1/e2/normal/theta), the mesh " + std::to_string(nv) + " vertices");
  if (field.matching.size() != ne)
    throw InvalidInputError("build_direction_graph: the field has " + std::to_string(field.matching.size()) +
                            " matchings, the mesh " + std::to_string(ne) + " edges");
  DirectionGraph g;
  g.num_vertices = nv;
  g.matching = field.matching;
  g.edges = t.edges;
  g.offsets.assign(4 * nv + 1, 0);
  std::vector<std::vector<DirectionArc>> per_node(4 * static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    const Vec3 n = field.normal.row(v).transpose(), e1 = field.e1.row(v).transpose(),
               e2 = field.e2.row(v).transpose();
    auto nb = t.neighbors(v);
    auto ve = t.vertex_edges(v);
    for (size_t i = 0; i < nb.size(); ++i) {
      const int w = nb[i], e = ve[i];
      Vec3 d = m.vertex(w) - m.vertex(v);
      const double len = d.norm();
      d -= d.dot(n) * n;
      if (d.norm() < 1e-12 * std::max(len, 1e-300)) continue;
      const double phi = std::atan2(d.dot(e2), d.dot(e1)) - field.theta[v];
      for (int k = 0; k < 4; ++k) {
        const double diff = std::abs(wrap_angle(phi - k * kQuarter));
        if (diff > kQuarter / 2 + 1e-12) continue;
        const double r = diff / (kQuarter / 2);
        const int to = DirectionGraph::node(w, g.transport(e, v, k));
        per_node[DirectionGraph::node(v, k)].push_back({to, e, len * (1.0 + options.angle_penalty * r * r)});
      }
    }
  }
  for (int n = 0; n < 4 * nv; ++n) g.offsets[n + 1] = g.offsets[n] + static_cast<int>(per_node[n].size());
  g.arcs.reserve(g.offsets.back());
  for (auto& list : per_node) g.arcs.insert(g.arcs.end(), list.begin(), list.end());
  return g;
}

TraceResult trace_path(const DirectionGraph& g, const Topology& t, int s, int k, const TraceConstraints& c,
                       const TraceOptions& options) {
  if (s < 0 || s >= g.num_vertices)
    throw InvalidInputError("trace_path: seed vertex " + std::to_string(s) + " out of range");
  if (!c.blocked_node.empty() && static_cast<int>(c.blocked_node.size()) != g.num_nodes())
    throw InvalidInputError("trace_path: blocked_node must have 4#V entries");
  if (!c.blocked_edge.empty() && static_cast<int>(c.blocked_edge.size()) != t.num_edges())
    throw InvalidInputError("trace_path: blocked_edge must have #E entries");
  TraceResult r;
  const int fwd = DirectionGraph::node(s, k), bwd = DirectionGraph::node(s, k + 2);
  if (!c.end_vertex.empty() && static_cast<int>(c.end_vertex.size()) != g.num_vertices)
    throw InvalidInputError("trace_path: end_vertex must have #V entries");
  if (t.boundary_vertex[s] || (!c.end_vertex.empty() && c.end_vertex[s])) {
    r.status = TraceStatus::seed_on_boundary;
    return r;
  }
  if (!c.blocked_node.empty() && (c.blocked_node[fwd] || c.blocked_node[bwd])) {
    r.status = TraceStatus::seed_blocked;
    return r;
  }
  Search forward(g, t, c, fwd, nullptr);
  const int end_f = forward.run_to_boundary();
  double open_cost = kInf;
  std::vector<int> nodes_f, nodes_b;
  int end_b = -1;
  std::optional<Search> backward;
  if (end_f >= 0) {
    nodes_f = forward.chain(end_f);
    std::vector<char> excluded(g.num_vertices, 0);
    for (int n : nodes_f)
      if (n / 4 != s) excluded[n / 4] = 1;
    backward.emplace(g, t, c, bwd, &excluded);
    end_b = backward->run_to_boundary();
    if (end_b >= 0) {
      nodes_b = backward->chain(end_b);
      open_cost = forward.dist(end_f) + backward->dist(end_b);
    }
  }
  if (options.allow_loops) forward.run_until(std::isfinite(open_cost) ? options.loop_bias * open_cost : kInf);
  TracedPath& p = r.path;
  p.seed_vertex = s;
  p.seed_direction = k & 3;
  const bool loop = options.allow_loops && std::isfinite(forward.best_loop()) &&
                    (!std::isfinite(open_cost) || forward.best_loop() <= options.loop_bias * open_cost);
  if (loop) {
    const std::vector<int> nodes = forward.chain(forward.loop_last());
    for (size_t i = 0; i < nodes.size(); ++i) {
      p.vertices.push_back(nodes[i] / 4);
      p.directions.push_back(nodes[i] & 3);
      if (i > 0) p.edges.push_back(forward.parent_edge(nodes[i]));
    }
    p.edges.push_back(forward.loop_edge());
    p.closed = true;
    p.cost = forward.best_loop();
  } else if (std::isfinite(open_cost)) {
    // Backward half reversed (directions turned around), then the forward half.
    for (size_t i = nodes_b.size(); i-- > 1;) {
      p.vertices.push_back(nodes_b[i] / 4);
      p.directions.push_back((nodes_b[i] + 2) & 3);
      p.edges.push_back(backward->parent_edge(nodes_b[i]));
    }
    for (size_t i = 0; i < nodes_f.size(); ++i) {
      p.vertices.push_back(nodes_f[i] / 4);
      p.directions.push_back(nodes_f[i] & 3);
      if (i > 0) p.edges.push_back(forward.parent_edge(nodes_f[i]));
    }
    p.cost = open_cost;
  } else {
    r.status = TraceStatus::no_path;
    r.path = {};
    return r;
  }
  r.status = TraceStatus::ok;
  return r;
}

std::vector<int> field_walk(const DirectionGraph& g, int a, int b, double turn_cost, const std::vector<char>& blocked_edge) {
  if (a < 0 || a >= g.num_vertices || b < 0 || b >= g.num_vertices)
    throw InvalidInputError("field_walk: vertex out of range");
  if (!(turn_cost >= 0)) throw InvalidInputError("field_walk: turn_cost must be >= 0");
  if (a == b) return {a};
  std::vector<double> dist(g.num_nodes(), kInf);
  std::vector<int> parent(g.num_nodes(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (int k = 0; k < 4; ++k) dist[DirectionGraph::node(a, k)] = 0, heap.emplace(0.0, DirectionGraph::node(a, k));
  int end = -1;
  while (!heap.empty()) {
    const auto [d, n] = heap.top();
    heap.pop();
    if (d > dist[n]) continue;
    if (n / 4 == b) {
      end = n;
      break;
    }
    auto relax = [&](int to, double cost) {
      if (d + cost < dist[to]) dist[to] = d + cost, parent[to] = n, heap.emplace(d + cost, to);
    };
    for (const DirectionArc& arc : g.out(n))
      if (blocked_edge.empty() || !blocked_edge[arc.edge]) relax(arc.to, arc.cost);
    relax(DirectionGraph::node(n / 4, (n & 3) + 1), turn_cost);
    relax(DirectionGraph::node(n / 4, (n & 3) + 3), turn_cost);
  }
  if (end < 0) return {};
  std::vector<int> vertices;
  for (int n = end; n >= 0; n = parent[n])
    if (vertices.empty() || vertices.back() != n / 4) vertices.push_back(n / 4);  // a turn stays at its vertex
  std::reverse(vertices.begin(), vertices.end());
  return vertices;
}

std::vector<double> layer_distance(const DirectionGraph& g, const Topology& t, const Eigen::VectorXd& edge_length,
                                   const std::vector<int>& sources) {
  std::vector<double> dist(g.num_nodes(), kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (int n : sources) {
    if (dist[n] > 0) {
      dist[n] = 0;
      heap.emplace(0.0, n);
    }
  }
  while (!heap.empty()) {
    const auto [d, n] = heap.top();
    heap.pop();
    if (d > dist[n]) continue;
    const int v = n / 4, k = n & 3;
    auto nb = t.neighbors(v);
    auto ve = t.vertex_edges(v);
    for (size_t i = 0; i < nb.size(); ++i) {
      const int to = DirectionGraph::node(nb[i], g.transport(ve[i], v, k));
      const double nd = d + edge_length[ve[i]];
      if (nd < dist[to]) {
        dist[to] = nd;
        heap.emplace(nd, to);
      }
    }
  }
  return dist;
}

}  // namespace velum
