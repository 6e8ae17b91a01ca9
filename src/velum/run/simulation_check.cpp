#include "velum/run/simulation_check.hpp"

#include <cmath>
#include <map>

#include "velum/core/errors.hpp"
#include "velum/core/text.hpp"
#include "velum/mesh/io.hpp"
#include "velum/pipeline/pattern_pieces.hpp"
#include "velum/pipeline/simulation_input.hpp"
#include "velum/report/design_files.hpp"

namespace velum {

SimulationInput cut_simulation_input(const DesignResult& r, const PatternsResult* roll, double warp_shrink,
                                     double weft_shrink, double prestress, double mpu) {
  std::map<int, double> angle;
  if (roll) {
    for (const Pattern& p : roll->patterns) angle.emplace(p.id, p.warp_angle);
  } else {  // no patterns cut: the curvature warp they would get, where a patch has one
    for (const PatternPiece& p : pattern_pieces(r))
      if (std::isfinite(p.warp_angle)) angle.emplace(p.id, p.warp_angle);
  }
  return simulation_input(r, angle, warp_shrink, weft_shrink, prestress, mpu);
}

PreviewFile simulation_preview(const SimulationResult& r, const SimulateOptions& o) {
  const int nf = r.simulated.num_faces();
  std::vector<std::uint32_t> colors(nf);
  const double red = 100 * o.delta;
  for (int f = 0; f < nf; ++f) {
    const FabricState s = r.recovered_state[f];
    if (s == FabricState::Slack) {
      colors[f] = 0x2F6FE0;
    } else if (s == FabricState::Wrinkled) {
      colors[f] = 0x9CC8F0;
    } else {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += r.vertex_deviation_pct(r.simulated.F(f, k)) / 3;
      colors[f] = heat_color(d / red);
    }
  }
  FaceMapLegend legend;
  legend.title = "simulation: the cut patterns welded, pinned and tensioned; deviation from the target";
  legend.caption = "% of the diagonal (red = delta " + format_double("%.2f", red) + "%); blue: slack, light blue: wrinkled";
  legend.stats = std::string(r.valid ? "valid" : "INVALID") + ": Max E " + format_double("%.2f%%", r.target_max_pct) +
                 "  Avg E " + format_double("%.2f%%", r.target_avg_pct) + "  slack " + format_double("%.2f%%", r.slack_pct) +
                 "  wrinkled " + format_double("%.1f%%", r.wrinkled_pct) + "  stress max " + format_double("%.2f kN/m", r.stress_max);
  legend.red_value = red;
  legend.step = red >= 2 ? 1.0 : 0.5;
  return {"preview-simulation.png", "Simulation", encode_png(render_face_map(r.simulated, colors, legend))};
}

void write_simulation_files(const std::string& dir, const SimulationResult& r, const nlohmann::json& doc,
                            const PreviewFile& preview) {
  write_obj(dir + "/simulated.obj", r.simulated);
  write_json(dir + "/simulation.json", doc);
  write_preview_file(dir, preview);
}

}  // namespace velum
