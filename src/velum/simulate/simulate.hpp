#pragma once
// The check of a design (`velum simulate`, and `velum design` by default):
// the cut patterns, welded along their seams, pinned at the anchors, held by
// the edge cables and tensioned, relaxed to static equilibrium under
// prestress and loads (physics/equilibrium.hpp). The rest shape of every
// face is its triangle on the flat cutting pattern after the prestress
// compensation, so the simulated shape is the one the cloth takes, not the
// one it was designed to take; the verdict compares them.
//
// Units: the model is in the design's length units, converted to metres by
// metres_per_unit; forces are in kN, stresses (force per length) in kN/m,
// pressures in kN/m^2 (kPa).
#include <string>
#include <string_view>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/physics/equilibrium.hpp"

namespace velum {

/// A coated fabric, as a membrane of stiffness E t: isotropic, or
/// orthotropic with its own stiffness across the warp and in shear (the
/// warp of every pattern is its warp_angle, fabricate/pattern_pieces).
struct Material {
  std::string name;
  std::string description;
  std::string source;               ///< where the figures come from
  double stiffness = 0;             ///< E t, kN/m (along the warp when orthotropic)
  double poisson = 0.3;             ///< nu (nu_12: weft strain per warp strain when orthotropic)
  double thickness_mm = 1;
  double weight = 1;                ///< kg/m^2
  double strength = 0;              ///< tensile strength (the weaker of warp and weft), kN/m
  /// Orthotropic (both > 0): E t across the warp and the shear stiffness
  /// G t, kN/m; 0 = isotropic.
  double stiffness_weft = 0, shear_stiffness = 0;
  bool orthotropic() const { return stiffness_weft > 0 && shear_stiffness > 0; }
};

/// The built-in materials (README "Simulation" lists them with sources).
std::vector<Material> builtin_materials();
/// The built-in material of that name; throws InvalidInputError listing the
/// names for an unknown one.
Material find_material(std::string_view name);

/// The rest-shape shrink along the warp and the weft (fractions) that puts
/// the fabric under the isotropic prestress p (kN/m) when stretched back to
/// its designed size: the Green strains E = C^-1 (p, p, 0) in the warp/weft
/// frame, lambda^2 = 1 + 2 E, shrink = 1 - 1 / lambda. Isotropic: both are
/// lambda^2 = 1 + 2 p (1 - nu) / (E t).
struct Shrink {
  double warp = 0, weft = 0;
};
Shrink prestress_shrink(const Material& m, double prestress);

/// Flat rest corners (#F by 6, u0 v0 u1 v1 u2 v2) from a uv map: uv rows
/// per face corner (uv_faces #F by 3) shrunk by warp and weft fractions along
/// each patch's warp direction (warp_angle per patch, radians in the uv
/// plane; empty = 0) and oriented counter-clockwise (a patch flattened
/// mirrored is mirrored back). Throws InvalidInputError for bad sizes.
Eigen::MatrixXd pattern_rest(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& uv_faces,
                             const std::vector<int>& face_patch, const std::vector<double>& warp_angle,
                             double warp_shrink, double weft_shrink);

/// An edge cable between anchors along the membrane's boundary.
struct SimCable {
  std::vector<int> vertices;        ///< polyline of membrane vertices
  double tension = 0;               ///< design tension, kN (its rest length is shortened to reach it)
};

struct SimulationInput {
  TriMesh target;                   ///< the surface the design approximates
  TriMesh design;                   ///< the designed membrane (start of the relaxation), same units
  Eigen::MatrixXd rest;             ///< #F by 6 cut-pattern corners of every face of design (pattern_rest)
  std::vector<int> face_patch;      ///< #F patch ids (for the per-patch figures)
  std::vector<int> anchors;         ///< pinned vertices of design
  std::vector<SimCable> cables;
  double metres_per_unit = 1.0;
  /// The compensation rest was built with (fractions), for the reports.
  double warp_shrink = 0, weft_shrink = 0;
};

struct SimulateOptions {
  Material material;
  bool gravity = true;              ///< self-weight, -z
  double wind_pressure = 0;         ///< kPa on the faces facing the wind, times cos(angle to wind_dir)
  Vec3 wind_direction = Vec3(1, 0, 0);
  double snow = 0;                  ///< kPa per horizontal projected area, -z
  double cable_stiffness = 10000;   ///< EA of the edge cables, kN (a 10-12 mm steel strand)
  /// Verdict: the simulated shape within delta of the target (fraction of
  /// its bbox diagonal, two-sided maximum) and at most this share of the
  /// area slack (no tension in any direction).
  double delta = 0.02;
  double max_slack_pct = 1.0;
  /// The design prestress (kN/m): the scale of "no tension" in the states.
  double prestress_reference = 1.0;
  FabricOptions solver;
  int threads = 0;  ///< distance queries and the solver (for its own 0)
};

struct SimulationResult {
  bool converged = false;
  bool valid = false;
  std::string reason;               ///< why not valid: which check failed (empty when valid)
  TriMesh simulated;                ///< equilibrium shape, model units
  FabricResult equilibrium;    ///< in metres and kN
  double target_avg_pct = 0, target_max_pct = 0;  ///< two-sided vs the target, % of its diagonal
  double design_avg_pct = 0, design_max_pct = 0;  ///< two-sided vs the designed membrane
  double max_displacement_pct = 0;  ///< largest vertex move from the design, % of the diagonal
  Eigen::VectorXd vertex_deviation_pct;           ///< #V distance of each simulated vertex to the target, %
  double strain_avg_pct = 0, strain_max_pct = 0;  ///< first principal strain: area-weighted mean, max
  double stress_avg = 0, stress_max = 0;          ///< first principal stress, kN/m
  double strength_ratio = 0;        ///< stress_max / material strength
  /// Of the area, by the recovered states (each face's stress tensor
  /// averaged with its edge neighbours'): slack = no tension, wrinkled =
  /// tension in one direction only (below 0.1% of the prestress).
  double slack_pct = 0, wrinkled_pct = 0;
  double element_slack_pct = 0, element_wrinkled_pct = 0;  ///< by the raw element states
  std::vector<FabricState> recovered_state;       ///< #F
  double load_total = 0;            ///< sum of the vertical loads, kN (down positive)
  std::vector<Vec3> anchor_forces;  ///< per anchor (input order), kN: the force the membrane puts on it
  std::vector<double> cable_max, cable_mean;      ///< per cable, kN
  double time_s = 0;
};

/// Builds and solves the model. Throws InvalidInputError for inconsistent
/// input or options; never throws for a model that does not converge (the
/// result says so, valid = false).
SimulationResult simulate(const SimulationInput& input, const SimulateOptions& options);

}  // namespace velum
