#pragma once
// Per-patch flattening: a bijective start (Tutte embedding with mean-value
// weights, boundary on a circle), then as-rigid-as-possible local/global
// iterations (Liu et al. 2008) with a line search that never flips a
// triangle, then checks for flipped triangles and a self-overlapping
// boundary (paper section 4.2 "Parameterization"; DESIGN.md "Flattening").
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velum/core/linear_solver.hpp"
#include "velum/develop/distortion.hpp"

namespace velum {

struct FlattenOptions {
  /// Maximum number of ARAP local/global iterations.
  int arap_iterations = 300;
  /// Stop when an iteration lowers the ARAP energy by less than this fraction.
  double arap_tolerance = 1e-7;
  /// Stop when the ARAP energy (per unit area) is below this: already isometric.
  double arap_energy_floor = 1e-16;
  /// The line search takes this fraction of the largest flip-free step (< 1).
  double step_fraction = 0.8;
  /// Backend of the prefactored cotangent Laplacian.
  SolverBackend backend = SolverBackend::Eigen;
};

struct FlattenResult {
  Eigen::MatrixX2d uv;            ///< #v by 2 flat positions (same units as V); empty when not a disk
  bool disk = false;              ///< one component, one boundary loop, Euler characteristic 1
  bool locally_injective = false; ///< every triangle has positive signed area
  bool boundary_simple = false;   ///< the boundary polygon does not touch or cross itself
  bool bijective = false;         ///< disk && locally_injective && boundary_simple
  bool warm_started = false;      ///< started from the given uv (else from the Tutte embedding)
  int flipped = 0;                ///< triangles with signed area <= 0
  int boundary_crossings = 0;     ///< pairs of non-adjacent boundary segments that touch or cross
  int iterations = 0;             ///< ARAP iterations done
  double energy = 0;              ///< ARAP energy sum A_t |J_t - R_t|^2 divided by the total area
  DistortionResult distortion;    ///< edge stretch of the final map
  std::string message;            ///< why the map is not bijective (empty when it is)
};

/// Flattens the disk-like patch V (#v by 3), F (#f by 3, consistently
/// oriented, every vertex used). Never throws for a patch that cannot be
/// mapped bijectively (not a disk, a zero-area triangle, flips, boundary
/// overlap): that is reported in the result (uv stays empty when no map was
/// computed). Throws InvalidInputError for out-of-range indices, unused
/// vertices or no faces.
FlattenResult flatten_patch(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const FlattenOptions& options = {});

/// Same, warm-started from uv_start (#v by 2), e.g. the previous map in the
/// developability loop. Falls back to the Tutte start when uv_start has a
/// flipped triangle.
FlattenResult flatten_patch(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv_start,
                            const FlattenOptions& options = {});

/// Tutte embedding (#v by 2) with mean-value weights (Floater 2003): the
/// boundary loop (ordered as build_topology gives it, interior on the left)
/// goes counter-clockwise onto a circle of the patch's area, spaced by 3D arc
/// length; interior vertices solve the convex-combination system.
Eigen::MatrixX2d tutte_embedding(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& boundary_loop);

/// #f signed areas of the flat triangles (positive = counter-clockwise).
Eigen::VectorXd signed_areas(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F);
/// Number of triangles with signed area <= 0.
int count_flipped(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F);
/// Number of pairs of non-adjacent segments of the closed polygon uv[loop]
/// that intersect (crossing or touching). Sweep over x-sorted segments.
int boundary_self_intersections(const Eigen::MatrixX2d& uv, const std::vector<int>& loop);

}  // namespace velum
