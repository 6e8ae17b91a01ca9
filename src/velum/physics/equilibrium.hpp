#pragma once
// Static equilibrium of a tension-only fabric membrane with edge cables
// (DESIGN.md "physics/"; the check of `velum simulate`):
//
//   E(x) = sum_t A_t W(E_t(x))                        membrane, relaxed (tension field)
//        + sum_c 1/2 EA_c / L_c (l_c(x) - L_c)_+^2    cables and ropes (tension only)
//        + D/2 sum_v |(L (x - x_ref))_v|^2 / A_v       bending (thin plate, small)
//        - f . x                                       loads (pressure follows the normal)
//
// E_t is the Green strain of face t against its flat rest triangle (the cut
// pattern), W the plane-stress St Venant-Kirchhoff energy of stiffness E t
// and Poisson ratio nu, relaxed as in tension-field theory (Pipkin 1986):
// with e1 >= e2 the principal Green strains,
//   taut     (e2 >= -nu e1, e1 > 0):  W = E t / (2 (1 - nu^2)) (e1^2 + 2 nu e1 e2 + e2^2)
//   wrinkled (e2 <  -nu e1, e1 > 0):  W = E t / 2 e1^2   (uniaxial tension along e1's direction)
//   slack    (e1 <= 0):               W = 0
// W is C1 across the three states, so a compressed region carries nothing
// and goes slack (wrinkles) instead of buckling into a fold. Its stress is
// always positive semi-definite, so the geometric stiffness is too.
// An orthotropic fabric (E t along the warp and the weft, nu_12, G t; the
// warp of each face given in its rest frame) has W = 1/2 e.C e, relaxed the
// same way: a wrinkle along t adds the free strain b t t^T (b >= 0) that
// takes up the compression across the folds, so
//   W*(e) = W(e) - max over t with s_t < 0 of s_t^2 / (2 q_t)
// (s_t = T.C e the stress along t, q_t = T.C T, T = t t^T in Voigt form):
// taut when both principal stresses are >= 0, slack when the uniaxial stress
// left is compressive too. t is found by sampling and golden section; the
// tangent is the exact one (implicit differentiation in t). For an isotropic
// C this is the closed form above.
//
// Solver: Newton with a backtracking line search on E. The exact Hessian of
// every element (material part with the wrinkling direction's rotation term,
// plus the geometric part), the cables' and the bending operator's diagonal
// are assembled into one sparse SPD matrix of a fixed pattern, factored by
// CHOLMOD (one symbolic analysis per solve) with a Levenberg-Marquardt shift
// that grows when a step fails (slack regions have no stiffness but the tiny
// bending); the Newton direction with the full bending term is then found
// by conjugate gradients preconditioned with that factor (a few iterations:
// the two-ring bending operator would double the factor's fill). Follower
// pressure is lagged: the pressure forces are re-evaluated on the deformed
// normals after each step. Fixed vertices (anchors) are eliminated; their
// reactions are reported. The projective-dynamics solver of shell.hpp cannot
// do this job: its constant matrix has the stiffness of the fabric (E t),
// while a prestressed membrane resists loads by its tension (1000 times
// less), so it would need thousands of iterations.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "velum/core/linear_solver.hpp"

namespace velum {

/// One tension-only axial element (a segment of an edge cable, or a rope to
/// a fixed point: make its far end a fixed vertex).
struct AxialElement {
  int a = -1, b = -1;         ///< vertex ids
  double rest_length = 0;     ///< unstressed length (> 0)
  double stiffness = 0;       ///< EA, force units
  int group = -1;             ///< caller's id (the cable it belongs to), reported back
};

struct FabricModel {
  Eigen::MatrixX3i F;                   ///< #F by 3 faces of the welded membrane
  Eigen::MatrixXd rest;                 ///< #F by 6 flat rest corners (u0 v0 u1 v1 u2 v2, counter-clockwise)
  double stiffness = 0;                 ///< E t, force per length (> 0); along the warp when orthotropic
  double poisson = 0.3;                 ///< nu in [0, 0.5); nu_12 (weft strain per warp strain) when orthotropic
  /// Orthotropic fabric (both set): E t across the warp (the weft) and the
  /// in-plane shear stiffness G t; 0 = isotropic (stiffness, poisson).
  double stiffness_weft = 0, shear_stiffness = 0;
  /// #F warp direction of each face, radians from the u axis of its rest
  /// triangle (rest); empty = along u. Used when orthotropic.
  Eigen::VectorXd warp_angle;
  std::vector<int> fixed;               ///< vertices held at their start positions
  std::vector<AxialElement> cables;
  double bending_stiffness = 0;         ///< D = E t^3 / (12 (1 - nu^2)), force x length; 0 = none
  Eigen::SparseMatrix<double> bending;  ///< bending_operator of bending_reference (#V by #V), when D > 0
  Eigen::MatrixX3d bending_reference;   ///< #V by 3 shape of zero bending energy
  Eigen::MatrixX3d forces;              ///< #V by 3 constant nodal loads; empty = none
  Eigen::VectorXd pressure;             ///< #F pressure along the face's current normal (force / area); empty = none
};

struct FabricOptions {
  int max_iterations = 200;
  /// Converged when no free vertex has an out-of-balance force above
  /// tolerance x force_scale (the largest of |loads| and E t x the mean
  /// edge length x 1e-3, i.e. the force of a 0.1% strain across a face).
  double tolerance = 1e-4;
  double time_limit_s = 60.0;
  SolverBackend backend = SolverBackend::Cholmod;
  /// Threads of the per-face evaluations; 0 = the current arena's. The
  /// result does not depend on it.
  int threads = 0;
};

/// The state of a face in tension-field theory.
enum class FabricState { Taut, Wrinkled, Slack };

struct FabricResult {
  Eigen::MatrixX3d X;                ///< #V by 3 equilibrium positions
  bool converged = false;
  std::string failure;               ///< why not converged (empty when converged)
  int iterations = 0;
  double residual = 0;               ///< max out-of-balance force of a free vertex, force units
  double force_scale = 0;            ///< the scale the tolerance is relative to
  double energy = 0;
  // Per face, at X:
  Eigen::MatrixX2d stress;           ///< principal Cauchy stresses s1 >= s2 (force / length; relaxed: >= 0)
  Eigen::MatrixX2d strain;           ///< principal engineering strains (stretch - 1) against the rest triangle
  std::vector<FabricState> state;
  std::vector<Eigen::Matrix3d> cauchy;  ///< 3D Cauchy stress tensor G S G^T / J (force / length), 0 when slack
  Eigen::VectorXd area;              ///< deformed area
  Eigen::MatrixX3d reactions;        ///< #fixed by 3: force the support exerts on each fixed vertex
  Eigen::VectorXd cable_tension;     ///< per cable element, force units
};

/// Solves the equilibrium from X0 (#V by 3; fixed vertices stay at X0).
/// Throws InvalidInputError for inconsistent sizes, indices or parameters.
/// Never hangs: stops at max_iterations or time_limit_s with converged =
/// false and the reason.
FabricResult solve_fabric(const FabricModel& model, const Eigen::MatrixX3d& X0, const FabricOptions& options = {});

/// Plane-stress stiffness of an orthotropic fabric (E t along the warp and
/// the weft, nu_12, G t) in a frame whose u axis is `angle` radians from the
/// warp: Voigt (E11, E22, 2 E12) -> (S11, S22, S12).
Eigen::Matrix3d orthotropic_stiffness(double warp, double weft, double nu12, double shear, double angle);

/// The relaxed (tension-field) energy density of a face at Green strain
/// E = (E11, E22, E12) of its rest triangle, its second Piola-Kirchhoff
/// stress (S11, S22, S12) and tangent dS/d(E11, E22, 2 E12).
struct FabricPoint {
  double energy = 0;
  Eigen::Vector3d stress = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tangent = Eigen::Matrix3d::Zero();
  FabricState state = FabricState::Slack;
};
/// Isotropic (E t, nu; the closed form) and any plane-stress stiffness C.
FabricPoint relaxed_fabric(const Eigen::Vector3d& E, double stiffness, double poisson);
FabricPoint relaxed_fabric(const Eigen::Vector3d& E, const Eigen::Matrix3d& C);

/// Name of a fabric state: "taut", "wrinkled", "slack".
const char* fabric_state_name(FabricState s);

}  // namespace velum
