#pragma once
// The simulation flags of `velum simulate` and `velum design`, and the model
// of a design folder's files (the check itself: run/simulation_check.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/report/preview.hpp"
#include "velum/run/simulation_check.hpp"
#include "velum/simulate/simulate.hpp"

namespace velum::app {

struct SimulationArgs {
  std::string material = "pvc";
  double E_mpa = 0;          ///< > 0 overrides the material's E (with its thickness; the warp's when orthotropic)
  double E_weft_mpa = 0;     ///< > 0: orthotropic, E across the warp
  double G_mpa = 0;          ///< > 0: orthotropic, the in-plane shear modulus
  double nu = -1;            ///< >= 0 overrides
  double thickness_mm = 0;   ///< > 0 overrides
  double density = 0;        ///< kg/m^3, > 0 overrides the weight
  std::string gravity = "on";
  double wind_pressure = 0;  ///< kPa
  std::string wind_direction = "1,0,0";
  double snow = 0;           ///< kPa
  double max_slack_pct = 1.0;
  int max_iterations = 200;
  double time_limit_s = 60;
};

void add_simulation_options(CLI::App* sub, SimulationArgs& args);
/// The material after the overrides; throws InvalidInputError for bad values.
Material simulation_material(const SimulationArgs& args);
/// Options of simulate(): delta is the design's (fraction of the diagonal).
SimulateOptions simulate_options(const SimulationArgs& args, double delta, int threads);

/// Metres per model unit for --units and --scale.
double metres_per_unit(const std::string& units, double scale);

/// The model of a design folder (membrane.obj with its vt patterns and
/// patch groups, layout.ply as the target, design.json for anchors, cables,
/// units and compensation). Throws InvalidInputError naming the file.
SimulationInput read_simulation_input(const std::string& dir, const nlohmann::json& design_doc);

}  // namespace velum::app
