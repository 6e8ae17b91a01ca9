#pragma once
// The options of `velum design`, shared with `velum serve` (which designs the
// same way and saves the same folder): the flags and the library's options
// they give.
#include <string>

#include "cli.hpp"
#include "fabrication.hpp"
#include "simulation.hpp"
#include "velum/run/checked_design.hpp"
#include "velum/support/supports.hpp"

namespace velum::app {

struct DesignArgs {
  InputArgs input;
  std::string output;
  std::string ground = "none";
  std::string working = "auto";
  std::string edges = "cable";
  std::string symmetry = "auto";
  std::string boundary = "auto";
  std::string masts = "auto";
  std::string creases = "25";
  FabricationArgs fab;
  bool no_patterns = false;
  bool json = false, force = false, quiet = false, exact = false, no_simplify = false, no_finalize = false,
       no_anchor_descent = false, no_match_seams = false;
  bool ropes = false;        // --ropes: poles, ropes and ground anchors (support stage)
  SupportOptions supports;
  SimulationArgs sim;
  bool no_simulate = false;
  std::string edits;  // --edits FILE
  DesignParams params;
};

/// Adds the input and every design flag (not -o, --json, --force, -q: each
/// command adds its own).
void add_design_options(CLI::App* sub, DesignArgs& a);

/// The design options given to sub, as arguments that give them again: the
/// input file made absolute, then each flag as given (not the command's own:
/// -o, --json, --force, -q, --edits, --port, --web). design.json keeps them
/// (input.command) for `velum serve DESIGN_DIR`.
std::vector<std::string> design_command(const CLI::App& sub);

/// The design parameters of the flags, before any edit; throws
/// InvalidInputError naming a bad value.
DesignParams design_params(const DesignArgs& a);

/// The whole run's options for params (design_params, with edits applied or
/// not), validated; edits is the edit list already in params (null for none).
CheckedDesignOptions checked_design_options(const DesignArgs& a, const DesignParams& params,
                                            const nlohmann::json& edits);

}  // namespace velum::app
