#pragma once
// Internal: the anchor problem reduced to the candidate set, shared by the
// fast (fast_selection.hpp) and exact (exact_selection.hpp) searches. The
// formulation is written out in reduced_problem.cpp.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "velum/membrane/membrane.hpp"

namespace velum::detail {

struct ReducedProblem {
  int nv = 0;
  double diag = 1;                 ///< bbox diagonal of the target (mesh units)
  Eigen::RowVector3d origin;       ///< bbox min (mesh units)
  Eigen::MatrixX3d T;              ///< #V by 3 targets, normalized (x - origin) / diag
  Eigen::MatrixX3d V_mesh;         ///< #V by 3 targets in mesh units
  Eigen::MatrixX3i F;
  std::vector<std::vector<int>> boundary_loops;  ///< ordered boundary loops (vertex ids)
  Eigen::VectorXi face_patch;      ///< #F
  int num_patches = 0;
  MembraneModel model;
  double mean_edge = 0;            ///< normalized units

  std::vector<int> ground;         ///< G: fixed anchors (ground, Fixed loops, isolated vertices), sorted
  std::vector<char> on_fixed_loop; ///< #V: 1 for the vertices of Fixed loops (in G; anchors of kind Edge)
  std::vector<char> is_mast;       ///< #V: 1 for the mast candidates (in C; chosen ones are of kind Mast)
  /// Anchors of G that count as point anchors (G minus the Fixed loops).
  int num_point_ground() const {
    int n = 0;
    for (int v : ground) n += !on_fixed_loop[v];
    return n;
  }
  std::vector<int> cand;           ///< C: free candidates, sorted
  std::vector<int> rest;           ///< N: always-membrane vertices, sorted
  std::vector<int> component;      ///< #V connected component
  std::vector<char> comp_has_ground;
  /// Per candidate: the candidate indices of its orbit under the symmetry
  /// (itself first; just itself without symmetry).
  std::vector<std::vector<int>> orbit;

  Eigen::MatrixXd B;               ///< #N by #C: x_N = B x_C + X0
  Eigen::MatrixX3d X0;             ///< #N by 3
  Eigen::MatrixX3d TC, TN;         ///< targets of C and N
  Eigen::MatrixXd S;               ///< #C by #C Schur complement K_CC - K_CN K_NN^-1 K_NC
  Eigen::MatrixX3d g;              ///< #C by 3 constant part of the candidates' equations
  Eigen::MatrixXd Q;               ///< #C by #C: B^T B + I
  Eigen::MatrixX3d q;              ///< #C by 3: B^T (T_N - X0) + T_C
  // The dual form of the subset problem (solve_subset).
  Eigen::MatrixXd QiS;             ///< #C by #C: Q^-1 S
  Eigen::MatrixX3d Qiq;            ///< #C by 3: Q^-1 q, the unconstrained minimum
  Eigen::MatrixXd W;               ///< #C by #C: S Q^-1 S
  Eigen::MatrixX3d w;              ///< #C by 3: S Q^-1 q + g
  double setup_time_s = 0;

  int num_c() const { return static_cast<int>(cand.size()); }
  int num_n() const { return static_cast<int>(rest.size()); }
  /// Candidate c and its mirror images (just c without symmetry).
  const std::vector<int>& orbit_of(int c) const { return orbit[c]; }
};

/// The reduced problem of a target and layout: G, C, N, the Schur complement
/// and the energy matrices. candidates: the free candidates (mast candidates
/// of options.masts and mirror images are added).
void build_reduced(ReducedProblem& rp, const TriMesh& target, const Topology& topo, const Layout& layout,
                   std::vector<int> candidates, const MembraneOptions& options);

/// Least-squares candidate positions (#C by 3) with candidates sel[c] != 0
/// free anchors and the others membrane vertices (the dual form: one
/// Cholesky of W_UU).
Eigen::MatrixX3d solve_subset(const ReducedProblem& rp, const std::vector<char>& sel);
/// The equilibria of a subset (candidates sel[c] != 0 free anchors, the
/// others U membrane vertices): x_C = E x_P + e0 over the anchors' positions
/// x_P (E #C by |P|, its rows P the identity), with the Cholesky factor of
/// S_UU. Throws SolverError naming `who` when S_UU is singular (a component
/// without anchor).
struct SubsetEquilibria {
  std::vector<int> P, U;
  Eigen::MatrixXd E;
  Eigen::MatrixX3d e0;
  Eigen::LLT<Eigen::MatrixXd> suu;
};
SubsetEquilibria subset_equilibria(const ReducedProblem& rp, const std::vector<char>& sel, const char* who);
/// The primal form of one subset's problem, for solving it again and again
/// under other energy weights: x_C = E x_P + e0 over the selected P, and the
/// unweighted normal equations A x_P = b.
struct SubsetSystem {
  Eigen::MatrixXd E;    ///< #C by |P|
  Eigen::MatrixX3d e0;  ///< #C by 3
  Eigen::MatrixXd A;    ///< |P| by |P|: E^T Q E
  Eigen::MatrixX3d b;   ///< |P| by 3: E^T (q - Q e0)
};
SubsetSystem subset_system(const ReducedProblem& rp, const std::vector<char>& sel);
/// A smaller subset's problem on a larger one's system: the candidates
/// `dropped` (anchors of sys's subset that the smaller one leaves out) are
/// membrane vertices again, their equations (S x_C + g)_r = 0 the
/// constraints Ct x_P = d on sys's free positions x_P (one row each). The
/// same minimum as subset_system of the smaller subset, without its
/// factorization of S_UU and its products with Q.
struct SubsetConstraints {
  Eigen::MatrixXd Ct;  ///< |dropped| by |P|
  Eigen::MatrixX3d d;  ///< |dropped| by 3
};
SubsetConstraints subset_constraints(const ReducedProblem& rp, const SubsetSystem& sys,
                                     const std::vector<int>& dropped);

/// Extra weights m >= 0 on the squared deviations of some vertices: the
/// energy sum (1 + m_i) |x_i - t_i|^2 (candidates by index into C, the other
/// vertices by index into N).
struct EnergyWeights {
  std::vector<int> cand;
  std::vector<double> cand_m;
  std::vector<int> rest;
  std::vector<double> rest_m;
};
/// Least-squares candidate positions of the subset under the weighted energy
/// (rank-k updates of A and b: no factorization of the membrane block), with
/// the constraints of a smaller subset when given (subset_constraints).
Eigen::MatrixX3d solve_weighted(const ReducedProblem& rp, const SubsetSystem& sys, const EnergyWeights& w,
                                const SubsetConstraints* smaller = nullptr);
/// M x for a 3-column x, as three matrix-vector products: Eigen's matrix
/// product packs all of M (a copy) at every call, which for the #N by #C B
/// and a thin x cost more than the product itself.
Eigen::MatrixX3d times_columns(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::MatrixX3d& x);
/// Membrane vertices' positions (#N by 3) at candidate positions xC: B xC + X0.
Eigen::MatrixX3d membrane_positions(const ReducedProblem& rp, const Eigen::MatrixX3d& xC);
/// Positions and statistics of a final selection. xC: #C by 3.
MembraneResult make_result(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixX3d& xC,
                           const MembraneOptions& options);
/// Per-vertex deviations |x - t| (normalized) of all vertices for candidate positions xC.
Eigen::VectorXd all_deviations(const ReducedProblem& rp, const Eigen::MatrixX3d& xC);

}  // namespace velum::detail
