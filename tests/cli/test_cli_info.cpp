// `velum info` through the real binary: exit codes, JSON keys, the messages for
// bad input, and every mesh of the data folder (accepted, or refused with the reason).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/run_velum.hpp"

namespace fs = std::filesystem;

namespace {

using CliRun = velum_test::Run;
using velum_test::shell_quote;
using velum_test::slurp;

fs::path temp_dir() {
  static const fs::path dir = velum_test::temp_dir("cli_info");
  return dir;
}

CliRun velum(const std::string& args) { return velum_test::run_velum(args, temp_dir()); }

std::string write_text(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

}  // namespace

TEST(CliInfo, JsonHasTheDocumentedKeys) {
  const CliRun r = velum("info " + shell_quote(data("hypar_quad.obj")) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "faces", "boundary_loops", "components", "euler_characteristic", "bbox_diagonal",
                          "warnings", "min_angle_deg", "edge_length", "bbox"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["vertices"], 81);
  EXPECT_EQ(j["faces"], 128);  // 64 quads, two triangles each
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["euler_characteristic"], 1);
  EXPECT_EQ(j["genus"], 0);
  // COMPAS hypar: 5 x 5 plan, z from 0 to 3.
  EXPECT_NEAR(j["bbox_diagonal"].get<double>(), std::sqrt(25.0 + 25.0 + 9.0), 1e-9);
  EXPECT_EQ(j["bbox"]["min"][2], 0.0);
  EXPECT_EQ(j["bbox"]["max"][2], 3.0);
  EXPECT_LE(j["edge_length"]["min"].get<double>(), j["edge_length"]["mean"].get<double>());
  EXPECT_LE(j["edge_length"]["mean"].get<double>(), j["edge_length"]["max"].get<double>());
  EXPECT_NEAR(j["min_angle_deg"].get<double>(), 37.5, 0.1);
  ASSERT_TRUE(j["warnings"].is_array());
  EXPECT_EQ(j["warnings"].size(), 1u);  // the triangulation
  // The boundary loops as --boundary numbers them.
  ASSERT_EQ(j["loops"].size(), 1u);
  EXPECT_EQ(j["loops"][0]["loop"], 0);
  EXPECT_EQ(j["loops"][0]["vertices"], 32);  // 8 x 8 quads: 4 x 8 boundary vertices
  EXPECT_GT(j["loops"][0]["length"].get<double>(), 20.0);  // the 5 x 5 plan, its edges rising to z = 3
  EXPECT_TRUE(j["loops"][0]["outer"].get<bool>());
  EXPECT_EQ(j["loops"][0]["auto_support"], "default");
}

TEST(CliInfo, ListsTheLoopsAndTheMastRing) {
  const CliRun r = velum("info --example mast_tent");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("loop 0: 40 vertices"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("inner; --boundary auto: fixed (mast ring)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outer; --boundary auto: follows --edges"), std::string::npos) << r.out;
}

// Xochimilco's four crease lines (eight valleys through the centre) are
// listed, each joining two boundary points: the seams `velum design` cables.
TEST(CliInfo, ListsTheFeatureLines) {
  const CliRun r = velum("info " + shell_quote(data("xochimilco.ply")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("feature lines:    4 (creases over 25 deg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 3: valley, 25 vertices"), std::string::npos) << r.out;
  const CliRun j = velum("info --json " + shell_quote(data("xochimilco.ply")));
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json info = nlohmann::json::parse(j.out);
  ASSERT_EQ(info["feature_lines"].size(), 4u);
  for (const auto& f : info["feature_lines"]) {
    EXPECT_EQ(f["kind"], "valley");
    EXPECT_TRUE(f["boundary_to_boundary"].get<bool>());
    EXPECT_GT(f["mean_angle_deg"].get<double>(), 60.0);
  }
  // A smooth example has none.
  EXPECT_TRUE(nlohmann::json::parse(velum("info --json --example hypar").out)["feature_lines"].empty());
}

TEST(CliInfo, TextOutputAndExamples) {
  const CliRun r = velum("info " + shell_quote(data("spot.ply")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("vertices:         2930"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faces:            5856"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(closed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("genus:            0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warnings:         none"), std::string::npos) << r.out;
  const CliRun e = velum("info --example hypar --json");
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_GT(j["faces"].get<int>(), 0);
  EXPECT_TRUE(j["warnings"].empty());
  EXPECT_EQ(j["source"], "example:hypar");
}

TEST(CliInfo, LargestComponentOption) {
  const CliRun all = velum("info " + shell_quote(data("platonic_shelf.obj")) + " --json");
  ASSERT_EQ(all.code, 0) << all.err;
  const nlohmann::json a = nlohmann::json::parse(all.out);
  EXPECT_EQ(a["components"], 5);
  EXPECT_EQ(a["faces"], 80);
  EXPECT_EQ(a["genus"], nullptr);
  const CliRun one = velum("info " + shell_quote(data("platonic_shelf.obj")) + " --json --largest-component");
  ASSERT_EQ(one.code, 0) << one.err;
  const nlohmann::json b = nlohmann::json::parse(one.out);
  EXPECT_EQ(b["components"], 1);
  EXPECT_EQ(b["faces"], 36);
  EXPECT_EQ(b["euler_characteristic"], 2);
}

TEST(CliInfo, BadInputGivesExitCode3AndTheReason) {
  struct Case {
    std::string file, content, expect;
  };
  const std::vector<Case> cases = {
      {"missing.obj", "", "cannot open"},
      {"mesh.xyz", "1 2 3\n", "unknown mesh format"},
      {"trunc.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2\n", "truncated"},
      {"badnum.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n", "line 2: bad number 'zero'"},
      {"nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "not finite"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "out of range"},
      {"empty.obj", "# nothing\n", "empty mesh"},
      {"two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "face has 2 vertices"},
      {"flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "nothing left after cleaning"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = c.content.empty() ? (temp_dir() / c.file).string() : write_text(c.file, c.content);
    const CliRun r = velum("info " + shell_quote(path));
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("velum info: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(velum("info").code, 3);  // neither file nor example
  EXPECT_EQ(velum("info --example no_such_shape").code, 3);
}

TEST(CliInfo, EveryDataMeshIsAcceptedOrRefusedWithItsReason) {
  // The refused ones and the exact reason; every other mesh must load.
  const std::map<std::string, std::string> refused = {
      {"triple_vierbein.obj", "20 non-manifold edges"},
      {"hourglass_ico.obj", "1 non-manifold vertex"},
      {"moebius.obj", "the surface is not orientable"},
  };
  int accepted = 0;
  for (const auto& entry : fs::directory_iterator(VELUM_DATA_DIR)) {
    const std::string name = entry.path().filename().string();
    if (name == "SOURCES.md") continue;
    SCOPED_TRACE(name);
    const CliRun r = velum("info --json " + shell_quote(entry.path().string()));
    auto it = refused.find(name);
    if (it != refused.end()) {
      EXPECT_EQ(r.code, 3);
      EXPECT_NE(r.err.find(name + ": " + it->second), std::string::npos) << r.err;
    } else {
      ASSERT_EQ(r.code, 0) << r.err;
      const nlohmann::json j = nlohmann::json::parse(r.out);
      EXPECT_GT(j["faces"].get<int>(), 0);
      EXPECT_GT(j["bbox_diagonal"].get<double>(), 0);
      ++accepted;
    }
  }
  EXPECT_EQ(accepted, 17);
}
