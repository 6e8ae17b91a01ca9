#pragma once
// Internal helpers of the field stage (not part of the public API).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/parallel.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"

namespace velum::detail {

/// Per-vertex tangent frames: n = area-weighted normal, e1 = first usable
/// neighbour edge projected into the tangent plane, e2 = n x e1 (#V by 3 each).
void vertex_frames(const TriMesh& m, const Topology& t, Eigen::MatrixX3d& n, Eigen::MatrixX3d& e1,
                   Eigen::MatrixX3d& e2);

/// principal_curvatures with the frames given (n, e1, e2 as from vertex_frames).
Curvature curvatures_in_frames(const TriMesh& m, const Topology& t, const Eigen::MatrixX3d& n,
                               const Eigen::MatrixX3d& e1, const Eigen::MatrixX3d& e2,
                               const CurvatureOptions& options);

}  // namespace velum::detail
