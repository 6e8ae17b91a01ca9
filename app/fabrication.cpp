#include "fabrication.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli.hpp"
#include "velum/core/errors.hpp"

namespace velum::app {

void add_fabrication_options(CLI::App* sub, FabricationArgs& a) {
  sub->add_option("--units", a.units, "Real unit of the model coordinates x scale: mm, cm, m or in")
      ->capture_default_str();
  sub->add_option("--scale", a.scale, "Model units to real size (in --units)")->capture_default_str();
  sub->add_option("--allowance", a.allowance_mm, "Seam allowance in mm at real size")->capture_default_str();
  sub->add_option("--hem", a.hem_mm, "Allowance of free edges in mm (default: the seam allowance)");
  sub->add_option("--compensation", a.compensation,
                  "Prestress compensation WARP,WEFT in percent, or auto: the strain of the prestress in the "
                  "material (velum design: --prestress and --material; velum patterns: as the design recorded)")
      ->capture_default_str();
  sub->add_option("--mark-spacing", a.mark_spacing_mm, "Matching marks along seams every N mm")
      ->capture_default_str();
  sub->add_option("--roll-width", a.roll_width_mm, "Fabric roll width in mm")->capture_default_str();
  sub->add_option("--warp", a.warp,
                  "Warp direction of each pattern: curvature (along the patch's principal curvature, as the main "
                  "stress; the outline's long side where the patch is nearly isotropic), outline (the long side of "
                  "the outline) or u (the flattening's u axis)")
      ->check(CLI::IsMember({"curvature", "outline", "u"}))
      ->capture_default_str();
  sub->add_flag("--free-rotation", a.free_rotation, "Let the nesting rotate patterns freely (warp not along the roll)");
  sub->add_option("--page-length", a.page_length_mm, "Roll length per PDF page in mm")->capture_default_str();
  sub->add_flag("--no-panels", a.no_panels,
                "Keep patterns wider than the roll whole (nested on a wider sheet) instead of cloth panels");
  sub->add_option("--panel-overlap", a.panel_overlap_mm,
                  "Weld overlap in mm at the panel seams of a pattern split into cloth panels (default: --allowance)");
}

FabricationOptions fabrication_options(const FabricationArgs& a) {
  FabricationOptions f;
  PatternOptions& o = f.patterns;
  o.units = parse_length_unit(a.units);
  o.scale = a.scale;
  o.allowance_mm = a.allowance_mm;
  o.hem_mm = a.hem_mm;
  double warp = 0, weft = 0;
  char extra = 0;
  if (a.compensation == "auto") {
    warp = a.auto_compensation_percent[0];
    weft = a.auto_compensation_percent[1];
  } else if (std::sscanf(a.compensation.c_str(), "%lf,%lf%c", &warp, &weft, &extra) != 2)
    throw InvalidInputError("--compensation " + a.compensation + ": expected WARP,WEFT in percent, e.g. 2,1");
  o.warp_shrink_percent = warp;
  o.weft_shrink_percent = weft;
  o.mark_spacing_mm = a.mark_spacing_mm;
  o.nesting.roll_width_mm = a.roll_width_mm;
  o.nesting.free_rotation = a.free_rotation;
  o.panels = !a.no_panels;
  o.panel_overlap_mm = a.panel_overlap_mm;
  f.warp = a.warp;
  f.page_length_mm = a.page_length_mm;
  validate(f);
  return f;
}

void register_patterns(CLI::App& app, Registry& registry) {
  struct Args {
    std::string dir;
    FabricationArgs fab;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("patterns", "Re-make the cutting patterns of an existing design folder");
  sub->add_option("design_dir", a->dir, "A folder written by velum design")->required();
  add_fabrication_options(sub, a->fab);
  registry.add(sub, [a]() {
    namespace fs = std::filesystem;
    const auto pieces = pieces_from_json(read_folder_json(a->dir, "pieces.json"), a->dir + "/pieces.json");
    FabricationArgs fab = a->fab;
    {
      std::ifstream din((fs::path(a->dir) / "design.json").string());
      const nlohmann::json d = nlohmann::json::parse(din, nullptr, false);
      for (const char* block : {"fabrication", "simulation"})
        if (d.is_object() && d.contains(block) && d[block].contains("compensation_percent")) {
          const auto& c = d[block]["compensation_percent"];
          for (int k = 0; k < 2; ++k) fab.auto_compensation_percent[k] = c.at(c.size() > 1 ? k : 0).get<double>();
          break;
        }
    }
    const Fabrication made = make_fabrication(pieces, fabrication_options(fab));
    replace_in_folder(a->dir, {"patterns.svg", "patterns.dxf", "patterns.pdf", "pieces.json"},
                      [&](const std::string& tmp) { write_fabrication_files(tmp, made); });
    const nlohmann::json& summary = made.summary;
    print_json(summary);
    return int(kOk);
  });
}

}  // namespace velum::app
