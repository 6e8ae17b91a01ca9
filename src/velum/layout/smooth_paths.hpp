#pragma once
// Path smoothing (paper section 5, "Path Smoothing"): traced paths follow mesh
// edges and look like staircases; their vertices are moved along the path in
// the tangent plane and projected back onto the target surface.
#include <span>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/layout/direction_graph.hpp"

namespace velum {

struct SmoothOptions {
  int iterations = 8;          ///< Gauss-Seidel sweeps over the paths
  double step = 0.5;           ///< fraction of the move to the midpoint of the path neighbours
  int max_halvings = 4;        ///< a step that would flip a face is halved up to this many times, then skipped
  /// An incident face is "flipped" when the cosine between its new normal and
  /// its target normal falls below this, or its area below min_area_ratio x target area.
  double min_normal_cos = 0.2;
  double min_area_ratio = 0.05;
};

struct SmoothResult {
  Eigen::MatrixX3d V;          ///< #V by 3 new positions (only path vertices move)
  int moved_vertices = 0;      ///< vertices that moved at least once
  int rejected_steps = 0;      ///< steps skipped because every halving would flip a face
  double max_offset = 0;       ///< largest distance of a vertex from its target position
};

/// Smooths the interior vertices of `paths` (positions V, #V by 3) by a
/// Laplacian along each polyline, restricted to the tangent plane of the
/// target's vertex normal, then projected onto the target faces around the
/// vertex (its two-ring in `target`). Vertices with fixed_vertex[v] (corners,
/// junctions, #V; may be empty) and boundary vertices never move; open paths
/// keep their ends. No face incident to a moved vertex is ever flipped with
/// respect to the target. target gives the surface and connectivity (t).
SmoothResult smooth_paths(const TriMesh& target, const Topology& t, const Eigen::MatrixX3d& V,
                          std::span<const TracedPath> paths, const std::vector<char>& fixed_vertex,
                          const SmoothOptions& options = {});

/// Closest point to p on the triangle (a, b, c).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace velum
