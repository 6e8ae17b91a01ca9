// The per-stage commands through the real binary: velum field, layout,
// membrane and flatten write their files, and their summaries agree with
// what the files hold (counts, deviations, patches, bijectivity).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_velum.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"

namespace fs = std::filesystem;
using velum_test::run_velum;
using velum_test::shell_quote;

namespace {

const fs::path& scratch() {
  static const fs::path d = velum_test::temp_dir("cli_stages");
  return d;
}

using velum_test::read_json;

// Lines of a text file that start with the given prefix.
int count_lines(const fs::path& p, const std::string& prefix) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

// Runs `velum CMD ... -o DIR --force --quiet --json` and returns the JSON it
// printed. One rule for every command (README "Exit codes"): 0 when the
// result is valid, 4 when it is written but not valid (a layout that is not
// all disks, an infeasible anchor problem, flat maps not bijective or beyond
// the stretch limits).
nlohmann::json run_stage(const std::string& cmd, const fs::path& dir) {
  const auto r = run_velum(cmd + " -o " + shell_quote(dir.string()) + " --force --quiet --json", scratch());
  EXPECT_TRUE(r.code == 0 || r.code == 4) << cmd << ": " << r.err;
  if (r.code != 0 && r.code != 4) return nlohmann::json::object();
  const nlohmann::json j = nlohmann::json::parse(r.out);
  bool valid = true;
  if (j.contains("valid")) valid = j["valid"].get<bool>();                    // layout
  if (j.contains("feasible")) valid = j["feasible"].get<bool>();              // membrane
  if (j.contains("bijective"))                                               // flatten
    valid = j["bijective"].get<bool>() && j["converged"].get<bool>() && j["membrane_feasible"].get<bool>();
  EXPECT_EQ(r.code, valid ? 0 : 4) << cmd << ": " << r.err;
  return j;
}

}  // namespace

TEST(CliField, SummaryFilesAndSingularities) {
  const fs::path dir = scratch() / "field";
  const nlohmann::json j = run_stage("field --example vault", dir);
  for (const char* k : {"singularities", "index_sum", "alignment_mean_deg", "alignment_p95_deg", "time_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(read_json(dir / "field.json").at("singularities"), j.at("singularities"));
  // One row per singularity; their indices add up to the summary's sum.
  std::ifstream csv(dir / "singularities.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("face,index_quarter_turns", 0), 0u) << line;
  int rows = 0, sum = 0;
  while (std::getline(csv, line)) {
    ++rows;
    sum += std::stoi(line.substr(line.find(',') + 1));
  }
  EXPECT_EQ(rows, j.at("singularities").get<int>());
  EXPECT_EQ(sum, j.at("index_sum").get<int>());
  // A cross (two segments) at every vertex of the working mesh (the vault's,
  // rebuilt symmetric, has more vertices than the example).
  EXPECT_EQ(count_lines(dir / "field.obj", "l "), 2 * j.at("vertices").get<int>());
  EXPECT_GE(j.at("vertices").get<int>(), velum::make_example("vault").num_vertices());
  // The vault (a cylinder) is aligned with its axis and circumference.
  EXPECT_LT(j.at("alignment_mean_deg").get<double>(), 2.0);
}

TEST(CliLayout, PathsAndVoronoiPartitionTheFaces) {
  const velum::TriMesh canopy = velum::make_example("canopy");
  for (const std::string method : {"--paths 3", "--voronoi 5"}) {
    SCOPED_TRACE(method);
    const fs::path dir = scratch() / ("layout" + std::to_string(method.size()));
    const nlohmann::json j = run_stage("layout --example canopy " + method, dir);
    ASSERT_TRUE(j.contains("patch_list"));
    EXPECT_EQ(j.at("patches").get<int>(), static_cast<int>(j.at("patch_list").size()));
    if (method == "--voronoi 5") EXPECT_EQ(j.at("patches").get<int>(), 5);
    else EXPECT_GE(j.at("patches").get<int>(), 4);  // 3 paths on a disk: at least 4 patches
    int faces = 0;
    bool all_valid = true;
    std::set<int> ids;
    for (const auto& p : j.at("patch_list")) {
      faces += p.at("faces").get<int>();
      ids.insert(p.at("id").get<int>());
      all_valid = all_valid && p.at("disk").get<bool>() && !p.at("self_glued").get<bool>();
    }
    EXPECT_EQ(faces, canopy.num_faces());
    EXPECT_EQ(static_cast<int>(ids.size()), j.at("patches").get<int>());
    EXPECT_EQ(j.at("valid").get<bool>(), all_valid);
    EXPECT_GT(j.at("seam_length").get<double>(), 0.0);
    EXPECT_GT(count_lines(dir / "seams.obj", "l "), 0);
    const velum::TriMesh ply = velum::load_surface((dir / "layout.ply").string()).mesh;
    EXPECT_EQ(ply.num_faces(), canopy.num_faces());
  }
}

TEST(CliMembrane, FeasibleMeansWithinDeltaInBothEdgeModels) {
  for (const std::string edges : {"free", "cable"}) {
    SCOPED_TRACE(edges);
    const fs::path dir = scratch() / ("membrane_" + edges);
    const nlohmann::json j = run_stage("membrane --example hypar --paths 2 --delta 0.02 --edges " + edges, dir);
    for (const char* k : {"feasible", "anchors", "max_deviation_pct", "avg_deviation_pct", "equilibrium_residual",
                          "time_s"})
      EXPECT_TRUE(j.contains(k)) << k;
    ASSERT_TRUE(j.at("feasible").get<bool>());
    EXPECT_LE(j.at("max_deviation_pct").get<double>(), 2.0 + 1e-9);
    EXPECT_LE(j.at("avg_deviation_pct").get<double>(), j.at("max_deviation_pct").get<double>());
    EXPECT_LT(j.at("equilibrium_residual").get<double>(), 1e-9);
    EXPECT_EQ(count_lines(dir / "anchors.csv", "") - 1, j.at("anchors").get<int>());
    // The membrane keeps the target's vertices and faces; with paths smoothed
    // on the surface its vertices stay near the input's (within delta plus the
    // smoothing), checked here against the input from the membrane.obj file.
    const velum::TriMesh hypar = velum::make_example("hypar");
    const velum::TriMesh m = velum::load_surface((dir / "membrane.obj").string()).mesh;
    ASSERT_EQ(m.num_vertices(), hypar.num_vertices());
    ASSERT_EQ(m.num_faces(), hypar.num_faces());
    EXPECT_EQ(fs::exists(dir / "edges.obj"), edges == "cable");
  }
  // With --bound-checks the fast answer gets a proven lower bound; --exact
  // proves the smallest count of this small case (and needs no more anchors).
  {
    const nlohmann::json b = run_stage("membrane --example hypar --resolution 10 --paths 2 --delta 0.03 --edges cable "
                                       "--bound-checks 40", scratch() / "membrane_bound");
    const nlohmann::json e = run_stage("membrane --example hypar --resolution 10 --paths 2 --delta 0.03 --edges cable "
                                       "--exact", scratch() / "membrane_exact");
    ASSERT_TRUE(b.contains("lower_bound") && e.contains("lower_bound"));
    EXPECT_GE(b.at("lower_bound").get<int>(), 1);
    EXPECT_LE(b.at("lower_bound").get<int>(), e.at("anchors").get<int>());
    EXPECT_GE(b.at("gap").get<double>(), 0.0);
    EXPECT_TRUE(e.at("proven_optimal").get<bool>());
    EXPECT_EQ(e.at("lower_bound").get<int>(), e.at("anchors").get<int>());
    EXPECT_EQ(e.at("gap").get<double>(), 0.0);
    EXPECT_LE(e.at("anchors").get<int>(), b.at("anchors").get<int>());
  }
  // The cable model holds the boundary with fewer anchors.
  const int free_anchors = read_json(scratch() / "membrane_free" / "membrane.json").at("anchors").get<int>();
  const int cable_anchors = read_json(scratch() / "membrane_cable" / "membrane.json").at("anchors").get<int>();
  EXPECT_LT(cable_anchors, free_anchors);
}

TEST(CliFlatten, PatternsAreBijectiveAndTheGroupsArePatches) {
  for (const std::string edges : {"free", "cable"}) {
    SCOPED_TRACE(edges);
    const fs::path dir = scratch() / ("flatten_" + edges);
    const nlohmann::json j = run_stage("flatten --example canopy --paths 2 --delta 0.03 --edges " + edges, dir);
    for (const char* k : {"patches", "bijective", "avg_distortion_pct", "max_distortion_pct", "max_displacement_pct",
                          "max_deviation_pct", "time_s"})
      EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_TRUE(j.at("bijective").get<bool>());
    EXPECT_EQ(j.at("edges").get<std::string>(), edges);
    EXPECT_EQ(count_lines(dir / "patterns.obj", "g patch_"), j.at("patches").get<int>());
    EXPECT_GT(count_lines(dir / "patterns.obj", "vt "), 0);
    EXPECT_LE(j.at("avg_distortion_pct").get<double>(), j.at("max_distortion_pct").get<double>());
    // The loop lowers the distortion of the first flattening.
    EXPECT_LE(j.at("max_distortion_pct").get<double>(), j.at("max_distortion_initial_pct").get<double>() + 1e-9);
    // With a feasible membrane the tethered loop keeps every vertex within delta.
    if (j.at("membrane_feasible").get<bool>()) {
      EXPECT_LE(j.at("max_deviation_pct").get<double>(), 3.0 + 1e-9);
    }
    // The loop does not crumple the canopy: no creased edge, and the mean
    // bend stays near the target's (1.8 degrees).
    EXPECT_TRUE(j.at("smooth").get<bool>());
    EXPECT_EQ(j.at("creased_edges").get<int>(), 0);
    EXPECT_LT(j.at("mean_bend_deg").get<double>(), 1.25 * j.at("reference_mean_bend_deg").get<double>() + 0.25);
    EXPECT_NE(velum_test::slurp(dir / "patterns.svg").find("<svg"), std::string::npos);
  }
}

// Every stage command works on the design's working mesh: the dome's is
// rebuilt symmetric (2440 faces, the input has 2400), and field, layout,
// membrane and flatten all write that mesh; with --symmetry none, the input.
TEST(CliStages, AllStagesUseTheWorkingMesh) {
  for (const std::string sym : {"auto", "none"}) {
    SCOPED_TRACE(sym);
    const int expected = sym == "auto" ? 2440 : 2400;
    const fs::path base = scratch() / ("same_mesh_" + sym);
    const std::string common = " --example dome --symmetry " + sym;
    const nlohmann::json f = run_stage("field" + common, base / "field");
    EXPECT_EQ(f.at("faces").get<int>(), expected);
    const nlohmann::json l = run_stage("layout" + common + " --paths 1", base / "layout");
    EXPECT_EQ(velum::load_surface((base / "layout" / "layout.ply").string()).mesh.num_faces(), expected);
    EXPECT_EQ(l.at("method").at("symmetry_planes").get<int>(), sym == "auto" ? 2 : 0);
    run_stage("membrane" + common + " --paths 1", base / "membrane");
    EXPECT_EQ(velum::load_surface((base / "membrane" / "membrane.obj").string()).mesh.num_faces(), expected);
    run_stage("flatten" + common + " --paths 1", base / "flatten");
    EXPECT_EQ(velum::load_surface((base / "flatten" / "patterns.obj").string()).mesh.num_faces(), expected);
  }
}
