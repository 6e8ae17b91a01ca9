// Candidate generation, greedy insertion, removal and re-tracing of paths.
#include "velum/layout/path_system.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Lowers dist from `source` by Dijkstra on the mesh edges.
void grow_vertex_distance(const Topology& t, const Eigen::VectorXd& len, int source, std::vector<double>& dist) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[source] = 0;
  heap.emplace(0.0, source);
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    auto nb = t.neighbors(v);
    auto ve = t.vertex_edges(v);
    for (size_t i = 0; i < nb.size(); ++i) {
      const double nd = d + len[ve[i]];
      if (nd < dist[nb[i]]) {
        dist[nb[i]] = nd;
        heap.emplace(nd, nb[i]);
      }
    }
  }
}

}  // namespace

std::vector<int> farthest_point_vertices(const TriMesh& m, const Topology& t, int count, std::uint64_t seed) {
  const int nv = m.num_vertices();
  std::vector<int> out;
  if (count <= 0 || nv == 0) return out;
  const Eigen::VectorXd len = edge_lengths(m, t);
  std::vector<int> interior;
  for (int v = 0; v < nv; ++v)
    if (!t.boundary_vertex[v]) interior.push_back(v);
  std::vector<double> dist(nv, kInf);
  std::mt19937_64 rng(seed);
  const int first = interior.empty() ? static_cast<int>(rng() % static_cast<std::uint64_t>(nv))
                                     : interior[rng() % interior.size()];
  if (!interior.empty())
    for (int v = 0; v < nv; ++v)
      if (t.boundary_vertex[v] && dist[v] > 0) grow_vertex_distance(t, len, v, dist);
  out.push_back(first);
  grow_vertex_distance(t, len, first, dist);
  while (static_cast<int>(out.size()) < count) {
    int best = -1;
    for (int v = 0; v < nv; ++v)
      if (best < 0 || dist[v] > dist[best]) best = v;
    if (!(dist[best] > 0)) break;
    out.push_back(best);
    grow_vertex_distance(t, len, best, dist);
  }
  return out;
}

PathSystem::PathSystem(const TriMesh& target, const Topology& t, const CrossField& field,
                       const PathSystemOptions& options)
    : target_(target), topo_(t), options_(options) {
  if (options.num_seeds < 1)
    throw InvalidInputError("PathSystem: num_seeds must be >= 1 (got " + std::to_string(options.num_seeds) + ")");
  if (t.num_vertices != target.num_vertices() || t.num_faces != target.num_faces())
    throw InvalidInputError("PathSystem: topology does not belong to the mesh");
  graph_ = build_direction_graph(target_, topo_, field, options_.graph);
  edge_length_ = edge_lengths(target_, topo_);
  distance_cap_ = 10 * std::max(bbox_diagonal(target_.V), 1e-300);
  vertices_ = target_.V;
  seam_.assign(topo_.num_edges(), 0);
  rebuild_constraints();
  // The boundary acts as a path along its own direction: the nodes of a
  // boundary vertex whose arcs follow a boundary edge.
  for (int e = 0; e < topo_.num_edges(); ++e) {
    if (!topo_.is_boundary_edge(e)) continue;
    for (int c = 0; c < 2; ++c) {
      const int a = topo_.edges(e, c);
      for (int k = 0; k < 4; ++k)
        for (const DirectionArc& arc : graph_.out(DirectionGraph::node(a, k)))
          if (arc.edge == e) {
            boundary_sources_.push_back(DirectionGraph::node(a, k));
            boundary_sources_.push_back(DirectionGraph::node(a, k + 2));
          }
    }
  }
  refresh_layout();
  update_distance();
  generate_candidates();
}

void PathSystem::generate_candidates() {
  const std::vector<int> seeds = farthest_point_vertices(target_, topo_, options_.num_seeds, options_.seed);
  for (int s : seeds)
    for (int k = 0; k < 2; ++k) {
      Candidate c;
      c.seed_vertex = s;
      c.direction = k;
      TraceResult r = trace_path(graph_, topo_, s, k, constraints_, options_.trace);
      c.status = r.status;
      c.path = std::move(r.path);
      c.traces = 1;
      candidates_.push_back(std::move(c));
    }
}

void PathSystem::rebuild_constraints() {
  constraints_.blocked_node.assign(graph_.num_nodes(), 0);
  constraints_.blocked_edge.assign(topo_.num_edges(), 0);
  seam_.assign(topo_.num_edges(), 0);
  for (const TracedPath& p : paths_) add_constraints(p);
}

void PathSystem::add_constraints(const TracedPath& p) {
  const int n = p.num_vertices();
  for (int i = 0; i < n; ++i) {
    const int v = p.vertices[i];
    if (!p.closed && (i == 0 || i == n - 1)) {
      for (int k = 0; k < 4; ++k) constraints_.blocked_node[DirectionGraph::node(v, k)] = 1;
    } else {
      constraints_.blocked_node[DirectionGraph::node(v, p.directions[i])] = 1;
      constraints_.blocked_node[DirectionGraph::node(v, p.directions[i] + 2)] = 1;
    }
  }
  for (int e : p.edges) {
    constraints_.blocked_edge[e] = 1;
    seam_[e] = 1;
  }
}

void PathSystem::update_distance() {
  std::vector<int> sources = boundary_sources_;
  for (const TracedPath& p : paths_)
    for (int i = 0; i < p.num_vertices(); ++i) {
      sources.push_back(DirectionGraph::node(p.vertices[i], p.directions[i]));
      sources.push_back(DirectionGraph::node(p.vertices[i], p.directions[i] + 2));
    }
  distance_ = layer_distance(graph_, topo_, edge_length_, sources);
}

void PathSystem::refresh_layout() {
  // Combinatorics and corners from the target; the seam length on the current positions.
  layout_ = extract_layout(target_, topo_, seam_, options_.layout);
  layout_.seam_length = 0;
  for (int e = 0; e < topo_.num_edges(); ++e)
    if (layout_.seam_edge[e]) layout_.seam_length += (vertices_.row(topo_.edges(e, 0)) - vertices_.row(topo_.edges(e, 1))).norm();
}

bool PathSystem::path_blocked(const TracedPath& p) const {
  for (int i = 0; i < p.num_vertices(); ++i)
    if (constraints_.blocked_node[DirectionGraph::node(p.vertices[i], p.directions[i])]) return true;
  for (int e : p.edges)
    if (constraints_.blocked_edge[e]) return true;
  return false;
}

int PathSystem::retrace(bool only_failed) {
  int count = 0;
  for (Candidate& c : candidates_) {
    if (c.inserted_as >= 0 || c.status == TraceStatus::seed_on_boundary) continue;
    const bool stale = only_failed ? c.status != TraceStatus::ok : (c.status == TraceStatus::ok && path_blocked(c.path));
    if (!stale) continue;
    TraceResult r = trace_path(graph_, topo_, c.seed_vertex, c.direction, constraints_, options_.trace);
    c.status = r.status;
    c.path = std::move(r.path);
    ++c.traces;
    ++count;
  }
  return count;
}

InsertResult PathSystem::insert_next(const std::vector<char>& allowed_patches) {
  if (!allowed_patches.empty() && static_cast<int>(allowed_patches.size()) != layout_.num_patches())
    throw InvalidInputError("PathSystem::insert_next: allowed_patches has " + std::to_string(allowed_patches.size()) +
                            " entries, the layout " + std::to_string(layout_.num_patches()) + " patches");
  InsertResult res;
  int best = -1;
  for (int ci = 0; ci < static_cast<int>(candidates_.size()); ++ci) {
    Candidate& c = candidates_[ci];
    if (c.inserted_as >= 0 || c.status != TraceStatus::ok) continue;
    bool through = allowed_patches.empty();
    for (size_t i = 0; i < c.path.edges.size() && !through; ++i)
      through = allowed_patches[layout_.face_patch[topo_.edge_faces(c.path.edges[i], 0)]] != 0;
    if (!through) continue;
    ++res.eligible;
    double sum = 0;
    for (int i = 0; i < c.path.num_vertices(); ++i) {
      const int v = c.path.vertices[i], d = c.path.directions[i];
      sum += std::min({distance_[DirectionGraph::node(v, d)], distance_[DirectionGraph::node(v, d + 2)], distance_cap_});
    }
    c.distance = sum / std::max(1, c.path.num_vertices());
    if (best < 0 || c.distance > candidates_[best].distance) best = ci;
  }
  if (best < 0) {
    for (const Candidate& c : candidates_) res.failed += c.status != TraceStatus::ok;
    return res;
  }
  const TracedPath path = candidates_[best].path;
  res.path = do_insert(path, best, &res.retraced);
  res.inserted = true;
  res.candidate = best;
  res.distance = candidates_[best].distance;
  for (const Candidate& c : candidates_) res.failed += c.status != TraceStatus::ok;
  return res;
}

int PathSystem::insert_path(const TracedPath& p) {
  const int n = p.num_vertices();
  const std::string who = "PathSystem::insert_path: ";
  if (n < 2) throw InvalidInputError(who + "a path needs at least 2 vertices");
  if (static_cast<int>(p.directions.size()) != n)
    throw InvalidInputError(who + "directions must have one entry per vertex");
  if (static_cast<int>(p.edges.size()) != (p.closed ? n : n - 1))
    throw InvalidInputError(who + "wrong number of edges for the vertices");
  std::vector<char> seen(target_.num_vertices(), 0);
  for (int i = 0; i < n; ++i) {
    const int v = p.vertices[i];
    if (v < 0 || v >= target_.num_vertices()) throw InvalidInputError(who + "vertex " + std::to_string(v) + " out of range");
    if (seen[v]) throw InvalidInputError(who + "vertex " + std::to_string(v) + " is used twice");
    seen[v] = 1;
    if (constraints_.blocked_node[DirectionGraph::node(v, p.directions[i])])
      throw InvalidInputError(who + "vertex " + std::to_string(v) + " meets an inserted path tangentially");
  }
  for (int i = 0; i < static_cast<int>(p.edges.size()); ++i) {
    const int e = p.edges[i], a = p.vertices[i], b = p.vertices[(i + 1) % n];
    if (e < 0 || e >= topo_.num_edges() || topo_.find_edge(a, b) != e)
      throw InvalidInputError(who + "edge " + std::to_string(i) + " does not join vertices " + std::to_string(a) +
                              " and " + std::to_string(b));
    if (constraints_.blocked_edge[e]) throw InvalidInputError(who + "edge " + std::to_string(e) + " is on an inserted path");
  }
  return do_insert(p, -1, nullptr);
}

int PathSystem::do_insert(const TracedPath& p, int candidate, int* retraced) {
  const int index = num_paths();
  paths_.push_back(p);
  path_candidate_.push_back(candidate);
  if (candidate >= 0) candidates_[candidate].inserted_as = index;
  add_constraints(p);
  std::vector<char> seen(target_.num_vertices(), 0);
  for (int v : p.vertices) seen[v] = 1;
  refresh_layout();
  if (options_.smooth) {
    // The new path and the paths it crosses; corners (and so crossings) stay fixed.
    std::vector<TracedPath> group{p};
    for (size_t j = 0; j + 1 < paths_.size(); ++j) {
      bool crosses = false;
      for (int v : paths_[j].vertices) crosses = crosses || seen[v];
      if (crosses) group.push_back(paths_[j]);
    }
    SmoothResult s = smooth_paths(target_, topo_, vertices_, group, layout_.corner_vertex, options_.smoothing);
    vertices_ = std::move(s.V);
    // The layout is combinatorial (from the target); only its seam length depends on the positions.
    layout_.seam_length = 0;
    for (int e = 0; e < topo_.num_edges(); ++e)
      if (layout_.seam_edge[e])
        layout_.seam_length += (vertices_.row(topo_.edges(e, 0)) - vertices_.row(topo_.edges(e, 1))).norm();
  }
  update_distance();
  const int n = retrace(false);
  if (retraced) *retraced = n;
  return index;
}

void PathSystem::remove_path(int i) {
  if (i < 0 || i >= num_paths())
    throw InvalidInputError("PathSystem::remove_path: path " + std::to_string(i) + " out of range (" +
                            std::to_string(num_paths()) + " paths)");
  const int cand = path_candidate_[i];
  paths_.erase(paths_.begin() + i);
  path_candidate_.erase(path_candidate_.begin() + i);
  if (cand >= 0) candidates_[cand].inserted_as = -1;
  for (Candidate& c : candidates_)
    if (c.inserted_as > i) --c.inserted_as;
  rebuild_constraints();
  std::vector<char> on_path(target_.num_vertices(), 0);
  for (const TracedPath& p : paths_)
    for (int v : p.vertices) on_path[v] = 1;
  for (int v = 0; v < target_.num_vertices(); ++v)
    if (!on_path[v]) vertices_.row(v) = target_.V.row(v);
  refresh_layout();
  update_distance();
  retrace(true);
}

}  // namespace velum
