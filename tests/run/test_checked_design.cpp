// The whole of `velum design` as a library function (run/checked_design.hpp):
// a checked design carries its cut patterns and the simulation of them, which
// keeps within the requested delta; the folder holds every file; the options
// are checked before the work; the fabrication's notes and pieces round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "velum/core/errors.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/pipeline/pattern_pieces.hpp"
#include "velum/report/html.hpp"
#include "velum/run/checked_design.hpp"
#include "run/sail.hpp"

using namespace velum;
using velum::test::sail;
using velum::test::sail_options;
namespace fs = std::filesystem;

namespace {

std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("velum_run_test_" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST(CheckedDesign, CutPatternsAreSimulatedWithinTheRequestedDelta) {
  const CheckedDesignOptions o = sail_options();
  std::set<std::string> stages;
  const CheckedDesign d =
      design_and_check(sail(), o, [&](std::string_view stage, double, std::string_view) { stages.emplace(stage); });
  ASSERT_TRUE(d.result.valid) << d.result.reason;
  ASSERT_TRUE(d.fabrication.has_value());
  ASSERT_TRUE(d.simulation.has_value());
  EXPECT_TRUE(stages.count("simulate"));
  // The simulated cloth keeps within delta of the input, two-sided, and its cut seams match.
  EXPECT_TRUE(d.simulation->valid) << d.simulation->reason;
  EXPECT_LE(d.simulation->target_max_pct, 100 * o.params.delta_max);
  EXPECT_GT(d.simulation->target_max_pct, 0.0);
  EXPECT_LT(d.doc["fabrication"]["seam_mismatch_pct"].get<double>(), 0.1);
  EXPECT_EQ(d.doc["fabrication"]["patterns"].get<int>(), d.result.summary.patches);
  // The compensation is the material's strain at the prestress (pvc: warp stiffer than weft).
  const auto comp = d.doc["fabrication"]["compensation_percent"];
  const Shrink shrink = prestress_shrink(o.simulation.material, o.params.prestress);
  EXPECT_DOUBLE_EQ(comp[0].get<double>(), 100 * shrink.warp);
  EXPECT_DOUBLE_EQ(comp[1].get<double>(), 100 * shrink.weft);
  EXPECT_GT(comp[1].get<double>(), comp[0].get<double>());
  EXPECT_EQ(d.doc["summary"]["simulation"]["valid"].get<bool>(), true);
  EXPECT_EQ(d.attempts, 1);
  EXPECT_EQ(d.doc["input"]["faces"].get<int>(), sail().num_faces());
}

TEST(CheckedDesign, TheFolderHoldsEveryFileAndDesignJsonIsTheDocument) {
  CheckedDesignOptions o = sail_options();
  o.supports = true;
  const CheckedDesign d = design_and_check(sail(), o);
  ASSERT_TRUE(d.result.valid) << d.result.reason;
  ASSERT_TRUE(d.supports.has_value());
  EXPECT_EQ(d.doc["supports"]["anchor_forces_from"], "simulation");
  TempDir tmp;
  write_design_folder(tmp.path.string(), d);
  const std::set<std::string> expected = {
      "anchors.csv",   "design.json",  "edges.obj",   "layout.ply",  "membrane.obj",  "patterns.dxf",
      "patterns.pdf",  "patterns.svg", "pieces.json", "poles.csv",   "ropes.csv",     "ropes.obj",
      "report.html",   "seams.obj",    "simulated.obj", "simulation.json", "preview-distortion.png",
      "preview-error.png", "preview-layout.png", "preview-patterns.png", "preview-simulation.png",
      "preview-smoothness.png"};
  EXPECT_EQ(files_in(tmp.path), expected);
  std::ifstream in(tmp.path / "design.json");
  EXPECT_EQ(nlohmann::json::parse(in), d.doc);
  // pieces.json gives back the pieces the patterns were cut from.
  std::ifstream pin(tmp.path / "pieces.json");
  const auto pieces = pieces_from_json(nlohmann::json::parse(pin), "pieces.json");
  const auto made = pattern_pieces(d.result);
  ASSERT_EQ(pieces.size(), made.size());
  for (size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_EQ(pieces[i].id, made[i].id);
    EXPECT_EQ(pieces[i].edge_seam, made[i].edge_seam);
    EXPECT_LT((pieces[i].uv - made[i].uv).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(CheckedDesign, WithoutPatternsAndSimulationOnlyTheDesignIsWritten) {
  CheckedDesignOptions o = sail_options();
  o.patterns = false;
  o.simulate = false;
  o.fabrication.warp = "diagonal";  // not checked: no patterns are cut
  const CheckedDesign d = design_and_check(sail(), o);
  ASSERT_TRUE(d.result.valid) << d.result.reason;
  EXPECT_FALSE(d.fabrication || d.simulation || d.supports);
  EXPECT_FALSE(d.doc.contains("fabrication") || d.doc.contains("simulation"));
  TempDir tmp;
  write_design_folder(tmp.path.string(), d);
  const auto names = files_in(tmp.path);
  EXPECT_FALSE(names.count("patterns.svg") || names.count("simulation.json") || names.count("preview-simulation.png"));
  EXPECT_TRUE(names.count("design.json") && names.count("report.html") && names.count("preview-patterns.png"));
}

TEST(CheckedDesign, PatchesLeftBeyondTheStretchLimitAreDesignedAgainWithSofterBending) {
  // two_peak with at most 6 paths at delta 2.5%: its patches stay smooth and
  // within delta but beyond the stretch limits at the default bending length.
  // (At most 3 paths at 2% did until the tether left the working mesh's
  // distance to the input out of delta; then that design was valid.)
  const TriMesh m = make_example("two_peak");
  CheckedDesignOptions o;
  o.input.path = "example:two_peak";
  o.version = "test";
  o.params.max_paths = 6;
  o.params.delta_max = 0.025;
  o.patterns = false;
  o.simulate = false;
  const DesignResult first = design(m, o.params);
  ASSERT_FALSE(first.valid);
  const UnsolvedCounts& u = first.summary.unsolved;
  int unsolved = 0;
  for (const PatchVerdict& v : first.patch_verdicts) unsolved += !v.solved;
  EXPECT_EQ(u.total(), unsolved);
  EXPECT_GT(u.stretch, 0);
  EXPECT_EQ(u.beyond_delta + u.not_disks + u.not_bijective, 0);

  std::vector<std::string> notes;
  const CheckedDesign d = design_and_check(m, o, {}, [&](bool, const std::string& line) { notes.push_back(line); });
  ASSERT_TRUE(d.result.valid) << d.result.reason;
  EXPECT_EQ(d.attempts, 2);
  EXPECT_EQ(d.result.summary.unsolved.total(), 0);
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes.front().find("bending length 0.05% (was 0.1%)"), std::string::npos) << notes.front();
  // design.json says what was asked and what designed it, and why.
  EXPECT_DOUBLE_EQ(d.doc["params"]["bending_length"].get<double>(), o.params.bending_length);
  EXPECT_DOUBLE_EQ(d.doc["params"]["design_bending_length"].get<double>(), 0.5 * o.params.bending_length);
  EXPECT_EQ(d.doc["softer_bending"]["first_reason"].get<std::string>(), first.reason);
  EXPECT_EQ(d.doc["summary"]["unsolved"]["stretch"].get<int>(), 0);
  // ... and so does the report.
  const std::string page = report_html(d.result, d.doc, {});
  EXPECT_NE(page.find("<p id=\"velum-softer-bending\">Designed with bending length 0.05% of the diagonal (asked 0.1%)"),
            std::string::npos);
  // The softer design keeps every rule: patterns within the stretch limits,
  // the membrane within delta (two-sided), no creased edge beyond the allowance.
  ASSERT_EQ(d.result.patterns.size(), static_cast<size_t>(d.result.summary.patches));
  for (const PatchMap& pm : d.result.patterns) {
    EXPECT_TRUE(pm.bijective);
    EXPECT_LE(pm.avg_d, 100 * o.params.max_avg_stretch);
    EXPECT_LE(pm.max_d, 100 * o.params.max_max_stretch);
    EXPECT_TRUE(pm.smoothness.smooth);
  }
  EXPECT_LE(d.result.summary.max_error_pct, 100 * o.params.delta_max);
}

TEST(CheckedDesign, BadOptionsAreRefusedBeforeTheWork) {
  const auto refused = [](const CheckedDesignOptions& o, const std::string& what) {
    try {
      design_and_check(sail(), o);
    } catch (const InvalidInputError& e) {
      return std::string(e.what()).find(what) != std::string::npos;
    }
    return false;
  };
  CheckedDesignOptions o = sail_options();
  o.fabrication.warp = "diagonal";
  EXPECT_TRUE(refused(o, "--warp diagonal"));
  o = sail_options();
  o.fabrication.patterns.nesting.roll_width_mm = 0;
  EXPECT_TRUE(refused(o, "--roll-width"));
  o = sail_options();
  o.auto_compensation = false;
  o.fabrication.patterns.weft_shrink_percent = 60;
  EXPECT_TRUE(refused(o, "--compensation"));
  o = sail_options();
  o.params.delta_max = -1;
  EXPECT_TRUE(refused(o, "delta"));
}

TEST(Fabrication, APatternWiderThanTheRollGoesOnAWiderSheetWithANote) {
  const CheckedDesign d = design_and_check(sail(), [] {
    CheckedDesignOptions o = sail_options();
    o.simulate = false;
    return o;
  }());
  ASSERT_TRUE(d.result.valid) << d.result.reason;
  FabricationOptions f;
  f.patterns.panels = false;
  f.patterns.nesting.roll_width_mm = 200;  // the sail is ~10 m across at 1 unit = 1 m
  const Fabrication made = make_fabrication(pattern_pieces(d.result), f);
  ASSERT_EQ(made.notes.size(), 1u);
  EXPECT_NE(made.notes[0].find("wider than the 200"), std::string::npos) << made.notes[0];
  EXPECT_GT(made.patterns.roll_width_mm, 200.0);
  EXPECT_EQ(made.summary["requested_roll_width_mm"].get<double>(), 200.0);
  // With panels (the default) it is split into cloth panels that fit the roll instead.
  f.patterns.panels = true;
  const Fabrication panels = make_fabrication(pattern_pieces(d.result), f);
  EXPECT_GT(panels.patterns.num_split, 0);
  EXPECT_EQ(panels.patterns.roll_width_mm, 200.0);
  EXPECT_GE(panels.summary["pdf_pages"].get<int>(), 1);
}
