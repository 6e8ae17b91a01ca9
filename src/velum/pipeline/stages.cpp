#include "velum/pipeline/stages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/symmetric_field.hpp"
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/mesh/surface.hpp"

namespace velum {


int flip_ears(TriMesh& m) {
  const Topology t = build_topology(m);
  const int nv = m.num_vertices();
  std::vector<int> faces_at(nv, 0);
  for (int v = 0; v < nv; ++v) faces_at[v] = static_cast<int>(t.vertex_faces(v).size());
  std::vector<char> touched(m.num_faces(), 0);
  auto normal = [&](int a, int b, int c) -> Vec3 {
    return (m.V.row(b) - m.V.row(a)).cross(m.V.row(c) - m.V.row(a)).transpose();
  };
  int flipped = 0;
  for (const auto& loop : t.boundary_loops)
    for (const int v : loop) {
      if (faces_at[v] != 1) continue;
      const int f = t.vertex_faces(v)[0];
      if (touched[f]) continue;
      int k = 0;
      while (m.F(f, k) != v) ++k;
      const int a = m.F(f, (k + 1) % 3), b = m.F(f, (k + 2) % 3);
      // The interior edge a-b and the face g on its other side (b, a, c).
      int e = -1;
      for (const int x : t.vertex_edges(a))
        if (t.edges(x, 0) + t.edges(x, 1) - a == b) e = x;
      if (e < 0) continue;
      const int g = t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
      if (g < 0 || touched[g] || faces_at[a] < 3 || faces_at[b] < 3) continue;
      const int c = m.F(g, 0) + m.F(g, 1) + m.F(g, 2) - a - b;
      bool connected = false;
      for (const int x : t.neighbors(c)) connected = connected || x == v;
      if (connected) continue;
      // The new diagonal v-c must keep both triangles on the side of the old pair.
      const Vec3 ref = normal(v, a, b).normalized() + normal(b, a, c).normalized();
      const Vec3 n1 = normal(v, a, c), n2 = normal(v, c, b);
      if (!(n1.dot(ref) > 1e-3 * n1.norm() * ref.norm()) || !(n2.dot(ref) > 1e-3 * n2.norm() * ref.norm())) continue;
      m.F.row(f) << v, a, c;
      m.F.row(g) << v, c, b;
      touched[f] = touched[g] = 1;
      --faces_at[a];
      --faces_at[b];
      ++faces_at[v];
      ++faces_at[c];
      ++flipped;
    }
  return flipped;
}

std::vector<int> ear_tips(const TriMesh& mesh, const Topology& topo) {
  std::vector<int> tips;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (topo.boundary_vertex[v] && topo.vertex_faces(v).size() == 1) tips.push_back(v);
  return tips;
}

MembraneSolver layout_membrane_solver(const TriMesh& target, const Topology& topo, const Layout& layout,
                                      const MembraneOptions& options, const std::vector<int>& extra_candidates) {
  std::vector<int> cand = anchor_candidates(target, topo, layout, options);
  cand.insert(cand.end(), options.required_anchors.begin(), options.required_anchors.end());
  const std::vector<char> side = side_vertices(topo, layout);
  for (const int v : extra_candidates)
    if (v >= 0 && v < target.num_vertices() && side[v]) cand.push_back(v);
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  std::erase_if(cand, [&](int v) {
    return std::binary_search(options.excluded_anchors.begin(), options.excluded_anchors.end(), v);
  });
  return MembraneSolver(target, topo, layout, std::move(cand), options);
}

namespace {

/// Detects the mirror planes on the normalized input and makes the working
/// mesh exactly symmetric about them; without planes, or when no symmetric
/// manifold can be made, the mesh stays and s.symmetry stays null.
void make_working_symmetric(PreparedSurface& s, WorkingMeshResult& wm, const DesignParams& params,
                            const ProgressFn& progress) {
  SymmetryOptions so = params.symmetry;
  so.threads = params.threads;
  if (so.mode == SymmetryMode::Planes)  // user planes are in input units
    for (SymmetryPlane& pl : so.planes) {
      const double len = pl.normal.norm();
      if (!(len > 0) || !std::isfinite(len)) break;  // detect_symmetry names the bad plane
      pl.normal /= len;
      pl.offset = (pl.offset / len - pl.normal.dot(s.centre.transpose())) / s.diag;
    }
  if (progress && so.mode != SymmetryMode::None) progress("symmetry", -1, "looking for mirror planes");
  s.symmetry_detection = detect_symmetry(s.input_n, so);
  s.symmetry_message = s.symmetry_detection.message;
  if (s.symmetry_detection.planes.empty()) return;
  try {
    SymmetricMeshOptions mo;
    mo.threads = params.threads;
    SymmetricMesh sm = make_symmetric(wm.mesh, s.symmetry_detection.planes, mo);
    wm.mesh = std::move(sm.mesh);
    s.symmetry_rebuilt = sm.rebuilt;
    s.symmetry_change = sm.max_displacement;
    s.symmetry = std::make_shared<const SymmetryGroup>(std::move(sm.group));
  } catch (const std::exception& e) {
    s.symmetry_message += "; not used: " + std::string(e.what());
    s.symmetry_detection.planes.clear();
    s.symmetry_detection.distance.clear();
    return;
  }
  if (progress) progress("symmetry", -1, s.symmetry_message);
}

}  // namespace

std::vector<SymmetryPlane> planes_to_input(const PreparedSurface& s, const std::vector<SymmetryPlane>& planes) {
  std::vector<SymmetryPlane> out = planes;
  for (SymmetryPlane& p : out) p.offset = p.offset * s.diag + p.normal.dot(s.centre.transpose());
  return out;
}

SymmetryGroup group_to_input(const PreparedSurface& s, const SymmetryGroup& group) {
  SymmetryGroup g = group;
  g.planes = planes_to_input(s, group.planes);
  const Vec3 c = s.centre.transpose();
  for (SymmetryElement& e : g.elements) e.t = s.diag * e.t + c - e.R * c;
  return g;
}

namespace {

// The edges of a vertex chain in order (empty when two consecutive vertices share no edge).
std::vector<int> chain_edges(const std::vector<int>& vertices, const Topology& t) {
  std::vector<int> edges;
  for (size_t i = 0; i + 1 < vertices.size(); ++i) {
    const int e = t.find_edge(vertices[i], vertices[i + 1]);
    if (e < 0) return {};
    edges.push_back(e);
  }
  return edges;
}

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

std::vector<FeatureLine> symmetric_creases(const std::vector<FeatureLine>& creases, const SymmetryGroup& group,
                                           const Topology& topo) {
  std::vector<FeatureLine> out;
  std::vector<char> used(topo.num_edges(), 0);  // edges of the lines kept so far
  std::vector<std::vector<int>> kept;           // their sorted edges
  for (const FeatureLine& c : creases) {
    const std::vector<int> own = sorted(c.edges);
    if (own.empty() || std::find(kept.begin(), kept.end(), own) != kept.end()) continue;  // an image already kept
    // The line and its distinct images; all go in, or none.
    std::vector<FeatureLine> orbit{c};
    std::vector<std::vector<int>> keys{own};
    bool ok = true;
    for (const SymmetryElement& g : group.elements) {
      FeatureLine image = c;
      for (int& v : image.vertices) v = g.vertex[v];
      image.edges = chain_edges(image.vertices, topo);
      ok = !image.edges.empty();
      if (!ok) break;
      const std::vector<int> key = sorted(image.edges);
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
      orbit.push_back(std::move(image));
      keys.push_back(key);
    }
    // The orbit's lines share no edge with each other or with the lines kept.
    std::vector<int> all;
    for (const auto& k : keys) all.insert(all.end(), k.begin(), k.end());
    std::sort(all.begin(), all.end());
    ok = ok && std::adjacent_find(all.begin(), all.end()) == all.end();
    for (int e : all) ok = ok && !used[e];
    if (!ok) continue;
    for (int e : all) used[e] = 1;
    for (size_t i = 0; i < orbit.size(); ++i) {
      kept.push_back(keys[i]);
      out.push_back(std::move(orbit[i]));
    }
  }
  return out;
}

namespace {

// The vertex of m nearest to p (boundary vertices only when on_boundary).
int nearest_vertex(const TriMesh& m, const Topology& t, const Eigen::RowVector3d& p, bool on_boundary) {
  int best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (on_boundary && !t.boundary_vertex[v]) continue;
    const double dv = (m.V.row(v) - p).squaredNorm();
    if (dv < d) d = dv, best = v;
  }
  return best;
}

// The shortest edge path from a to b, a and b included; empty when b is not reached.
std::vector<int> shortest_edge_path(const Topology& t, const Eigen::VectorXd& edge_length, int a, int b) {
  std::vector<double> dist(t.num_vertices, std::numeric_limits<double>::infinity());
  std::vector<int> from(t.num_vertices, -1);
  grow_edge_distance(t, edge_length, a, dist, &from);
  if (!std::isfinite(dist[b])) return {};
  std::vector<int> path{b};
  while (path.back() != a) path.push_back(from[path.back()]);
  std::reverse(path.begin(), path.end());
  return path;
}

// What a turn from one field direction to the other costs a seam along the
// field, as a length on the normalized working mesh (diagonal 1): 5% of the
// diagonal, so that it turns where its points ask for it, not to stay close
// to the straight line.
constexpr double kFieldTurnCost = 0.05;

// The designer's seams on the working mesh (DesignParams::added_seams), with
// their mirror images; throws InvalidInputError naming the seam that cannot be one.
// Drops the symmetry (s.symmetry, with a message) when a seam's images overlap it.
std::vector<FeatureLine> added_seam_lines(PreparedSurface& s, const DesignParams& params) {
  std::vector<FeatureLine> lines;
  const Eigen::VectorXd edge_length = edge_lengths(s.work, s.topo);
  std::unique_ptr<DirectionGraph> graph;  // for the seams along the field
  for (size_t k = 0; k < params.added_seams.size(); ++k) {
    const std::vector<Vec3>& points = params.added_seams[k].points;
    const std::string name = "added seam " + std::to_string(k + 1);
    if (points.size() < 2) throw InvalidInputError(name + ": needs at least 2 points");
    std::vector<int> via;
    for (size_t i = 0; i < points.size(); ++i) {
      const bool end = i == 0 || i + 1 == points.size();
      via.push_back(nearest_vertex(s.work, s.topo, s.to_normalized(points[i]), end));
    }
    FeatureLine line;
    for (size_t i = 0; i + 1 < via.size(); ++i) {
      std::vector<int> part;
      if (params.added_seams[k].along_field) {
        if (!graph) graph = std::make_unique<DirectionGraph>(build_direction_graph(s.work, s.topo, s.field));
        part = field_walk(*graph, via[i], via[i + 1], kFieldTurnCost);
      } else {
        part = shortest_edge_path(s.topo, edge_length, via[i], via[i + 1]);
      }
      if (part.empty()) throw InvalidInputError(name + ": its points are on different parts of the surface");
      line.vertices.insert(line.vertices.end(), part.begin() + (i == 0 ? 0 : 1), part.end());
    }
    std::vector<int> seen = sorted(line.vertices);
    if (line.vertices.size() < 2 || std::adjacent_find(seen.begin(), seen.end()) != seen.end())
      throw InvalidInputError(name + ": its path on the surface passes a vertex twice (or has no length)");
    for (size_t i = 1; i + 1 < line.vertices.size(); ++i)
      if (s.topo.boundary_vertex[line.vertices[i]])
        throw InvalidInputError(name + ": its path touches the boundary between its ends (points nearer the middle?)");
    line.edges = chain_edges(line.vertices, s.topo);
    line.boundary_to_boundary = true;
    lines.push_back(std::move(line));
  }
  if (s.symmetry) {
    std::vector<FeatureLine> images = symmetric_creases(lines, *s.symmetry, s.topo);
    std::vector<char> kept(s.topo.num_edges(), 0);
    for (const FeatureLine& l : images)
      for (const int e : l.edges) kept[e] = 1;
    const bool all_kept = std::all_of(lines.begin(), lines.end(), [&](const FeatureLine& l) {
      return std::all_of(l.edges.begin(), l.edges.end(), [&](int e) { return kept[e] != 0; });
    });
    if (all_kept) return images;
    // A seam whose mirror image overlaps it (drawn across a mirror plane, or
    // along it on a path that is not its own image): the designer's seam wins.
    s.symmetry.reset();
    s.symmetry_message += "; not used: an added seam is not symmetric (its mirror image overlaps it)";
  }
  std::vector<char> used(s.topo.num_edges(), 0);
  for (const FeatureLine& l : lines)
    for (const int e : l.edges) {
      if (used[e]) throw InvalidInputError("the added seams (or their mirror images) share an edge of the surface");
      used[e] = 1;
    }
  return lines;
}

// The working-mesh vertices nearest to the points (input units), with their
// mirror images, sorted and unique.
std::vector<int> nearest_vertices(const PreparedSurface& s, const std::vector<Vec3>& points) {
  std::vector<int> out;
  for (const Vec3& p : points) {
    const int best = nearest_vertex(s.work, s.topo, s.to_normalized(p), false);
    if (s.symmetry) {
      const std::vector<int> orbit = s.symmetry->vertex_orbit(best);
      out.insert(out.end(), orbit.begin(), orbit.end());
    } else {
      out.push_back(best);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The crease lines and the designer's seams of the surface (params), from
// the symmetry as detected; an added seam that is not symmetric drops it.
void add_feature_lines(PreparedSurface& s, const DesignParams& params, const ProgressFn& progress) {
  s.symmetry = s.detected_symmetry;
  s.symmetry_message = s.detected_symmetry_message;
  s.creases.clear();
  s.added_seams.clear();
  if (params.crease_angle_deg > 0) {
    FeatureLineOptions fo;
    fo.min_angle_deg = params.crease_angle_deg;
    s.creases = crease_seams(s.work, s.topo, fo);
    if (s.symmetry) s.creases = symmetric_creases(s.creases, *s.symmetry, s.topo);
    if (progress && !s.creases.empty())
      progress("working", -1, std::to_string(s.creases.size()) + " crease lines over " +
                                  std::to_string(static_cast<int>(params.crease_angle_deg)) +
                                  " deg: seams with ridge or valley cables");
  }
  if (!params.added_seams.empty()) {
    s.added_seams = added_seam_lines(s, params);
    // A crease that shares an edge with an added seam gives way to it.
    std::vector<char> taken(s.topo.num_edges(), 0);
    for (const FeatureLine& l : s.added_seams)
      for (const int e : l.edges) taken[e] = 1;
    std::erase_if(s.creases, [&](const FeatureLine& c) {
      return std::any_of(c.edges.begin(), c.edges.end(), [&](int e) { return taken[e] != 0; });
    });
    if (progress) progress("working", -1, std::to_string(s.added_seams.size()) + " added seams");
  }
}

}  // namespace

bool same_surface_but_seams(const DesignParams& a, const DesignParams& b) {
  DesignParams c = b;
  c.added_seams = a.added_seams;
  return same_prepared_surface(a, c);
}

PreparedSurface with_seams(const PreparedSurface& s, const DesignParams& params) {
  if (!same_surface_but_seams(s.params, params))
    throw InvalidInputError("with_seams: the parameters prepare another surface");
  PreparedSurface out = s;
  out.params = params;
  add_feature_lines(out, params, {});
  return out;
}

bool same_prepared_surface(const DesignParams& a, const DesignParams& b) {
  return a.working == b.working && a.threads == b.threads && a.symmetry == b.symmetry && a.ground == b.ground &&
         a.ground_height == b.ground_height && a.boundary == b.boundary && a.max_masts == b.max_masts &&
         a.crease_angle_deg == b.crease_angle_deg && a.field_alignment == b.field_alignment &&
         a.added_seams == b.added_seams;
}

PreparedSurface prepare_surface(const TriMesh& input, const DesignParams& params, const ProgressFn& progress) {
  if (input.num_faces() == 0) throw InvalidInputError("prepare_surface: the input mesh has no faces");
  PreparedSurface s;
  s.params = params;
  s.diag = bbox_diagonal(input.V);
  if (!(s.diag > 0) || !std::isfinite(s.diag))
    throw InvalidInputError("prepare_surface: the input has a zero or infinite extent");
  s.centre = 0.5 * (input.V.colwise().maxCoeff() + input.V.colwise().minCoeff());
  s.input_n = TriMesh{(input.V.rowwise() - s.centre) / s.diag, input.F};

  auto t = Clock::now();
  if (progress) progress("working", -1, "checking the mesh resolution");
  WorkingMeshOptions wo = params.working;
  wo.distance.threads = params.threads;
  WorkingMeshResult wm = working_mesh(s.input_n, wo);
  s.ears_flipped = flip_ears(wm.mesh);
  make_working_symmetric(s, wm, params, progress);
  Surface surf = make_surface(wm.mesh, "working mesh");
  s.work = std::move(surf.mesh);
  s.topo = std::move(surf.topology);
  s.remeshed = wm.remeshed;
  s.working_reason = wm.reason;
  s.working_distance = wm.distance_to_input.hausdorff;
  if (s.symmetry) {  // made symmetric after the working mesh was measured: measure again
    DistanceOptions dopt = wo.distance;
    s.working_distance = two_sided_distance(s.work, s.input_n, dopt).hausdorff;
  }
  s.time_working_s = seconds_since(t);
  {
    // Supports of the boundary loops: classified on the input (its loop
    // numbers are the user's), carried to the working mesh.
    const Topology input_topo = build_topology(s.input_n);
    MembraneOptions go;
    go.ground = params.ground;
    go.ground_height = s.height_to_normalized(params.ground_height);
    std::vector<char> ground(s.input_n.num_vertices(), 0);
    for (int v : ground_vertices(s.input_n, input_topo, go)) ground[v] = 1;
    if (params.ground == GroundMode::None) ground.clear();
    s.input_loops = classify_loops(s.input_n, input_topo, params.boundary, ground);
    std::vector<LoopSupport> supports;
    for (const BoundaryLoop& b : s.input_loops) supports.push_back(b.support);
    s.loops = transfer_loop_supports(s.input_n, input_topo, supports, s.work, s.topo);
  }
  if (params.max_masts != 0) s.masts = mast_candidates(s.work, s.topo, 0.1, 0.01, params.max_masts);
  if (progress)
    progress("working", -1, wm.reason + " (" + std::to_string(s.work.num_vertices()) + " vertices" +
                                (s.ears_flipped ? ", " + std::to_string(s.ears_flipped) + " ear triangles flipped" : "") +
                                ")");

  t = Clock::now();
  if (progress) progress("field", -1, "curvature-aligned cross field");
  CrossFieldOptions fo;
  fo.alignment = params.field_alignment;
  s.field = compute_cross_field(s.work, s.topo, fo);
  if (s.symmetry) symmetrize_field(s.field, s.work, s.topo, *s.symmetry);
  s.time_field_s = seconds_since(t);
  if (progress) progress("field", -1, std::to_string(s.field.singularities.size()) + " singularities");
  s.detected_symmetry = s.symmetry;
  s.detected_symmetry_message = s.symmetry_message;
  add_feature_lines(s, params, progress);
  return s;
}

std::vector<int> removed_seam_vertices(const PreparedSurface& s, const DesignParams& params) {
  std::vector<int> out = nearest_vertices(s, params.removed_seams);
  const size_t nearest = out.size();
  for (size_t i = 0; i < nearest; ++i)
    for (const int u : s.topo.neighbors(out[i])) out.push_back(u);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::unique_ptr<PathSystem> make_path_system(const PreparedSurface& s, const DesignParams& params) {
  PathSystemOptions po;
  po.num_seeds = params.num_seeds;
  po.seed = params.seed;
  po.symmetry = s.symmetry;
  po.blocked_vertices = removed_seam_vertices(s, params);
  auto ps = std::make_unique<PathSystem>(s.work, s.topo, s.field, po);
  std::vector<std::vector<int>> lines;  // the designer's seams first: they are all accepted
  for (const FeatureLine& f : s.added_seams) lines.push_back(f.vertices);
  for (const FeatureLine& f : s.creases) lines.push_back(f.vertices);
  if (!lines.empty()) ps->insert_features(lines);
  return ps;
}

int insert_through(PathSystem& ps, const std::vector<char>& mask, int max_paths) {
  if (ps.num_paths() >= max_paths) return 0;
  const int before = ps.num_paths();
  InsertResult r = ps.insert_next(mask);
  if (!r.inserted && !mask.empty()) r = ps.insert_next({});
  return ps.num_paths() - before;
}

int repair_topology(PathSystem& ps, int max_paths, const std::function<void(bool)>& on_insert,
                    const std::function<bool()>& stop) {
  int inserted = 0;
  while (!ps.layout().valid && !(stop && stop())) {
    const Layout& layout = ps.layout();
    std::vector<char> not_disk(layout.num_patches(), 0);
    for (int i = 0; i < layout.num_patches(); ++i) not_disk[i] = layout.patches[i].valid() ? 0 : 1;
    const int n = insert_through(ps, not_disk, max_paths);
    inserted += n;
    if (on_insert) on_insert(n > 0);
    if (n == 0) break;
  }
  return inserted;
}

int insert_paths(PathSystem& ps, int extra, const DesignParams& params) {
  int inserted = repair_topology(ps, params.max_paths);
  if (!ps.layout().valid) return inserted;
  for (int i = 0; i < extra; ++i) {
    const int n = insert_through(ps, {}, params.max_paths);
    if (n == 0) break;
    inserted += n;
  }
  return inserted;
}

namespace {

void add_sorted(std::vector<int>& to, const std::vector<int>& more) {
  to.insert(to.end(), more.begin(), more.end());
  std::sort(to.begin(), to.end());
  to.erase(std::unique(to.begin(), to.end()), to.end());
}

}  // namespace

BoundaryConditions boundary_conditions(const PreparedSurface& s, const DesignParams& params) {
  BoundaryConditions bc{s.height_to_normalized(params.ground_height), design_cable_ratio(s, params), s.loops, s.masts,
                        {}, {}, ear_tips(s.work, s.topo), {}};
  if (!s.creases.empty()) {
    MembraneModelOptions mm;
    mm.edges = params.edges;
    mm.loops = bc.loops;
    mm.cable_tension = bc.cable_ratio_n;
    const MembraneModel model = build_membrane_model(s.work, s.topo, mm);
    for (const FeatureLine& f : s.creases) {
      SeamCable c{f.vertices, false, 0.0};
      c.tension = fit_seam_cable_tension(model, s.work, c);
      if (!(c.tension > 0)) continue;
      bc.cable_ends.push_back(c.vertices.front());
      bc.cable_ends.push_back(c.vertices.back());
      bc.seam_cables.push_back(std::move(c));
    }
    std::sort(bc.cable_ends.begin(), bc.cable_ends.end());
    bc.cable_ends.erase(std::unique(bc.cable_ends.begin(), bc.cable_ends.end()), bc.cable_ends.end());
  }
  add_sorted(bc.required_anchors, bc.cable_ends);
  // The designer's edits: pinned anchors are required, removed ones excluded.
  add_sorted(bc.required_anchors, nearest_vertices(s, params.pinned_anchors));
  bc.excluded_anchors = nearest_vertices(s, params.removed_anchors);
  for (const int v : bc.excluded_anchors)
    if (std::binary_search(bc.required_anchors.begin(), bc.required_anchors.end(), v))
      throw InvalidInputError("a removed anchor is at working-mesh vertex " + std::to_string(v) +
                              ", which is pinned or must be an anchor (an edge cable's end or an ear tip)");
  std::erase_if(bc.masts, [&](int v) {
    return std::binary_search(bc.excluded_anchors.begin(), bc.excluded_anchors.end(), v);
  });
  return bc;
}

MembraneOptions membrane_options(const DesignParams& p, double delta, const BoundaryConditions& bc,
                                 std::shared_ptr<const SymmetryGroup> symmetry) {
  MembraneOptions o;
  o.symmetry = std::move(symmetry);
  o.model.edges = p.edges;
  o.model.loops = bc.loops;
  o.model.cable_tension = bc.cable_ratio_n;
  o.model.seam_cables = bc.seam_cables;
  o.required_anchors = bc.required_anchors;
  o.excluded_anchors = bc.excluded_anchors;
  o.masts = bc.masts;
  o.delta_max = delta * p.membrane_share;
  o.w_anchor = p.w_anchor;
  o.solver = p.anchor_solver;
  // The bound is for the final layout only (design() and the stage
  // commands set bound_checks there), not for every layout tried.
  o.anchor_spacing = p.anchor_spacing;
  o.ground = p.ground;
  o.ground_height = bc.ground_height_n;
  // Determinism: the selection stops by its evaluation cap; the clock is a
  // last resort far beyond what the cap takes.
  o.time_limit_s = std::max(30.0, p.time_limit_s);
  if (!p.anchor_descent) o.descent_iterations = 0;
  return o;
}

double fit_cable_ratio(const TriMesh& mesh, const Topology& topo, const std::vector<char>& cable_loop,
                       double corner_deg, double min_ratio, double max_ratio) {
  bool any = false;
  for (size_t l = 0; l < topo.boundary_loops.size(); ++l) any |= cable_loop.empty() || cable_loop[l];
  if (!any) return 0.0;
  const int nv = mesh.num_vertices();
  std::vector<double> angle_sum(nv, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) angle_sum[mesh.F(f, k)] += corner_angle(mesh, f, k);
  const double corner = corner_deg * kPi / 180.0;
  double turning = 0, length = 0;
  for (size_t l = 0; l < topo.boundary_loops.size(); ++l) {
    if (!cable_loop.empty() && !cable_loop[l]) continue;
    const std::vector<int>& loop = topo.boundary_loops[l];
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) {
      const int v = loop[i], a = loop[(i + n - 1) % n], b = loop[(i + 1) % n];
      const double turn = angle_sum[v] - kPi;  // > 0: the boundary bends towards the surface
      if (std::abs(turn) > corner || turn <= 0) continue;
      turning += turn;
      length += 0.5 * ((mesh.V.row(v) - mesh.V.row(a)).norm() + (mesh.V.row(v) - mesh.V.row(b)).norm());
    }
  }
  const double diag = bbox_diagonal(mesh.V);
  if (!(turning > 0) || !(length > 0)) return max_ratio * diag;
  return std::clamp(length / turning, min_ratio * diag, max_ratio * diag);
}

double design_cable_ratio(const PreparedSurface& s, const DesignParams& params) {
  MembraneModelOptions m;
  m.edges = params.edges;
  m.loops = s.loops;
  std::vector<char> cable_loop(s.topo.boundary_loops.size(), 0);
  bool any = false;
  for (size_t l = 0; l < cable_loop.size(); ++l)
    any |= (cable_loop[l] = loop_support(m, static_cast<int>(l)) == LoopSupport::Cable);
  if (!any) return 0.0;
  if (params.cable_tension > 0) return params.cable_tension / params.prestress / s.diag;
  return fit_cable_ratio(s.work, s.topo, cable_loop);
}

DevelopOptions develop_options(const DesignParams& p, const TriMesh& target, double delta,
                               std::shared_ptr<const SymmetryGroup> symmetry) {
  DevelopOptions o;
  o.symmetry = std::move(symmetry);
  o.max_avg_stretch = p.max_avg_stretch;
  o.max_max_stretch = p.max_max_stretch;
  o.threads = p.threads;
  o.tether_centres = target.V;
  o.tether_radius = tether_share * delta * bbox_diagonal(target.V);
  o.smoothness_target = target.V;
  // The target's features are the edges that may become cabled seams.
  if (p.crease_angle_deg > 0) o.smoothness.feature_angle_deg = p.crease_angle_deg;
  o.bending_length = p.bending_length;
  o.bending_smoothing = p.bending_smoothing;
  return o;
}

}  // namespace velum
