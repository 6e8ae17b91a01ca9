#pragma once
// The whole of `velum design` as one function, shared by the command line and
// the Python module: the design, its cut patterns, the simulation check of
// those patterns with its retries, and the supports; then the design folder's
// files. The command line only parses options, prints and makes the folder.
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "velum/pipeline/design.hpp"
#include "velum/report/design_files.hpp"
#include "velum/report/preview.hpp"
#include "velum/run/fabrication.hpp"
#include "velum/simulate/simulate.hpp"
#include "velum/support/supports.hpp"

namespace velum {

struct CheckedDesignOptions {
  DesignParams params;
  /// What design.json says of the input: path, units, the cleaning's warnings
  /// (the vertex and face counts and the diagonal are filled in).
  DesignInput input;
  std::string version;               ///< of the program, in design.json
  bool patterns = true;              ///< cut the patterns (fabrication)
  FabricationOptions fabrication;    ///< units and scale also give the simulation's metres per unit
  /// The compensation (fabrication.patterns warp/weft_shrink_percent) is the
  /// strain of params.prestress in the simulation's material.
  bool auto_compensation = true;
  bool simulate = true;              ///< the check a valid design must pass
  /// Material (default pvc, as `velum design`) and loads; delta (the
  /// requested delta_max), the prestress reference and the threads come from params.
  SimulateOptions simulation = [] {
    SimulateOptions so;
    so.material = find_material("pvc");
    return so;
  }();
  bool supports = false;             ///< poles, ropes and ground anchors
  SupportOptions support;            ///< prestress and threads come from params
  /// The designer's edit list already applied to params (pipeline/edits.hpp):
  /// written into the folder as edits.json; null when there is none.
  nlohmann::json edits;
  /// When the edits end with ones that keep the layout (pipeline/edits.hpp
  /// layout_params): the parameters of the design whose layout the design
  /// keeps (design_on_layout), and that design when the caller has it (the
  /// editor); else it is designed first.
  std::optional<DesignParams> layout_params;
  std::shared_ptr<const DesignResult> layout_design;
};

/// Throws InvalidInputError naming the bad option (before any long work).
void validate(const CheckedDesignOptions& o);

struct CheckedDesign {
  DesignResult result;               ///< valid and reason include the simulation's verdict
  nlohmann::json doc;                ///< design.json
  std::optional<Fabrication> fabrication;
  std::optional<SimulationResult> simulation;
  nlohmann::json simulation_doc;     ///< simulation.json, when simulated
  std::vector<PreviewFile> extra_previews;  ///< preview-simulation.png, when simulated
  std::optional<SupportResult> supports;
  nlohmann::json edits;              ///< CheckedDesignOptions::edits (edits.json)
  /// The design whose layout was kept (CheckedDesignOptions::layout_params), else null.
  std::shared_ptr<const DesignResult> layout_design;
  int attempts = 0;                  ///< designs computed (softer bending, symmetry dropped, tighter retries)
};

/// For the user, as the work goes: notes (a wider sheet, the retries) and
/// warnings (no cutting patterns), one line each.
using LogFn = std::function<void(bool warning, const std::string& line)>;

/// Designs `input` (the cleaned input surface) and checks the design: its cut
/// patterns, compensated for the material, are simulated welded, pinned and
/// tensioned, and must stay within the requested delta. A design that fails
/// only on patches beyond the stretch limits is designed once more with half
/// the bending length (kept when valid, or valid until its simulation). When
/// the simulation fails a symmetric design is tried without symmetry, and a design whose simulated
/// shape moved out of delta is designed again with delta tightened by the
/// overshoot and less mean stretch (twice at most); the first valid design is
/// kept, else the first design. progress is called as by design(); its throw
/// stops the work.
CheckedDesign design_and_check(const TriMesh& input, const CheckedDesignOptions& options,
                               const ProgressFn& progress = {}, const LogFn& log = {});

/// Writes everything `velum design` writes into the existing folder dir:
/// design.json, the meshes, anchors, cables, the patterns, the simulation,
/// the supports, the edit list, the previews and report.html. Throws IOError naming the
/// file that cannot be written.
void write_design_folder(const std::string& dir, const CheckedDesign& d);

}  // namespace velum
