#pragma once
// Curvature-aligned 4-RoSy cross field (paper section 5, first paragraph;
// DESIGN.md "CrossField").
#include <numbers>
#include <vector>

#include "velum/core/geometry.hpp"
#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/curvature.hpp"

namespace velum {

struct CrossFieldOptions {
  /// Weight of the alignment to the principal directions against smoothness
  /// (0 = smoothest field, ignores curvature).
  /// Energy: sum_e w_e |z_i - r_ij z_j|^2 + alignment / (length_scale^2 area)
  /// sum_i A_i w_i |z_i - q_i|^2 with cotangent weights w_e (clamped positive),
  /// vertex areas A_i, w_i the alignment weight from the anisotropy and q_i the
  /// principal direction to the fourth power. The field follows the principal
  /// directions over distances longer than about length_scale sqrt(area / alignment).
  double alignment = 1.0;
  CurvatureOptions curvature;
  /// |k1 - k2| is divided by its `anisotropy_percentile` quantile over the
  /// mesh, clamped to [0, 1] (the CrossField::anisotropy) ...
  double anisotropy_percentile = 0.95;
  /// ... but by at least `umbilic_ratio` times the same quantile of max(|k1|, |k2|)
  /// (so a sphere's fitting noise does not become anisotropy) and at least
  /// 1e-3 / bbox diagonal (so a plane's rounding noise does not either).
  double umbilic_ratio = 0.2;
  /// Vertices with anisotropy below this get no alignment weight (isotropic:
  /// smoothness decides); above, the weight rises linearly to 1.
  double isotropy_threshold = 0.1;
  /// Relative length of the alignment term (see `alignment`).
  double length_scale = 0.05;
  /// Inverse power iterations of the fallback (components without any
  /// alignment weight get the smoothest field: the smallest eigenvector of
  /// the connection Laplacian, started from z = 1 in every frame); they stop
  /// early once the iterate no longer turns (relative change < 1e-10). Eight
  /// damp the next eigenmodes of a sphere (eigenvalue ratio 3.5) by 4e-5.
  int fallback_iterations = 8;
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
  /// #E Levi-Civita transport angle along edge e: a tangent vector at angle phi
  /// in the frame of edges(e,0) is at angle phi + transport[e] in the frame of
  /// edges(e,1) (and the reverse map subtracts it).
  Eigen::VectorXd transport;
  /// #V alignment weight used in the solve (0 where isotropic).
  Eigen::VectorXd alignment_weight;
  /// Number of connected components solved by the smoothest-field fallback
  /// (no alignment weight anywhere on them).
  int fallback_components = 0;

  Vec3 direction(int v, int k) const {
    const double a = theta[v] + k * kPi / 2;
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
/// Frames: n = area-weighted vertex normal, e1 = the edge to the first
/// neighbour projected into the tangent plane. Unknown z_i = exp(4 i theta_i);
/// the energy is described at CrossFieldOptions::alignment. Components with no
/// alignment weight (a flat disk, a sphere) get the smoothest nontrivial field
/// (deterministic inverse power iteration). Matchings and singularities are
/// filled in (see field_matchings / field_singularities).
/// Throws InvalidInputError for bad options or a topology that does not match m,
/// SolverError when the factorization fails.
CrossField compute_cross_field(const TriMesh& m, const Topology& t, const CrossFieldOptions& options = {});

/// Angle jump of the field across edge e in (-pi/4, pi/4]: direction k at
/// edges(e,0), transported to edges(e,1), lies at angle -jump from direction
/// (k + matching[e]) mod 4 there. Needs theta, transport and matching.
double field_edge_jump(const CrossField& field, const Topology& t, int e);

/// Recomputes field.matching (#E, values 0..3) from theta and transport.
void field_matchings(CrossField& field, const Topology& t);

/// Recomputes field.singularities: for face f the index in quarter turns is
/// (sum of the angle jumps around f + the holonomy of the transport around f)
/// / (pi/2); faces with a nonzero index are listed with their centroid, in
/// face order. On a closed mesh the indices add up to 4 x Euler characteristic.
void field_singularities(CrossField& field, const TriMesh& m, const Topology& t);

/// Quality figures of a cross field (the `velum field` summary).
struct FieldStats {
  int vertices = 0;
  int singularities = 0;
  int index_sum = 0;                   ///< quarter turns
  int euler_characteristic = 0;
  int positive = 0, negative = 0;      ///< singularities with index > 0 / < 0
  /// Angle between the field and the nearest principal direction (degrees,
  /// 0..45) over the vertices with anisotropy >= 0.5 (the upper half of the
  /// range): mean and 95th percentile; 0 when there are none.
  double alignment_mean_deg = 0, alignment_p95_deg = 0;
  int alignment_vertices = 0;
  /// |angle jump| across edges (degrees): mean and max (smoothness).
  double jump_mean_deg = 0, jump_max_deg = 0;
  double anisotropy_mean = 0;
  int fallback_components = 0;
};

/// Computes the FieldStats of a field (t = the topology it was computed on).
FieldStats field_stats(const CrossField& field, const Topology& t);

}  // namespace velum
