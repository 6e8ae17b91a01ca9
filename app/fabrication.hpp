#pragma once
// The fabrication flags of `velum design` and `velum patterns` (the outputs
// themselves are made by run/fabrication.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "velum/run/fabrication.hpp"

namespace velum::app {

struct FabricationArgs {
  std::string units = "m";
  double scale = 1.0;
  double allowance_mm = 10.0;
  double hem_mm = -1.0;
  /// WARP,WEFT in percent, or "auto": auto_compensation_percent (warp, weft)
  /// (the strain of the design prestress in the simulation's material).
  std::string compensation = "auto";
  double auto_compensation_percent[2] = {0, 0};  ///< warp, weft
  double mark_spacing_mm = 500.0;
  double roll_width_mm = 1500.0;
  bool free_rotation = false;
  /// Warp of each pattern: "curvature" (along its patch's principal curvature
  /// direction, the outline's long side where the patch has none: the
  /// pieces' warp_angle), "outline" (the long side of the outline's minimal
  /// rectangle) or "u" (the flattening's +u).
  std::string warp = "curvature";
  double page_length_mm = 2000.0;
  bool no_panels = false;          ///< keep whole patterns (one wider than the roll goes on a wider sheet, with a note)
  double panel_overlap_mm = -1.0;  ///< weld overlap at panel seams; negative = the seam allowance
};

void add_fabrication_options(CLI::App* sub, FabricationArgs& args);
/// The library's options from the flags; throws InvalidInputError naming a bad one.
FabricationOptions fabrication_options(const FabricationArgs& args);

}  // namespace velum::app
