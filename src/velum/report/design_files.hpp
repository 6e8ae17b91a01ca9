#pragma once
// The files of a design folder (DESIGN.md "Who uses it and what they get"):
// design.json, membrane.obj, layout.ply, seams.obj, anchors.csv.
#include <nlohmann/json.hpp>
#include <string>

#include "velum/pipeline/design.hpp"
#include "velum/simulate/simulate.hpp"

namespace velum {

/// What design.json says about the input.
struct DesignInput {
  std::string path;         ///< file, or "example:NAME"
  int vertices = 0, faces = 0;
  double bbox_diagonal = 0;
  std::string units = "model";
  std::vector<std::string> warnings;  ///< from cleaning the input
  /// The design options as given to `velum design` (its arguments, the input
  /// made absolute), which `velum serve DESIGN_DIR` gives again; empty when
  /// the design did not come from the command line (not written then).
  std::vector<std::string> command;
};

/// design.json as a JSON value (schema 1). Timings are only under
/// "timings_s" and "summary.time_s", so two runs with the same input,
/// parameters and seed give the same document apart from those.
nlohmann::json design_json(const DesignResult& r, const DesignInput& input, const DesignParams& params,
                           const std::string& version);

/// Writes j (indented by 2, a newline at the end) to path; throws IOError when it cannot.
void write_json(const std::string& path, const nlohmann::json& j);

/// [x, y, z].
nlohmann::json vec_json(const Vec3& v);

/// simulation.json (schema 1).
nlohmann::json simulation_json(const SimulationResult& r, const SimulateOptions& o, const SimulationInput& in);

/// The "summary" object of design.json.
nlohmann::json summary_json(const DesignSummary& s);
/// The smoothness block of design.json (summary.smoothness, patches[].smoothness).
nlohmann::json smoothness_json(const SmoothnessStats& s);

/// Deterministic distinct colour of patch i (RGB 0..255).
Eigen::Vector3i patch_color(int i);

/// Writes design.json, membrane.obj (v = final positions, vt = flat patterns
/// laid side by side, one `g patch_K` group per patch), layout.ply (target
/// coloured by patch), seams.obj (path polylines) and anchors.csv into the
/// folder dir (which must exist). Throws IOError when a write fails.
void write_design_files(const std::string& dir, const DesignResult& r, const nlohmann::json& design_doc);

/// The uv layout used in membrane.obj: all patterns side by side (#corners by 2)
/// and per face the three uv indices (#F by 3).
void pattern_uv_layout(const DesignResult& r, Eigen::MatrixX2d& uv, Eigen::MatrixX3i& uv_faces);

/// A quick-look SVG of the flat patterns' outlines side by side (model units,
/// not the fabrication export: see fabricate/export.hpp for that).
void write_outline_svg(const std::string& path, const DesignResult& r);

}  // namespace velum
