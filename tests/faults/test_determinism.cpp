// Determinism through the real binary: the same input and seed give the same
// design for --threads 1 and --threads 2 (design.json apart from the timings
// and the thread count itself, and the mesh files byte for byte).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_velum.hpp"

namespace fs = std::filesystem;
using velum_test::slurp;
using velum_test::run_velum;

namespace {

nlohmann::json comparable(const fs::path& design_json) {
  nlohmann::json j = nlohmann::json::parse(slurp(design_json));
  j.erase("timings_s");
  j["summary"].erase("time_s");
  j["params"].erase("threads");
  j["input"].erase("command");  // --threads is in it
  return j;
}

}  // namespace

TEST(Determinism, SameDesignForOneAndTwoThreads) {
  const fs::path d = velum_test::temp_dir("determinism");
  fs::remove_all(d / "t1");
  fs::remove_all(d / "t2");
  const std::string common = "design --example dome --resolution 12 -q --seed 3 -o ";
  const auto r1 = run_velum(common + (d / "t1").string() + " --threads 1", d);
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto r2 = run_velum(common + (d / "t2").string() + " --threads 2", d);
  ASSERT_EQ(r2.code, 0) << r2.err;

  const nlohmann::json a = comparable(d / "t1" / "design.json"), b = comparable(d / "t2" / "design.json");
  ASSERT_TRUE(a.contains("summary") && a.contains("anchors") && a.contains("patches"));
  EXPECT_GT(a["summary"]["patches"].get<int>(), 0);
  if (a != b) {
    // Name the first differing entries, not the whole documents.
    const nlohmann::json diff = nlohmann::json::diff(a, b);
    ADD_FAILURE() << "design.json differs between --threads 1 and 2: " << diff.dump().substr(0, 2000);
  }
  for (const char* f : {"membrane.obj", "layout.ply", "seams.obj", "anchors.csv", "pieces.json", "patterns.svg", "simulated.obj"}) {
    if (!fs::exists(d / "t1" / f) && !fs::exists(d / "t2" / f)) continue;
    EXPECT_EQ(slurp(d / "t1" / f), slurp(d / "t2" / f)) << f << " differs between --threads 1 and 2";
  }
}
