#pragma once
// Curvature-aligned 4-RoSy cross field (paper section 5, first paragraph;
// DESIGN.md "CrossField").
#include <numbers>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

/// Principal curvatures per vertex: k1 >= k2 (signed), d1/d2 the unit
/// tangent directions of k1/k2 (#V by 3 each).
struct Curvature {
  Eigen::VectorXd k1, k2;
  Eigen::MatrixX3d d1, d2;
};

struct CurvatureOptions {
  /// Ring neighbourhood of the local fit; 0 chooses from the mesh (2 on fine meshes, more on coarse).
  int rings = 0;
};

/// Per-vertex principal curvatures and directions from a local quadric fit.
Curvature principal_curvatures(const TriMesh& m, const Topology& t, const CurvatureOptions& options = {});

struct CrossFieldOptions {
  /// Weight of the alignment to the principal directions against smoothness
  /// (0 = smoothest field, ignores curvature).
  double alignment = 1.0;
  CurvatureOptions curvature;
};

/// A singular face: the four directions turn by `index` quarter turns around it.
struct Singularity {
  int face = -1;
  int index = 0;  ///< quarter turns: +1 means index +1/4
  Vec3 position = Vec3::Zero();
};

/// A per-vertex cross field. Direction k (0..3) at v is at angle theta[v] + k pi/2
/// in the tangent frame (e1, e2) of v.
struct CrossField {
  Eigen::MatrixX3d normal, e1, e2;  ///< #V by 3 orthonormal frames (normal = e1 x e2)
  Eigen::VectorXd theta;            ///< #V
  /// #E: direction k at edges(e,0) corresponds to direction (k + matching[e]) mod 4
  /// at edges(e,1) after Levi-Civita transport along the edge.
  Eigen::VectorXi matching;
  std::vector<Singularity> singularities;
  Curvature curvature;               ///< the curvature the field was aligned to
  Eigen::VectorXd anisotropy;        ///< #V normalized |k1 - k2| in [0, 1]

  Vec3 direction(int v, int k) const {
    const double a = theta[v] + k * std::numbers::pi / 2;
    return std::cos(a) * e1.row(v).transpose() + std::sin(a) * e2.row(v).transpose();
  }
  /// Sum of singularity indices in quarter turns (Poincare-Hopf: 4 x Euler characteristic on closed meshes).
  int index_sum() const {
    int s = 0;
    for (const auto& x : singularities) s += x.index;
    return s;
  }
};

/// Computes the curvature-aligned cross field (one sparse Hermitian solve).
CrossField compute_cross_field(const TriMesh& m, const Topology& t, const CrossFieldOptions& options = {});

}  // namespace velum
