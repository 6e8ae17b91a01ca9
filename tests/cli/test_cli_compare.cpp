// `velum compare` and the --remesh input option through the real binary:
// JSON keys and values on meshes with known distances, examples as inputs,
// error exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/run_velum.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/io.hpp"

namespace fs = std::filesystem;
using namespace velum;

namespace {

using CliRun = velum_test::Run;
using velum_test::shell_quote;
using velum_test::slurp;

fs::path temp_dir() {
  static const fs::path dir = velum_test::temp_dir("cli_compare");
  return dir;
}

std::string quote(const std::string& s) { return shell_quote(s); }

CliRun run_velum(const std::string& args) { return velum_test::run_velum(args, temp_dir()); }

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

}  // namespace

TEST(CliCompare, MeshWithItselfIsZeroWithTheDocumentedKeys) {
  const CliRun r = run_velum("compare " + quote(data("tent.ply")) + " " + quote(data("tent.ply")) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"mean_a_to_b_pct", "max_a_to_b_pct", "mean_b_to_a_pct", "max_b_to_a_pct", "hausdorff_pct"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_LT(j[key].get<double>(), 1e-10) << key;
  }
}

TEST(CliCompare, TranslatedGridIsOffByTheTranslationInPercentOfADiagonal) {
  const TriMesh a = make_grid(10, 6, 2.0, 1.0);
  const double diag = bbox_diagonal(a.V);  // sqrt(5)
  const double d = 0.02 * diag;
  const TriMesh b = map_vertices(a, [d](const Vec3& p) { return Vec3(p + Vec3(0, 0, d)); });
  const std::string fa = (temp_dir() / "a.obj").string(), fb = (temp_dir() / "b.obj").string();
  write_obj(fa, a);
  write_obj(fb, b);
  const CliRun r = run_velum("compare " + quote(fa) + " " + quote(fb) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  // OBJ round trip keeps ~7+ significant digits.
  for (const char* key : {"mean_a_to_b_pct", "max_a_to_b_pct", "mean_b_to_a_pct", "max_b_to_a_pct", "hausdorff_pct"})
    EXPECT_NEAR(j[key].get<double>(), 2.0, 1e-4) << key;

  const CliRun text = run_velum("compare " + quote(fa) + " " + quote(fb));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("Hausdorff"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("2.0000 %"), std::string::npos) << text.out;
}

TEST(CliCompare, OneSidedDifferencesShowInTheRightDirection) {
  // B is the left half of A: every point of B is on A (B->A = 0), A's right
  // half is up to 1 away from B (A->B max = 1 on a 2 x 1 grid).
  const TriMesh a = make_grid(20, 10, 2.0, 1.0);
  TriMesh b = make_grid(10, 10, 1.0, 1.0);
  b = map_vertices(b, [](const Vec3& p) { return Vec3(p + Vec3(-0.5, 0, 0)); });
  const std::string fa = (temp_dir() / "full.obj").string(), fb = (temp_dir() / "half.obj").string();
  write_obj(fa, a);
  write_obj(fb, b);
  const CliRun r = run_velum("compare " + quote(fa) + " " + quote(fb) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double diag = std::sqrt(5.0);
  EXPECT_LT(j["max_b_to_a_pct"].get<double>(), 1e-5);
  EXPECT_NEAR(j["max_a_to_b_pct"].get<double>(), 100.0 / diag, 1e-4);
  EXPECT_NEAR(j["hausdorff_pct"].get<double>(), 100.0 / diag, 1e-4);
  // Mean over A: half the area at 0, the other half at distance x in [0, 1]: 1/4.
  EXPECT_NEAR(j["mean_a_to_b_pct"].get<double>(), 25.0 / diag, 0.01 * 25.0 / diag);
}

TEST(CliCompare, BuiltInExamplesAndErrors) {
  CliRun r = run_velum("compare --example-a canopy --example-b canopy --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(nlohmann::json::parse(r.out)["hausdorff_pct"].get<double>(), 1e-10);
  r = run_velum("compare --example-a hypar --example-b canopy --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["hausdorff_pct"].get<double>(), 1.0);

  r = run_velum("compare " + quote(data("tent.ply")));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("B"), std::string::npos) << r.err;
  r = run_velum("compare " + quote(data("tent.ply")) + " " + quote((temp_dir() / "missing.obj").string()));
  EXPECT_EQ(r.code, 3);
  r = run_velum("compare " + quote(data("tent.ply")) + " " + quote(data("tent.ply")) + " --samples 5");
  EXPECT_EQ(r.code, 2);
}

TEST(CliRemesh, InfoOnARemeshedInput) {
  CliRun plain = run_velum("info " + quote(data("aquadom.ply")) + " --json");
  ASSERT_EQ(plain.code, 0) << plain.err;
  CliRun remeshed = run_velum("info " + quote(data("aquadom.ply")) + " --remesh 0.01 --json");
  ASSERT_EQ(remeshed.code, 0) << remeshed.err;
  const nlohmann::json p = nlohmann::json::parse(plain.out), q = nlohmann::json::parse(remeshed.out);
  EXPECT_LT(p["min_angle_deg"].get<double>(), 1.0);
  EXPECT_GT(q["min_angle_deg"].get<double>(), 15.0);
  EXPECT_EQ(q["boundary_loops"], p["boundary_loops"]);
  EXPECT_EQ(q["euler_characteristic"], p["euler_characteristic"]);
  EXPECT_EQ(q["faces_under_5deg"], 0);
  EXPECT_NEAR(q["edge_length"]["mean"].get<double>(), 0.01 * p["bbox_diagonal"].get<double>(),
              0.15 * 0.01 * p["bbox_diagonal"].get<double>());
  bool mentioned = false;
  for (const auto& w : q["warnings"]) mentioned |= w.get<std::string>().find("remeshed") != std::string::npos;
  EXPECT_TRUE(mentioned) << q["warnings"].dump();

  CliRun bad = run_velum("info --example canopy --remesh -0.5");
  EXPECT_EQ(bad.code, 3) << bad.err;
  bad = run_velum("info --example canopy --remesh 1e-7");
  EXPECT_EQ(bad.code, 3) << bad.err;
}
