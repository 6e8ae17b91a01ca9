#pragma once
// Basic per-element geometry of a triangle mesh.
#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

#include <Eigen/SparseCore>
#include <cmath>
#include <numbers>
#include <vector>

namespace velum {

/// The one name of pi in the code base.
inline constexpr double kPi = std::numbers::pi;

/// Angle a wrapped into (-period/2, period/2]: (-pi, pi] by default; period
/// pi for a line's direction, pi/2 for a cross's.
inline double wrap_angle(double a, double period = 2 * kPi) {
  double r = std::remainder(a, period);
  if (r <= -period / 2) r += period;
  return r;
}

/// Length of the bounding-box diagonal of the vertices (0 for an empty mesh).
double bbox_diagonal(const Eigen::MatrixX3d& V);
/// #F by 3 unit face normals (zero rows for degenerate faces).
Eigen::MatrixX3d face_normals(const TriMesh& m);
/// #F face areas.
Eigen::VectorXd face_areas(const TriMesh& m);
/// #V by 3 area-weighted unit vertex normals.
Eigen::MatrixX3d vertex_normals(const TriMesh& m);
/// #V barycentric vertex areas (a third of each incident face).
Eigen::VectorXd vertex_areas(const TriMesh& m);
/// #E edge lengths.
Eigen::VectorXd edge_lengths(const TriMesh& m, const Topology& t);
double mean_edge_length(const TriMesh& m, const Topology& t);
/// Dijkstra on the mesh edges from `source` (edge_length per edge): lowers
/// dist (#V, +inf where unreached) where the path from source is shorter;
/// when parent is given (#V), parent[v] becomes v's previous vertex on it.
void grow_edge_distance(const Topology& t, const Eigen::VectorXd& edge_length, int source, std::vector<double>& dist,
                        std::vector<int>* parent = nullptr);
/// #E cotangent weights (cot a + cot b)/2 of the angles opposite each edge
/// (one angle on boundary edges). May be negative on obtuse triangles.
Eigen::VectorXd cotan_weights(const TriMesh& m, const Topology& t);
/// Interior angle of face f at its corner k, in radians.
double corner_angle(const TriMesh& m, int f, int k);
/// The q-quantile (q in [0, 1]) of values, by the nearest rank of
/// q x (n - 1); 0 for none.
double quantile(std::vector<double> values, double q);
/// Smallest interior angle over all faces, in degrees.
double min_angle_deg(const TriMesh& m);

}  // namespace velum
