// velum design INPUT|--example NAME [-o DIR] [--delta D] ... : the whole method.
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "design_args.hpp"
#include "velum/core/errors.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/run/checked_design.hpp"

namespace velum::app {

void print_table_row(const DesignSummary& s, std::FILE* out) {
  std::fprintf(out, "%-4s %-4s %-7s %-7s %-7s %-7s %-7s %-6s %s\n", "#P", "#A", "AvgE", "MaxE", "AvgD", "MaxD",
               "delta", "seams", "time");
  std::fprintf(out, "%-4d %-4d %-7.2f %-7.2f %-7.2f %-7.2f %-7.2f %-6.2f %.2fs\n", s.patches, s.anchors,
               s.avg_error_pct, s.max_error_pct, s.avg_distortion_pct, s.max_distortion_pct, s.delta_pct,
               s.seam_length, s.time_s);
}

void register_design(CLI::App& app, Registry& registry) {
  auto a = std::make_shared<DesignArgs>();
  auto* sub = app.add_subcommand("design", "Design a tensile structure: patches, anchors and flat patterns");
  add_design_options(sub, *a);
  sub->add_option("-o,--output", a->output, "Output folder (default INPUTNAME.velum)");
  sub->add_flag("--json", a->json, "Print the summary as JSON on stdout");
  sub->add_flag("--force", a->force, "Replace an existing output folder");
  sub->add_flag("-q,--quiet", a->quiet, "No progress on stderr");

  registry.add(sub, [a, sub]() {
    const DesignParams base = design_params(*a);
    DesignParams params = base;
    nlohmann::json edits;
    if (!a->edits.empty()) {
      edits = read_json_file(a->edits);
      apply_edits(edits, params, a->edits);
    }
    CheckedDesignOptions o = checked_design_options(*a, params, edits);
    if (!edits.is_null()) o.layout_params = layout_params(edits, base, a->edits);  // anchor edits keep a layout
    o.input.command = design_command(*sub);  // for velum serve DESIGN_DIR

    const Surface surface = load_input(a->input);
    o.input.warnings = surface.report.warnings;
    const std::string out_dir = a->output.empty() ? input_stem(a->input) + ".velum" : a->output;
    OutputDir dir(out_dir, a->force);  // fails early when the folder exists
    const bool quiet = a->quiet;
    const CheckedDesign d = design_and_check(surface.mesh, o, stderr_progress(quiet), [quiet](bool warning, const std::string& line) {
      if (warning || !quiet) std::cerr << "velum design: " << (warning ? "warning: " : "") << line << "\n";
    });
    write_design_folder(dir.path(), d);
    dir.commit();

    const nlohmann::json& doc = d.doc;
    if (a->json) {
      print_json(doc["summary"]);
    } else if (!a->quiet) {
      print_table_row(d.result.summary, stdout);
      if (doc.contains("simulation")) {
        const auto& sim = doc["simulation"];
        std::printf("simulation (%s): %s, Max E %.2f%% (delta %.2f%%), slack %.2f%%, wrinkled %.1f%%, strain max %.2f%%, "
                    "anchor force max %.3g kN\n",
                    sim["material"]["name"].get<std::string>().c_str(), sim["valid"].get<bool>() ? "valid" : "INVALID",
                    sim["deviation"]["target_max_pct"].get<double>(), sim["delta_pct"].get<double>(),
                    sim["slack_pct"].get<double>(), sim["wrinkled_pct"].get<double>(),
                    sim["strain"]["max_pct"].get<double>(), sim["max_anchor_force_kN"].get<double>());
      }
    }
    if (!d.result.valid) {
      std::cerr << "velum design: no valid design: " << d.result.reason << " (the best layout is in " << out_dir
                << ", marked invalid)\n";
      return int(kNoDesign);
    }
    if (!a->quiet) std::cerr << "velum design: wrote " << out_dir << "\n";
    return int(kOk);
  });
}

}  // namespace velum::app
