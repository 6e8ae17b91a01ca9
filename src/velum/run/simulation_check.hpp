#pragma once
// The simulation check of a design (DESIGN.md "Simulation"), shared by `velum
// design`, `velum simulate` and the Python module: the model of the cut
// patterns, the heat-map picture of the result and the files simulated.obj,
// simulation.json and preview-simulation.png.
#include <nlohmann/json.hpp>
#include <string>

#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/report/preview.hpp"
#include "velum/simulate/simulate.hpp"

namespace velum {

/// The model of design r as cut: rest shapes from r.patterns with the warp
/// directions of the nested patterns (roll) and the compensation (fractions,
/// warp and weft). Without a roll (no patterns cut): the curvature warp
/// pattern_pieces gives each patch that has one, else along u.
SimulationInput cut_simulation_input(const DesignResult& r, const PatternsResult* roll, double warp_shrink,
                                     double weft_shrink, double prestress, double metres_per_unit);

/// The heat map: deviation of the simulated shape from the target (red =
/// delta), slack faces blue, wrinkled faces light blue.
PreviewFile simulation_preview(const SimulationResult& r, const SimulateOptions& o);

/// Writes simulated.obj, simulation.json (doc) and the preview into dir.
/// Throws IOError naming the file that cannot be written.
void write_simulation_files(const std::string& dir, const SimulationResult& r, const nlohmann::json& doc,
                            const PreviewFile& preview);

}  // namespace velum
