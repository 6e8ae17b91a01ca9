#pragma once
// The membrane model of paper section 4.1, eq. 1 (DESIGN.md "Membrane"):
// every non-anchor vertex is the weighted average of its one-ring,
//   v_i = sum_j w_ij v_j / sum_j w_ij,
// with fixed positive cotangent weights taken from the target. Written as
// per-vertex equations (K x)_i = 0 with K the weighted graph Laplacian
// (K_ii = sum_j w_ij, K_ij = -w_ij), which is also the stiffness matrix of a
// force-density net with densities w_ij: the membrane is the minimizer of
// sum_edges w_ij |v_i - v_j|^2 / 2 for given anchor positions.
//
// Other per-vertex equation models (e.g. an edge cable hemmed into the free
// boundary: extra force densities on boundary edges) fit the same solvers as
// long as K stays symmetric with positive edge weights; they will be options
// of MembraneModelOptions.
#include <Eigen/SparseCore>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

struct MembraneModelOptions {
  /// Cotangent weights below this fraction of the local mean |weight| are
  /// raised to it. Per edge ab the local mean is min(mean_a, mean_b), mean_v
  /// being the mean |w| over the edges at v; the weights stay symmetric, so K
  /// stays symmetric positive semi-definite.
  double min_weight_fraction = 0.05;
};

/// The linear per-vertex equations of the membrane.
struct MembraneModel {
  Eigen::VectorXd edge_weight;      ///< #E positive (clamped) weights w_e
  Eigen::SparseMatrix<double> K;    ///< #V by #V weighted Laplacian, (K x)_i = sum_j w_ij (x_i - x_j)
  int num_clamped = 0;              ///< edges whose cotangent weight was raised
};

/// Builds the membrane equations from the target's cotangent weights.
/// Throws InvalidInputError when an option is out of range.
MembraneModel build_membrane_model(const TriMesh& target, const Topology& topo,
                                   const MembraneModelOptions& options = {});

/// Net membrane force at vertex v: sum_j w_ij (x_j - x_i) = -(K x)_v, in the
/// units of V (force per unit of tension). V is #V by 3.
Vec3 membrane_force(const MembraneModel& model, const Eigen::MatrixX3d& V, int v);

/// max over vertices with is_anchor[v] == 0 of |v_i - sum_j w_ij v_j / sum_j w_ij|
/// divided by mean_edge_length (dimensionless). V is #V by 3, is_anchor #V.
double equilibrium_residual(const MembraneModel& model, const Eigen::MatrixX3d& V,
                            const std::vector<char>& is_anchor, double mean_edge_length);

struct EquilibriumResult {
  Eigen::MatrixX3d positions;       ///< #V by 3, in the target's units
  std::vector<Vec3> anchor_forces;  ///< per anchor (same order as the input), net membrane force
  double max_deviation = 0;         ///< max |v_i - t_i| / bbox diagonal
  double mean_deviation = 0;        ///< mean |v_i - t_i| / bbox diagonal
  double residual = 0;              ///< equilibrium_residual of the positions
};

/// Equilibrium for a given anchor set (paper eq. 1-2): the positions that
/// minimize sum_i |v_i - t_i|^2 with eq. 1 exact at every non-anchor vertex;
/// anchors with fixed[k] != 0 stay at their target, the others are free
/// unknowns. anchors: vertex ids (no duplicates); fixed: one flag per anchor
/// (empty = all free). Solved through the dual: x = t - K_MF^T lambda,
/// (K_MF K_MF^T) lambda = K_M t (M = membrane rows, F = non-fixed columns),
/// one sparse SPD solve of size #M plus one refinement step.
/// Throws InvalidInputError for out-of-range or duplicate anchors, or when a
/// connected set of membrane vertices touches no anchor (its position would
/// be undetermined).
EquilibriumResult equilibrium(const TriMesh& target, const Topology& topo, const std::vector<int>& anchors,
                              const std::vector<char>& fixed = {}, const MembraneModelOptions& options = {});

}  // namespace velum
