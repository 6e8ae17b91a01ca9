#pragma once
// Position-based constraint projection (Mueller et al. 2007) for the
// developability loop: distance constraints (rest lengths from the flat
// patterns) and dihedral-angle bending constraints on the welded 3D mesh
// (paper section 4.2 "Simulation").
#include <vector>

#include <Eigen/Core>

namespace velum {

/// |x_a - x_b| = rest.
struct DistanceConstraint {
  int a = -1, b = -1;
  double rest = 0;
};

/// The signed dihedral angle at hinge edge (a, b) between the faces (a, b, c)
/// and (b, a, d) (both counter-clockwise) equals rest_angle (radians).
struct BendingConstraint {
  int a = -1, b = -1, c = -1, d = -1;
  double rest_angle = 0;
};

struct PbdOptions {
  /// Gauss-Seidel sweeps over all constraints.
  int iterations = 100;
  /// Stiffness in [0,1] of the whole solve (Mueller 2007 sec. 3.3: each
  /// projection uses k' = 1 - (1 - k)^(1/iterations), so the result depends
  /// little on the iteration count).
  double distance_stiffness = 1.0;
  double bending_stiffness = 0.05;
  /// The bending constraints are projected on every bending_interval-th
  /// sweep only (with the stiffness converted for that many fewer
  /// projections). Their angle (atan2) dominates the cost of a sweep, and a
  /// weak bending stiffness gains little from being projected every sweep.
  int bending_interval = 1;
  /// After each sweep, free vertices move this fraction (per solve, same
  /// conversion) towards pull_target; 0 disables the pull.
  double pull_stiffness = 0.0;
  /// After each sweep, every free vertex farther than tether_radius from its
  /// tether centre is put back on the sphere of that radius around it (a hard
  /// bound on how far the relaxation may move it); 0 disables the tether.
  double tether_radius = 0.0;
};

/// Signed dihedral (bending) angle of the hinge a-b with wings c (face a,b,c)
/// and d (face b,a,d), in (-pi, pi]; 0 when flat, positive when the wings
/// fold away from the normal of face (a,b,c) (a ridge, as on a dome seen
/// from its outward side), negative for a valley.
double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d);
/// Gradient of dihedral_angle w.r.t. a, b, c, d (in that order). Returns
/// false (and zeros) for a degenerate wing.
bool dihedral_angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                             const Eigen::Vector3d& d, Eigen::Vector3d g[4]);

/// Projects the constraints onto X (#V by 3) in place, in the given order
/// (deterministic). inv_mass is #V (0 = fixed anchor). pull_target (#V by 3)
/// may be null when options.pull_stiffness == 0, tether_centres (#V by 3)
/// when options.tether_radius == 0.
void pbd_project(Eigen::MatrixX3d& X, const std::vector<double>& inv_mass,
                 const std::vector<DistanceConstraint>& distance, const std::vector<BendingConstraint>& bending,
                 const Eigen::MatrixX3d* pull_target, const PbdOptions& options,
                 const Eigen::MatrixX3d* tether_centres = nullptr);

}  // namespace velum
