// Candidate generation, greedy insertion, removal and re-tracing of paths.
#include "velum/layout/path_system.hpp"

#include <algorithm>
#include <limits>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/field/symmetric_field.hpp"

namespace velum {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// What path p forbids to later ones: its edges, its nodes (both ways), and
/// every node of its open ends.
void block_path_nodes(TraceConstraints& c, const TracedPath& p) {
  const int n = p.num_vertices();
  for (int i = 0; i < n; ++i) {
    const int v = p.vertices[i];
    if (!p.closed && (i == 0 || i == n - 1)) {
      for (int k = 0; k < 4; ++k) c.blocked_node[DirectionGraph::node(v, k)] = 1;
    } else {
      c.blocked_node[DirectionGraph::node(v, p.directions[i])] = 1;
      c.blocked_node[DirectionGraph::node(v, p.directions[i] + 2)] = 1;
    }
  }
  for (int e : p.edges) c.blocked_edge[e] = 1;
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
      if (t.boundary_vertex[v] && dist[v] > 0) grow_edge_distance(t, len, v, dist);
  out.push_back(first);
  grow_edge_distance(t, len, first, dist);
  while (static_cast<int>(out.size()) < count) {
    int best = -1;
    for (int v = 0; v < nv; ++v)
      if (best < 0 || dist[v] > dist[best]) best = v;
    if (!(dist[best] > 0)) break;
    out.push_back(best);
    grow_edge_distance(t, len, best, dist);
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
  if (symmetric()) {
    for (const auto& g : options_.symmetry->elements) {
      if (static_cast<int>(g.vertex.size()) != target.num_vertices())
        throw InvalidInputError("PathSystem: the symmetry maps do not belong to the mesh");
      mirror_dir_.push_back(mirror_directions(field, g));
    }
  }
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
  std::vector<int> seeds = farthest_point_vertices(target_, topo_, options_.num_seeds, options_.seed);
  if (symmetric()) {
    // Seeds on the mirror planes too: their paths along a plane are their own
    // images, and those across it become symmetric at the seed.
    const SymmetryGroup& s = *options_.symmetry;
    const int per_plane = std::max(2, options_.num_seeds / 4);
    for (int pl = 0; pl < static_cast<int>(s.planes.size()); ++pl) {
      std::vector<int> on;
      for (int v = 0; v < target_.num_vertices(); ++v)
        if (s.elements[pl].vertex[v] == v && !topo_.boundary_vertex[v]) on.push_back(v);
      std::vector<double> dist(on.size(), kInf);
      for (int k = 0; k < per_plane && !on.empty(); ++k) {
        size_t pick = 0;  // the first, then the farthest from those picked
        if (k > 0)
          for (size_t i = 1; i < on.size(); ++i)
            if (dist[i] > dist[pick]) pick = i;
        if (k > 0 && !(dist[pick] > 0)) break;
        if (std::find(seeds.begin(), seeds.end(), on[pick]) == seeds.end()) seeds.push_back(on[pick]);
        for (size_t i = 0; i < on.size(); ++i)
          dist[i] = std::min(dist[i], (target_.V.row(on[i]) - target_.V.row(on[pick])).norm());
      }
    }
  }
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
  constraints_.end_vertex = feature_vertex_;
  for (const int v : options_.blocked_vertices)
    if (v >= 0 && v < target_.num_vertices())
      for (int k = 0; k < 4; ++k) constraints_.blocked_node[DirectionGraph::node(v, k)] = 1;
  for (const TracedPath& p : paths_) add_constraints(p);
}

void PathSystem::add_constraints(const TracedPath& p) {
  block_path_nodes(constraints_, p);
  for (int e : p.edges) seam_[e] = 1;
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

int PathSystem::retrace(Stale which) {
  int count = 0;
  for (Candidate& c : candidates_) {
    if (c.inserted_as >= 0 || c.status == TraceStatus::seed_on_boundary) continue;
    const bool stale = which == Stale::all      ? true
                       : which == Stale::failed ? c.status != TraceStatus::ok
                                                : c.status == TraceStatus::ok && path_blocked(c.path);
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
  std::vector<std::pair<double, int>> eligible;  // (-distance, candidate): farthest first, ties by index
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
    eligible.emplace_back(-c.distance, ci);
  }
  std::stable_sort(eligible.begin(), eligible.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  // Without symmetry the farthest candidate; with it, the farthest whose orbit keeps the rules.
  int best = -1;
  std::vector<TracedPath> orbit;
  for (const auto& [neg, ci] : eligible) {
    orbit = symmetric() ? symmetric_orbit(candidates_[ci].path) : std::vector<TracedPath>{candidates_[ci].path};
    if (!orbit.empty()) {
      best = ci;
      break;
    }
  }
  if (best < 0) {
    for (const Candidate& c : candidates_) res.failed += c.status != TraceStatus::ok;
    return res;
  }
  const int id = next_orbit_++;
  for (size_t k = 0; k < orbit.size(); ++k) {
    const int index = do_insert(orbit[k], k == 0 ? best : -1, id, k + 1 == orbit.size(), &res.retraced);
    if (k == 0) res.path = index;
  }
  res.inserted = true;
  res.candidate = best;
  res.distance = candidates_[best].distance;
  for (const Candidate& c : candidates_) res.failed += c.status != TraceStatus::ok;
  return res;
}

std::string PathSystem::conflict(const TracedPath& p, const TraceConstraints& c, bool across_features) const {
  const int n = p.num_vertices();
  if (n < 2) return "a path needs at least 2 vertices";
  if (static_cast<int>(p.directions.size()) != n) return "directions must have one entry per vertex";
  if (static_cast<int>(p.edges.size()) != (p.closed ? n : n - 1)) return "wrong number of edges for the vertices";
  std::vector<char> seen(target_.num_vertices(), 0);
  for (int i = 0; i < n; ++i) {
    const int v = p.vertices[i];
    if (v < 0 || v >= target_.num_vertices()) return "vertex " + std::to_string(v) + " out of range";
    if (seen[v]) return "vertex " + std::to_string(v) + " is used twice";
    seen[v] = 1;
    if (p.directions[i] < 0 || p.directions[i] > 3) return "direction at vertex " + std::to_string(v) + " not in 0..3";
    if (across_features && feature_vertex_[v]) continue;  // a feature line may be met at any angle
    if (c.blocked_node[DirectionGraph::node(v, p.directions[i])])
      return "vertex " + std::to_string(v) + " meets an inserted path tangentially";
  }
  for (int i = 0; i < static_cast<int>(p.edges.size()); ++i) {
    const int e = p.edges[i], a = p.vertices[i], b = p.vertices[(i + 1) % n];
    if (e < 0 || e >= topo_.num_edges() || topo_.find_edge(a, b) != e)
      return "edge " + std::to_string(i) + " does not join vertices " + std::to_string(a) + " and " + std::to_string(b);
    if (c.blocked_edge[e]) return "edge " + std::to_string(e) + " is on an inserted path";
  }
  return {};
}

int PathSystem::insert_features(const std::vector<std::vector<int>>& lines) {
  if (!paths_.empty())
    throw InvalidInputError("PathSystem::insert_features: feature lines go in before any other path");
  std::vector<TracedPath> accepted;
  std::vector<char> used_edge(topo_.num_edges(), 0);
  for (const std::vector<int>& line : lines) {
    const int n = static_cast<int>(line.size());
    if (n < 2 || !topo_.boundary_vertex[line.front()] || !topo_.boundary_vertex[line.back()]) continue;
    TracedPath p;
    p.vertices = line;
    bool ok = true;
    std::vector<char> seen(target_.num_vertices(), 0);
    for (int i = 0; i < n && ok; ++i) {
      const int v = line[i];
      ok = v >= 0 && v < target_.num_vertices() && !seen[v];
      if (!ok) break;
      seen[v] = 1;
      if (i + 1 == n) break;
      const int e = topo_.find_edge(v, line[i + 1]);
      ok = e >= 0 && !used_edge[e];
      if (!ok) break;
      p.edges.push_back(e);
      // The direction at v whose arc along e is cheapest (nearest the edge).
      int best = -1;
      double cost = 0;
      for (int k = 0; k < 4; ++k)
        for (const DirectionArc& a : graph_.out(DirectionGraph::node(v, k)))
          if (a.edge == e && (best < 0 || a.cost < cost)) {
            best = k;
            cost = a.cost;
          }
      p.directions.push_back(best < 0 ? 0 : best);
    }
    if (!ok) continue;
    // The last vertex: the direction of arrival continued.
    p.directions.push_back(graph_.transport(p.edges.back(), line[n - 2], p.directions.back()));
    for (int e : p.edges) used_edge[e] = 1;
    accepted.push_back(std::move(p));
  }
  if (accepted.empty()) return 0;
  feature_vertex_.assign(target_.num_vertices(), 0);
  for (const TracedPath& p : accepted)
    for (int v : p.vertices) feature_vertex_[v] = 1;
  num_features_ = static_cast<int>(accepted.size());
  constraints_.end_vertex = feature_vertex_;  // later paths end at them as at the boundary
  const int id = next_orbit_++;
  for (size_t k = 0; k < accepted.size(); ++k) do_insert(accepted[k], -1, id, k + 1 == accepted.size(), nullptr);
  retrace(Stale::all);  // every candidate now ends where it first meets a feature line
  return num_features_;
}

int PathSystem::insert_path(const TracedPath& p) {
  const std::string why = conflict(p, constraints_);
  if (!why.empty()) throw InvalidInputError("PathSystem::insert_path: " + why);
  return do_insert(p, -1, next_orbit_++, true, nullptr);
}

void PathSystem::insert_orbit(const std::vector<TracedPath>& paths, bool across_features) {
  if (paths.empty()) return;
  TraceConstraints c = constraints_;
  for (const TracedPath& p : paths) {
    const std::string why = conflict(p, c, across_features);
    if (!why.empty()) throw InvalidInputError("PathSystem::insert_orbit: " + why);
    block_path_nodes(c, p);
  }
  const int id = next_orbit_++;
  for (size_t k = 0; k < paths.size(); ++k) do_insert(paths[k], -1, id, k + 1 == paths.size(), nullptr);
}

std::vector<TracedPath> PathSystem::remove_orbit(int i) {
  if (i < 0 || i >= num_paths())
    throw InvalidInputError("PathSystem::remove_orbit: path " + std::to_string(i) + " out of range (" +
                            std::to_string(num_paths()) + " paths)");
  const int id = path_orbit_[i];
  std::vector<TracedPath> removed;
  for (int j = 0; j < num_paths(); ++j)
    if (path_orbit_[j] == id) removed.push_back(paths_[j]);
  for (int j = num_paths(); j-- > 0;)
    if (path_orbit_[j] == id) remove_path(j);
  return removed;
}

TracedPath PathSystem::mirror_path(const TracedPath& p, int element) const {
  if (!symmetric() || element < 0 || element >= static_cast<int>(options_.symmetry->elements.size()))
    throw InvalidInputError("PathSystem::mirror_path: no symmetry element " + std::to_string(element));
  const SymmetryElement& g = options_.symmetry->elements[element];
  const std::vector<int>& dir = mirror_dir_[element];
  TracedPath q = p;
  for (int i = 0; i < p.num_vertices(); ++i) {
    q.vertices[i] = g.vertex[p.vertices[i]];
    q.directions[i] = dir[4 * p.vertices[i] + p.directions[i]];
  }
  const int n = q.num_vertices();
  for (size_t i = 0; i < q.edges.size(); ++i) q.edges[i] = topo_.find_edge(q.vertices[i], q.vertices[(i + 1) % n]);
  if (p.seed_vertex >= 0) q.seed_vertex = g.vertex[p.seed_vertex];
  return q;
}

namespace {
std::vector<int> sorted_edges(const TracedPath& p) {
  std::vector<int> e = p.edges;
  std::sort(e.begin(), e.end());
  return e;
}
}  // namespace

void PathSystem::make_symmetric_across(TracedPath& p, int plane) const {
  // The mesh is exactly symmetric, so no edge crosses a mirror plane: a path
  // changes sides at vertices on it. Keep the part on one side and close it
  // with its mirror image: one crossing (open path) or two (closed loop).
  // Otherwise (or when neither half gives an admissible path) p stays: its
  // mirror image is then a second path of the orbit, which may cross it
  // orthogonally on the plane.
  const SymmetryElement& g = options_.symmetry->elements[plane];
  const std::vector<int>& dir = mirror_dir_[plane];
  const int n = p.num_vertices();
  std::vector<int> on;
  for (int i = 0; i < n; ++i)
    if (g.vertex[p.vertices[i]] == p.vertices[i]) on.push_back(i);
  if (on.empty() || static_cast<int>(on.size()) == n) return;  // off the plane, or along it (its own image)
  // Half paths as index sequences from a crossing.
  std::vector<std::vector<int>> halves;
  if (!p.closed && on.size() == 1 && on[0] > 0 && on[0] < n - 1) {
    std::vector<int> a, b;
    for (int i = on[0]; i < n; ++i) a.push_back(i);
    for (int i = on[0]; i >= 0; --i) b.push_back(i);
    halves = {a, b};
  } else if (p.closed && on.size() == 2) {
    std::vector<int> a, b;
    for (int i = on[0]; i != on[1]; i = (i + 1) % n) a.push_back(i);
    a.push_back(on[1]);
    for (int i = on[0]; i != on[1]; i = (i + n - 1) % n) b.push_back(i);
    b.push_back(on[1]);
    halves = {a, b};
  } else {
    return;
  }
  if (halves[1].size() > halves[0].size()) std::swap(halves[0], halves[1]);  // the longer half first
  for (const auto& h : halves) {
    // q = image of h reversed (without the crossing), then h; for a loop the
    // far crossing closes it.
    TracedPath q;
    q.closed = p.closed;
    q.seed_vertex = p.seed_vertex;
    q.seed_direction = p.seed_direction;
    const int m = static_cast<int>(h.size());
    const int last_image = p.closed ? 1 : 0;  // loop: the far crossing is h.back(), kept once
    for (int k = m - 1 - last_image; k >= 1; --k) {
      const int i = h[k];
      q.vertices.push_back(g.vertex[p.vertices[i]]);
      q.directions.push_back(dir[4 * p.vertices[i] + p.directions[i]]);
    }
    bool ok = true;
    for (int k = 0; k < m; ++k) {
      const int i = h[k];
      // At a crossing the mirror must run along the same line.
      if ((k == 0 || (p.closed && k == m - 1)) && (dir[4 * p.vertices[i] + p.directions[i]] - p.directions[i] + 4) % 2 != 0)
        ok = false;
      q.vertices.push_back(p.vertices[i]);
      q.directions.push_back(p.directions[i]);
    }
    if (!ok) continue;
    const int nq = q.num_vertices();
    for (int i = 0; i < (q.closed ? nq : nq - 1); ++i) q.edges.push_back(topo_.find_edge(q.vertices[i], q.vertices[(i + 1) % nq]));
    if (conflict(q, constraints_).empty()) {
      p = std::move(q);
      return;
    }
  }
}

std::vector<TracedPath> PathSystem::symmetric_orbit(const TracedPath& path) const {
  TracedPath p = path;
  const SymmetryGroup& s = *options_.symmetry;
  for (int plane = 0; plane < static_cast<int>(s.planes.size()); ++plane) make_symmetric_across(p, plane);
  std::vector<TracedPath> orbit{p};
  std::vector<std::vector<int>> seen{sorted_edges(p)};
  for (int e = 0; e < static_cast<int>(s.elements.size()); ++e) {
    TracedPath q = mirror_path(p, e);
    std::vector<int> key = sorted_edges(q);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(std::move(key));
    orbit.push_back(std::move(q));
  }
  TraceConstraints c = constraints_;
  for (const TracedPath& q : orbit) {
    if (!conflict(q, c).empty()) return {};
    block_path_nodes(c, q);
  }
  return orbit;
}

void PathSystem::symmetrize_positions() {
  if (!symmetric()) return;
  vertices_ = options_.symmetry->symmetrize(vertices_);
  layout_.seam_length = 0;
  for (int e = 0; e < topo_.num_edges(); ++e)
    if (layout_.seam_edge[e])
      layout_.seam_length += (vertices_.row(topo_.edges(e, 0)) - vertices_.row(topo_.edges(e, 1))).norm();
}

int PathSystem::do_insert(const TracedPath& p, int candidate, int orbit, bool finish, int* retraced) {
  const int index = num_paths();
  paths_.push_back(p);
  path_candidate_.push_back(candidate);
  path_orbit_.push_back(orbit);
  if (candidate >= 0) candidates_[candidate].inserted_as = index;
  add_constraints(p);
  std::vector<char> seen(target_.num_vertices(), 0);
  for (int v : p.vertices) seen[v] = 1;
  refresh_layout();
  if (options_.smooth && !is_feature(index)) {
    // The new path and the paths it crosses; corners (and so crossings) stay fixed.
    // Feature lines neither move nor let their vertices move.
    std::vector<TracedPath> group{p};
    for (size_t j = 0; j + 1 < paths_.size(); ++j) {
      if (is_feature(static_cast<int>(j))) continue;
      bool crosses = false;
      for (int v : paths_[j].vertices) crosses = crosses || seen[v];
      if (crosses) group.push_back(paths_[j]);
    }
    std::vector<char> fixed = layout_.corner_vertex;
    if (!feature_vertex_.empty())
      for (size_t v = 0; v < fixed.size(); ++v) fixed[v] = fixed[v] || feature_vertex_[v];
    SmoothResult s = smooth_paths(target_, topo_, vertices_, group, fixed, options_.smoothing);
    vertices_ = std::move(s.V);
    // The layout is combinatorial (from the target); only its seam length depends on the positions.
    layout_.seam_length = 0;
    for (int e = 0; e < topo_.num_edges(); ++e)
      if (layout_.seam_edge[e])
        layout_.seam_length += (vertices_.row(topo_.edges(e, 0)) - vertices_.row(topo_.edges(e, 1))).norm();
  }
  if (!finish) return index;  // more paths of the orbit follow
  symmetrize_positions();
  update_distance();
  const int n = retrace(Stale::blocked);
  if (retraced) *retraced += n;
  return index;
}

void PathSystem::remove_path(int i) {
  if (i < 0 || i >= num_paths())
    throw InvalidInputError("PathSystem::remove_path: path " + std::to_string(i) + " out of range (" +
                            std::to_string(num_paths()) + " paths)");
  const int cand = path_candidate_[i];
  if (is_feature(i)) {  // the other feature lines keep their vertices
    std::fill(feature_vertex_.begin(), feature_vertex_.end(), 0);
    for (int j = 0; j < num_features_; ++j)
      if (j != i)
        for (int v : paths_[j].vertices) feature_vertex_[v] = 1;
    --num_features_;
    if (num_features_ == 0) feature_vertex_.clear();
  }
  paths_.erase(paths_.begin() + i);
  path_candidate_.erase(path_candidate_.begin() + i);
  path_orbit_.erase(path_orbit_.begin() + i);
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
  retrace(Stale::failed);
}

}  // namespace velum
