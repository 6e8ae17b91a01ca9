#pragma once
// The state of the path insertion loop (paper section 5, "Path Insertion",
// "Path Smoothing", "Layout Updating", "Final Path Layout Simplification";
// DESIGN.md "DirectionGraph and paths").
//
// A PathSystem owns the direction graph of a cross field, the candidate paths
// (traced once from farthest-point seeds, re-traced only when an insertion
// blocks them), the inserted paths with what they block, the smoothed vertex
// positions and the current layout. The pipeline drives it:
//
//   PathSystem ps(surface.mesh, surface.topology, field);
//   while (...) {
//     InsertResult r = ps.insert_next(unresolved);  // unresolved: #patches of ps.layout()
//     if (!r.inserted) break;                        // nothing left to insert there
//     ... evaluate ps.layout(), ps.smoothed_mesh() ...
//   }
//   for (int i = ps.num_paths(); i-- > 0;) { ps.remove_path(i); if (!ok) ps.insert_path(saved); }
//
// Rules enforced on every path (candidate or given): it is simple, it only
// crosses inserted paths orthogonally (at a vertex where an inserted path
// runs in direction k it may only use k+-1), never shares an edge with one,
// and never touches the boundary end of an inserted path. Feature lines
// (insert_features, e.g. creases) go in first and are the exception: they
// may cross each other at any angle, and every later path ends where it
// meets one, as at the boundary.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/symmetry.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/layout/direction_graph.hpp"
#include "velum/layout/layout.hpp"
#include "velum/layout/smooth_paths.hpp"

namespace velum {

struct PathSystemOptions {
  /// Farthest-point seed vertices; each gives two candidates (directions 0 and 1).
  int num_seeds = 40;
  /// Chooses the first seed; the others follow by farthest-point sampling from it and the boundary.
  std::uint64_t seed = 1;
  DirectionGraphOptions graph;
  TraceOptions trace;
  LayoutOptions layout;
  /// Smooth every inserted path (and the paths it crosses) after insertion.
  bool smooth = true;
  SmoothOptions smoothing;
  /// Mirror symmetry of the target (its maps, core/symmetry.hpp; null or
  /// empty = none). Then every insertion is an orbit: the chosen path made
  /// symmetric where it meets a mirror plane, plus its distinct images; a
  /// candidate whose orbit breaks the rules is skipped. The field should be
  /// symmetric too (symmetrize_field).
  std::shared_ptr<const SymmetryGroup> symmetry;
  /// Vertices no path may pass through (every node blocked), e.g. where the
  /// designer took a seam out; feature lines are not checked against them.
  std::vector<int> blocked_vertices;
};

/// A candidate path: where it was traced from, its status and its current path.
struct Candidate {
  int seed_vertex = -1;
  int direction = 0;                 ///< 0 or 1 (traced both ways: k and k+2)
  TraceStatus status = TraceStatus::no_path;
  TracedPath path;                   ///< valid when status == ok
  double distance = 0;               ///< average layer distance of its nodes to inserted paths and boundary
  int traces = 0;                    ///< how often it was traced (1 + re-traces)
  int inserted_as = -1;              ///< index in paths() while inserted, else -1
};

struct InsertResult {
  bool inserted = false;
  int path = -1;          ///< index of the new path in paths()
  int candidate = -1;     ///< index in candidates()
  double distance = 0;    ///< its average distance (mesh units)
  int eligible = 0;       ///< traced candidates through an allowed patch
  int retraced = 0;       ///< candidates re-traced because this insertion blocked them
  int failed = 0;         ///< candidates that cannot be traced any more (status != ok)
};

class PathSystem {
public:
  /// target: the surface the paths are traced on and projected back to
  /// (copied, with t); field: #V frames, #E matchings. Generates and traces
  /// the candidates. Throws InvalidInputError for a field of the wrong size
  /// or num_seeds < 1.
  PathSystem(const TriMesh& target, const Topology& t, const CrossField& field, const PathSystemOptions& options = {});

  /// Inserts the candidate farthest (average layer distance) from the inserted
  /// paths and the boundary among those passing through a patch p with
  /// allowed_patches[p] (patch ids of layout(); empty = all patches). Then
  /// smooths, re-extracts the layout and re-traces blocked candidates.
  InsertResult insert_next(const std::vector<char>& allowed_patches = {});
  /// Inserts feature lines (e.g. creases: open chains of vertices joined by
  /// edges, both ends on the boundary) as paths ahead of every other, all in
  /// one orbit. Unlike other paths they may cross each other at any angle;
  /// they are never smoothed, and keep their vertices in place when later
  /// paths are smoothed. At each vertex a line takes the field direction
  /// nearest its edge. A line that does not join two boundary vertices, is
  /// not simple, or shares an edge with an earlier line is skipped. Call it
  /// before any other insertion (else InvalidInputError). Returns the lines
  /// inserted, as paths 0 .. num_features() - 1.
  int insert_features(const std::vector<std::vector<int>>& lines);
  /// The paths that are feature lines (insert_features): the first ones.
  int num_features() const { return num_features_; }
  bool is_feature(int path) const { return path >= 0 && path < num_features_; }
  /// Inserts a given path (e.g. one removed before) as an orbit of its own.
  /// Throws InvalidInputError when it breaks the rules above (naming the
  /// vertex or edge). Returns its index.
  int insert_path(const TracedPath& path);
  /// Removes path i (0 <= i < num_paths(), later indices shift down), restores
  /// the positions of vertices no longer on any path, re-extracts the layout
  /// and re-traces candidates that had failed.
  void remove_path(int i);
  /// Removes path i and the other paths of its orbit (its mirror images);
  /// returns them, for insert_orbit.
  std::vector<TracedPath> remove_orbit(int i);
  /// Inserts the given paths as one orbit (all rules checked first; throws
  /// InvalidInputError and inserts nothing when one breaks them). With
  /// across_features they may meet the feature lines at any angle and run on
  /// through them (the paths of a kept layout that a new feature line, a
  /// designer's seam, cuts): at feature vertices the direction rule is not
  /// checked; sharing an edge with one is still refused.
  void insert_orbit(const std::vector<TracedPath>& paths, bool across_features = false);
  /// Orbit id of path i: paths inserted together (a path and its mirror images) share it.
  int path_orbit(int i) const { return path_orbit_.at(i); }
  /// The image of a path under symmetry element `element` (index into
  /// options.symmetry->elements): vertices, directions and edges mapped.
  TracedPath mirror_path(const TracedPath& p, int element) const;

  const Layout& layout() const { return layout_; }
  const std::vector<char>& seam_edges() const { return seam_; }
  const std::vector<TracedPath>& paths() const { return paths_; }
  int num_paths() const { return static_cast<int>(paths_.size()); }
  const std::vector<Candidate>& candidates() const { return candidates_; }
  const DirectionGraph& graph() const { return graph_; }
  /// #V by 3 current positions (target positions moved by smoothing).
  const Eigen::MatrixX3d& vertices() const { return vertices_; }
  /// The target's faces on the current positions.
  TriMesh smoothed_mesh() const { return {vertices_, target_.F}; }
  const TriMesh& target() const { return target_; }
  /// What later paths may not use (4#V nodes, #E edges).
  const TraceConstraints& constraints() const { return constraints_; }

private:
  void generate_candidates();
  void rebuild_constraints();
  void add_constraints(const TracedPath& p);
  std::string conflict(const TracedPath& p, const TraceConstraints& c, bool across_features = false) const;
  bool symmetric() const { return options_.symmetry && !options_.symmetry->empty(); }
  std::vector<TracedPath> symmetric_orbit(const TracedPath& p) const;
  void make_symmetric_across(TracedPath& p, int plane) const;
  void symmetrize_positions();
  void update_distance();
  void refresh_layout();
  bool path_blocked(const TracedPath& p) const;
  /// Which candidates retrace() traces again.
  enum class Stale { blocked, failed, all };
  int retrace(Stale which);
  int do_insert(const TracedPath& p, int candidate, int orbit, bool finish, int* retraced);

  TriMesh target_;
  Topology topo_;
  PathSystemOptions options_;
  DirectionGraph graph_;
  Eigen::VectorXd edge_length_;
  double distance_cap_ = 0;
  std::vector<Candidate> candidates_;
  std::vector<TracedPath> paths_;
  std::vector<int> path_candidate_;  ///< per path: candidate index or -1
  std::vector<int> path_orbit_;      ///< per path: orbit id
  int next_orbit_ = 0;
  std::vector<std::vector<int>> mirror_dir_;  ///< per symmetry element: mirror_directions
  TraceConstraints constraints_;
  std::vector<char> seam_;
  std::vector<int> boundary_sources_;
  std::vector<double> distance_;     ///< 4#V layer distance
  Eigen::MatrixX3d vertices_;
  Layout layout_;
  int num_features_ = 0;
  std::vector<char> feature_vertex_;  ///< #V: on a feature line (never moved by smoothing)
};

/// Farthest-point samples of the vertices by Dijkstra on the edges: the first
/// is a vertex drawn from `seed` among the interior ones (all vertices on a
/// mesh without interior vertices), each next one the vertex farthest from the
/// boundary and the samples so far. Returns at most `count` distinct vertices.
std::vector<int> farthest_point_vertices(const TriMesh& m, const Topology& t, int count, std::uint64_t seed);

}  // namespace velum
