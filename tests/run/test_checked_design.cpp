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
