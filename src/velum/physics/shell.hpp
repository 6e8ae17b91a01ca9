#pragma once
// A fabric shell on a welded triangle mesh, relaxed to a static minimum of
// one energy (DESIGN.md "physics/"; paper section 4.2 for its use in the
// developability loop):
//
//   E(x) = sum_t A_t |F_t(x) - P_t|^2                      membrane (stretch)
//        + w_b sum_v |(L (x - x_ref))_v|^2 / A_v           bending
//        - f . x                                           external loads
//   subject to: fixed vertices stay put; |x_i - c_i| <= r (tether, optional)
//
// F_t is the 3x2 deformation gradient of face t from its flat rest triangle
// (a cutting pattern) to 3D, A_t its rest area. P_t is the closest admissible
// gradient: a rotation (Isometric law: stretch and compression both cost, the
// developability energy) or, for the TensionOnly law of tension-field theory,
// the gradient with every principal stretch above 1 brought back to 1 (a
// compressed direction carries nothing: the cloth goes slack instead).
// The bending term is the linear thin-shell energy of the displacement from
// a smooth reference shape (|Laplacian of the displacement|^2, Botsch and
// Sorkine 2008): it is zero for a rigid offset of smooth changes of shape
// and grows with the fourth power of the wave number, so pleats and folds
// cost (size / wavelength)^4 times more than the smooth change of shape that
// a patch needs to become developable. L is the cotangent Laplacian and A_v
// the barycentric area, both of the reference; w_b = bending_length^2.
//
// Solver: projective dynamics (Bouaziz et al. 2014). The local step projects
// every face's gradient (closed-form 2x2 polar decomposition); the global
// step solves one constant sparse SPD system (rest-metric Laplacian + w_b
// L^T M^-1 L, fixed vertices eliminated) factored once per call (CHOLMOD).
// Each plain iteration lowers the energy; Chebyshev acceleration (Wang 2015)
// speeds up the soft, nearly isometric modes and restarts whenever the
// energy rises. The tether is applied after each global step as a
// projection onto the ball, so it holds by construction.
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "velum/core/linear_solver.hpp"

namespace velum {

enum class MembraneLaw {
  Isometric,    ///< both stretch and compression cost (the developability energy)
  TensionOnly,  ///< tension-field theory: compression costs nothing (slack)
};

/// Cotangent Laplacian L (#V by #V, negative semi-definite: L_ij = (cot a +
/// cot b) / 2, rows sum to 0) of (V, F); with areas, also the barycentric
/// vertex areas (#V, floored at 1e-6 of their mean so that they can divide).
Eigen::SparseMatrix<double> cotan_laplacian(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                            Eigen::VectorXd* areas = nullptr);

/// The bending operator w = L^T M^-1 L (#V by #V) of the reference shape
/// (V #V by 3, F #F by 3): cotangent Laplacian L and barycentric areas M.
/// Throws InvalidInputError for out-of-range indices.
Eigen::SparseMatrix<double> bending_operator(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// #F by 6 flat rest corners (u0 v0 u1 v1 u2 v2) of each face laid flat as it
/// is in V: the rest shape that keeps every triangle as it is.
Eigen::MatrixXd isometric_rest(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// Everything that defines one shell problem.
struct ShellModel {
  Eigen::MatrixX3i F;                    ///< #F by 3 faces of the welded mesh
  Eigen::MatrixXd rest;                  ///< #F by 6 flat rest corners of each face (positive orientation)
  std::vector<int> fixed;                ///< vertices held at their start positions (anchors)
  Eigen::SparseMatrix<double> bending;   ///< bending_operator of the reference (#V by #V); empty = no bending
  Eigen::MatrixX3d bending_reference;    ///< #V by 3 reference shape of the bending term
  Eigen::MatrixX3d tether_centres;       ///< #V by 3; empty = no tether
  double tether_radius = 0;              ///< 0 = no tether
  Eigen::MatrixX3d forces;               ///< #V by 3 external nodal forces (energy units / length); empty = none
};

struct ShellOptions {
  MembraneLaw law = MembraneLaw::Isometric;
  /// Membrane stiffness per unit rest area (the stretch term's weight).
  double stretch_weight = 1.0;
  /// w_b of the bending term, in (length units)^2: bending_length^2.
  double bending_weight = 0.0;
  /// Local/global iterations (at most).
  int max_iterations = 40;
  /// Stop when no vertex moved more than tolerance x the bbox diagonal of
  /// the start in one iteration.
  double tolerance = 1e-6;
  /// Chebyshev acceleration: the estimated spectral radius of the plain
  /// local/global iteration, in [0, 1); 0 = off.
  double chebyshev_rho = 0.99;
  SolverBackend backend = SolverBackend::Cholmod;
  /// Threads of the per-face steps; 0 = the current arena's. The result
  /// does not depend on it.
  int threads = 0;
};

struct ShellResult {
  Eigen::MatrixX3d X;                 ///< #V by 3 relaxed positions
  int iterations = 0;
  bool converged = false;             ///< the last step moved less than the tolerance
  double stretch_energy = 0;          ///< sum_t A_t |F_t - P_t|^2 at X (stretch_weight included)
  double bending_energy = 0;          ///< w_b sum_v |L d|^2 / A_v at X
  double last_step = 0;               ///< largest vertex move of the last iteration, / diagonal
  int tethered = 0;                   ///< vertices on their tether sphere at the end
};

/// Relaxes the shell from X0 (#V by 3): fixed vertices stay at X0. Throws
/// InvalidInputError for inconsistent sizes or indices, SolverError when the
/// system cannot be factored. factor (of options.backend), when given, keeps
/// the factorization between calls: a call whose system has the last one's
/// sparsity pattern (the same faces, fixed vertices and bending; the rounds
/// of one developability loop) reuses its fill-reducing ordering. The
/// result is the same either way.
ShellResult solve_shell(const ShellModel& model, const Eigen::MatrixX3d& X0, const ShellOptions& options = {},
                        SpdSolver* factor = nullptr);

/// The closest admissible 3x2 gradient to G under the law (see the header).
Eigen::Matrix<double, 3, 2> project_gradient(const Eigen::Matrix<double, 3, 2>& G, MembraneLaw law);

}  // namespace velum
