#pragma once
// Distortion of a flat map of a triangle mesh, measured as edge stretch (paper
// section 4.2 and Table 1; DESIGN.md "Metrics": Avg D / Max D).
#include <Eigen/Core>

namespace velum {

struct DistortionResult {
  /// #F edge stretch of each triangle: max over its 3 edges of |l3D / l2D - 1|
  /// (a fraction, 0.01 = 1%). +inf for a triangle with a zero-length 2D edge.
  Eigen::VectorXd stretch;
  /// Mean of `stretch` over all triangles (unweighted, as DESIGN.md defines
  /// Avg D), in percent.
  double avg_d = 0;
  /// Area-weighted mean of `stretch` (weights = 3D triangle areas), in percent.
  double avg_d_area_weighted = 0;
  /// Max of `stretch`, in percent.
  double max_d = 0;
};

/// Edge-stretch distortion of the map V (#V by 3) -> uv (#V by 2) on the
/// triangles F (#F by 3). Throws InvalidInputError on mismatched sizes or
/// out-of-range indices. An empty F gives zeros.
DistortionResult distortion(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv);

/// True when the stretch of the map is within both limits (fractions): the
/// unweighted mean <= max_avg and the max <= max_max.
bool within_stretch_limit(const DistortionResult& d, double max_avg, double max_max);

}  // namespace velum
