// `velum design` end to end through the real binary, on the built-in examples
// and real meshes. Every claim of the design folder is re-measured here from
// membrane.obj and the input, not read from design.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <array>
#include <fstream>
#include <map>
#include <limits>
#include <numbers>
#include <regex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli/run_velum.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/physics/smoothness.hpp"

namespace fs = std::filesystem;
using namespace velum;
using velum_test::run_velum;

namespace {

const fs::path& scratch() {
  static const fs::path d = velum_test::temp_dir("cli_design");
  return d;
}

/// `velum design INPUT --quiet --force ARGS -o scratch/NAME`, expected to
/// succeed; returns the folder.
fs::path design_into(const std::string& name, const std::string& input, const std::string& args) {
  const fs::path dir = scratch() / name;
  const auto r = run_velum("design " + input + " --quiet --force " + args + " -o " +
                               velum_test::shell_quote(dir.string()),
                           scratch());
  EXPECT_EQ(r.code, 0) << name << ": " << r.err;
  return dir;
}

// membrane.obj as written by velum design: v, vt, faces v/vt, g patch_K.
struct DesignObj {
  TriMesh mesh;
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i uv_faces;
  std::vector<int> face_group;
};

DesignObj read_design_obj(const fs::path& p) {
  std::ifstream in(p);
  std::vector<Vec3> v;
  std::vector<Vec2> vt;
  std::vector<Eigen::Vector3i> f, ft;
  std::vector<int> groups;
  int group = -1;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Vec3 x;
      s >> x.x() >> x.y() >> x.z();
      v.push_back(x);
    } else if (tag == "vt") {
      Vec2 x;
      s >> x.x() >> x.y();
      vt.push_back(x);
    } else if (tag == "g") {
      std::string name;
      s >> name;
      group = std::stoi(name.substr(name.find('_') + 1));
    } else if (tag == "f") {
      Eigen::Vector3i a, b;
      b.setConstant(-1);
      for (int k = 0; k < 3; ++k) {
        std::string c;
        s >> c;
        const auto slash = c.find('/');
        a[k] = std::stoi(c.substr(0, slash)) - 1;
        if (slash != std::string::npos) b[k] = std::stoi(c.substr(slash + 1)) - 1;
      }
      f.push_back(a);
      ft.push_back(b);
      groups.push_back(group);
    }
  }
  DesignObj d;
  d.mesh.V.resize(v.size(), 3);
  for (size_t i = 0; i < v.size(); ++i) d.mesh.V.row(i) = v[i].transpose();
  d.mesh.F.resize(f.size(), 3);
  d.uv_faces.resize(f.size(), 3);
  for (size_t i = 0; i < f.size(); ++i) {
    d.mesh.F.row(i) = f[i].transpose();
    d.uv_faces.row(i) = ft[i].transpose();
  }
  d.uv.resize(vt.size(), 2);
  for (size_t i = 0; i < vt.size(); ++i) d.uv.row(i) = vt[i].transpose();
  d.face_group = groups;
  return d;
}

using velum_test::read_json;

// The worst seam length mismatch between two cloths, measured on the
// exported patterns (membrane.obj vt): per pair of groups, the sum of the
// flat lengths of the edges on both groups' boundaries, |L_a - L_b| / mean.
double exported_seam_mismatch_pct(const DesignObj& d) {
  std::map<std::pair<int, int>, std::map<int, std::pair<int, double>>> edges;  // edge -> group -> (uses, length)
  for (int f = 0; f < d.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = d.mesh.F(f, k), b = d.mesh.F(f, (k + 1) % 3);
      auto& e = edges[{std::min(a, b), std::max(a, b)}][d.face_group[f]];
      e.first += 1;
      e.second = (d.uv.row(d.uv_faces(f, k)) - d.uv.row(d.uv_faces(f, (k + 1) % 3))).norm();
    }
  std::map<std::pair<int, int>, std::array<double, 2>> seams;
  for (const auto& [key, groups] : edges) {
    if (groups.size() != 2) continue;
    const auto a = groups.begin(), b = std::next(a);
    if (a->second.first != 1 || b->second.first != 1) continue;
    auto& t = seams[{a->first, b->first}];
    t[0] += a->second.second;
    t[1] += b->second.second;
  }
  double worst = 0;
  for (const auto& [pair, t] : seams) worst = std::max(worst, 100.0 * std::abs(t[0] - t[1]) / (0.5 * (t[0] + t[1])));
  return worst;
}

struct Measured {
  double seam_mismatch_pct = 0;
  double max_error_pct = 0, avg_d_pct = 0, max_d_pct = 0;
  int patches = 0;
  int flipped = 0;
};

// Re-measures a design folder against its input.
Measured measure(const fs::path& dir, const TriMesh& input) {
  const DesignObj d = read_design_obj(dir / "membrane.obj");
  Measured m;
  m.seam_mismatch_pct = exported_seam_mismatch_pct(d);
  const double diag = (input.V.colwise().maxCoeff() - input.V.colwise().minCoeff()).norm();
  const HausdorffResult h = two_sided_distance(d.mesh, input);
  m.max_error_pct = 100.0 * h.hausdorff / diag;
  EXPECT_EQ(d.uv_faces.rows(), d.mesh.F.rows());
  double sum = 0;
  std::set<int> groups;
  for (int f = 0; f < d.mesh.F.rows(); ++f) {
    groups.insert(d.face_group[f]);
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = d.mesh.F(f, k), b = d.mesh.F(f, (k + 1) % 3);
      const int ta = d.uv_faces(f, k), tb = d.uv_faces(f, (k + 1) % 3);
      const double l3 = (d.mesh.V.row(a) - d.mesh.V.row(b)).norm();
      const double l2 = (d.uv.row(ta) - d.uv.row(tb)).norm();
      worst = std::max(worst, std::abs(l3 / l2 - 1));
    }
    const Vec2 p = d.uv.row(d.uv_faces(f, 0)), q = d.uv.row(d.uv_faces(f, 1)), r = d.uv.row(d.uv_faces(f, 2));
    const double area = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
    if (area <= 0) ++m.flipped;
    sum += worst;
    m.max_d_pct = std::max(m.max_d_pct, 100.0 * worst);
  }
  m.avg_d_pct = 100.0 * sum / std::max<int>(1, d.mesh.F.rows());
  m.patches = static_cast<int>(groups.size());
  return m;
}

void check_design(const std::string& input_args, const TriMesh& input, const std::string& name,
                  const std::string& extra = "") {
  const fs::path dir = scratch() / (name + ".velum");
  const auto r = run_velum("design " + input_args + " -o " + velum_test::shell_quote(dir.string()) +
                           " --quiet --force " + extra,
                       scratch());
  const nlohmann::json j = read_json(dir / "design.json");
  // The simulation of the cut patterns: its verdict, and the simulated
  // shape re-measured against the input.
  {
    ASSERT_TRUE(j.contains("simulation")) << name;
    const auto& sim = j.at("simulation");
    const double delta_max_pct = 100.0 * j.at("params").at("delta_max").get<double>();
    const DesignObj simulated = read_design_obj(dir / "simulated.obj");
    const double diag = (input.V.colwise().maxCoeff() - input.V.colwise().minCoeff()).norm();
    const double sim_max_pct = 100.0 * two_sided_distance(simulated.mesh, input).hausdorff / diag;
    EXPECT_NEAR(sim_max_pct, sim.at("deviation").at("target_max_pct").get<double>(), 0.05 * delta_max_pct) << name;
    EXPECT_TRUE(sim.at("converged").get<bool>()) << name;
    EXPECT_LE(sim.at("slack_pct").get<double>(), sim.at("max_slack_pct").get<double>()) << name;
    // Every one is valid through the simulation: the hypar, the canopy and
    // hypar_quad only when designed again tighter (their first designs move
    // 2.05%, 2.84% and 2.06%: the cut cloth wrinkles where it is too long).
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_LE(sim_max_pct, delta_max_pct * (1 + 1e-3)) << name;
    std::cerr << "[ simulate ] " << name << ": Max E " << sim_max_pct << "% slack " << sim["slack_pct"]
              << "% wrinkled " << sim["wrinkled_pct"] << "% strain max " << sim["strain"]["max_pct"] << "%\n";
  }
  const auto& s = j.at("summary");
  EXPECT_TRUE(s.at("all_patches_valid").get<bool>()) << name;
  // Both residuals are named: the membrane stage's equilibrium, and the same equations on membrane.obj.
  EXPECT_LT(s.at("equilibrium_residual").get<double>(), 1e-6) << name;
  EXPECT_TRUE(std::isfinite(s.at("exported_surface_residual").get<double>())) << name;
  EXPECT_GE(s.at("exported_surface_residual").get<double>(), 0.0) << name;
  // Symmetry, when used: anchors and seams map onto their mirror images, and
  // the fabrication counts the same distinct patterns.
  const auto& sym = j.at("symmetry");
  EXPECT_EQ(s.at("symmetry_planes").get<int>(), static_cast<int>(sym.at("planes").size())) << name;
  if (!sym.at("planes").empty()) {
    EXPECT_EQ(sym.at("unmatched_anchors").get<int>(), 0) << name;
    EXPECT_LE(sym.at("seam_mismatch_pct").get<double>(), 0.5) << name;
    EXPECT_LE(s.at("distinct_patterns").get<int>(), s.at("patches").get<int>()) << name;
    EXPECT_GE(2 * s.at("distinct_patterns").get<int>(), s.at("patches").get<int>() / (sym.at("planes").size() == 2 ? 2 : 1))
        << name << ": at most 2 (4) patches per distinct pattern with one (two) planes";
    if (j.contains("fabrication") && j["fabrication"].contains("distinct_patterns")) {
      EXPECT_EQ(j["fabrication"]["distinct_patterns"].get<int>(), s.at("distinct_patterns").get<int>()) << name;
    }
  } else {
    EXPECT_EQ(s.at("distinct_patterns").get<int>(), s.at("patches").get<int>()) << name;
  }
  const Measured m = measure(dir, input);
  const double delta_pct = s.at("delta_pct").get<double>();
  const double delta_max_pct = 100.0 * j.at("params").at("delta_max").get<double>();
  EXPECT_LE(delta_pct, delta_max_pct * (1 + 1e-9)) << name;
  // Designed again tighter after the simulated cloth left delta: the design
  // keeps the tighter delta, the simulation was held to the requested one.
  if (j.contains("retries")) {
    const double design_delta_pct = 100.0 * j.at("params").at("design_delta_max").get<double>();
    EXPECT_LT(design_delta_pct, delta_max_pct) << name;
    EXPECT_LE(delta_pct, design_delta_pct * (1 + 1e-9)) << name;
    EXPECT_LT(j.at("params").at("design_max_avg_stretch").get<double>(),
              j.at("params").at("max_avg_stretch").get<double>()) << name;
    EXPECT_LE(m.avg_d_pct, 100.0 * j.at("params").at("design_max_avg_stretch").get<double>() + 1e-6) << name;
    EXPECT_DOUBLE_EQ(j.at("simulation").at("delta_pct").get<double>(), delta_max_pct) << name;
  }
  // The membrane really stays within the requested delta, measured two-sided
  // (the final delta_pct is the finalization's bound on the vertices; the
  // surface between them may reach a little beyond it).
  EXPECT_LE(m.max_error_pct, delta_max_pct * (1 + 1e-3)) << name;
  EXPECT_NEAR(m.max_error_pct, s.at("max_error_pct").get<double>(), 0.05 * delta_pct) << name;
  // Patterns within the stretch limit and bijective.
  EXPECT_LE(m.avg_d_pct, 100.0 * j.at("params").at("max_avg_stretch").get<double>() + 1e-6) << name;
  EXPECT_LE(m.max_d_pct, 100.0 * j.at("params").at("max_max_stretch").get<double>() + 1e-6) << name;
  EXPECT_NEAR(m.max_d_pct, s.at("max_distortion_pct").get<double>(), 1e-3) << name;
  EXPECT_EQ(m.flipped, 0) << name;
  EXPECT_EQ(m.patches, s.at("patches").get<int>()) << name;
  // Matched seams: what design.json reports is what the exported patterns
  // measure, within 0.1% on every seam (issue 24), and never worse than before matching.
  const auto& sm_json = j.at("seam_match");
  EXPECT_NEAR(m.seam_mismatch_pct, sm_json.at("worst_length_mismatch_pct").get<double>(), 1e-6) << name;
  EXPECT_LE(m.seam_mismatch_pct, 0.1) << name;
  EXPECT_LE(sm_json.at("worst_length_mismatch_pct").get<double>(),
            sm_json.at("worst_length_mismatch_before_pct").get<double>() + 1e-9)
      << name;
  std::cerr << "[ seams ] " << name << ": worst length mismatch "
            << sm_json.at("worst_length_mismatch_before_pct").get<double>() << "% -> " << m.seam_mismatch_pct << "%\n";
  for (const char* f : {"layout.ply", "seams.obj", "anchors.csv", "patterns.svg", "patterns.dxf", "patterns.pdf"})
    EXPECT_TRUE(fs::exists(dir / f)) << name << " " << f;
  // Smooth (no pleats): the summary and every patch pass the rule, and the
  // mean bend re-measured on membrane.obj is the one reported.
  const auto& sm = s.at("smoothness");
  EXPECT_TRUE(sm.at("smooth").get<bool>()) << name;
  EXPECT_LE(sm.at("creased_share").get<double>(), 0.005) << name;
  EXPECT_LE(sm.at("mean_bend_deg").get<double>(), sm.at("mean_limit_deg").get<double>()) << name;
  for (const auto& p : j.at("patches")) EXPECT_TRUE(p.at("smoothness").at("smooth").get<bool>()) << name;
  const DesignObj obj = read_design_obj(dir / "membrane.obj");
  const Topology topo = build_topology(obj.mesh);
  const Eigen::VectorXd bends = edge_bends_deg(obj.mesh.V, obj.mesh.F, topo);
  // The mean leaves out the target's features (its bend over the crease angle).
  const TriMesh target = load_surface((dir / "layout.ply").string()).mesh;
  ASSERT_EQ(target.num_vertices(), obj.mesh.num_vertices()) << name;
  const Eigen::VectorXd target_bends = edge_bends_deg(target.V, obj.mesh.F, topo);
  const double crease_angle = j.at("params").at("crease_angle_deg").get<double>();
  const double feature_angle = crease_angle > 0 ? crease_angle : SmoothnessOptions{}.feature_angle_deg;
  double sum = 0;
  int plain = 0, features = 0;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.edge_faces(e, 1) >= 0) {
      if (target_bends(e) > feature_angle) {
        ++features;
        continue;
      }
      sum += bends(e);
      ++plain;
    }
  // (layout.ply is the working mesh in floats: an edge bending within a
  // rounding of the crease angle may count on the other side.)
  const int reported_features = sm.at("feature_edges").get<int>();
  EXPECT_LE(std::abs(features - reported_features), 3 + reported_features / 10) << name;
  EXPECT_NEAR(sum / std::max(1, plain), sm.at("mean_bend_deg").get<double>(), 0.02) << name;
  std::cerr << "[ design ] " << name << ": #P " << s["patches"] << " #A " << s["anchors"] << " MaxE "
            << m.max_error_pct << "% (delta " << delta_pct << "%) AvgD " << m.avg_d_pct << "% MaxD " << m.max_d_pct
            << "% bend " << sm["mean_bend_deg"] << " deg (reference " << sm["reference_mean_bend_deg"] << ") time "
            << s["time_s"] << " s\n";
}

}  // namespace

class DesignExample : public ::testing::TestWithParam<std::string> {};

TEST_P(DesignExample, ValidAndWithinDelta) {
  const std::string name = GetParam();
  check_design("--example " + name, make_example(name), "example_" + name);
  if (name == "hypar") {  // valid only when designed again tighter
    EXPECT_TRUE(read_json(scratch() / ("example_" + name + ".velum") / "design.json").contains("retries")) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, DesignExample,
                         ::testing::Values("hypar", "sail4", "cone", "mast_tent", "two_peak", "dome", "vault", "wave",
                                           "canopy"));

class DesignRealMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(DesignRealMesh, ValidAndWithinDelta) {
  const std::string file = std::string(VELUM_DATA_DIR) + "/" + GetParam();
  const Surface s = load_surface(file);
  const std::string name = fs::path(GetParam()).stem().string();
  check_design(velum_test::shell_quote(file), s.mesh, name);
  // Station's seams (1.1% apart as flattened) are matched to within 0.1%
  // on the exported patterns; the matching keeps the stretch limits.
  if (name == "station") {
    const fs::path dir = scratch() / "station.velum";
    EXPECT_LE(exported_seam_mismatch_pct(read_design_obj(dir / "membrane.obj")), 0.1);
    EXPECT_GT(read_json(dir / "design.json").at("seam_match").at("worst_length_mismatch_before_pct").get<double>(), 0.5);
    // And on the sewing lines cut from the roll, at real size.
    const nlohmann::json fab = read_json(dir / "design.json").at("fabrication");
    EXPECT_LE(fab.at("seam_mismatch_pct").get<double>(), 0.1);
    EXPECT_LE(fab.at("seam_mismatch_mm").get<double>(), 2.0);
  }
}

// Architectural meshes of the data folder at the default delta (2%) with edge
// cables: several boundary loops (tent, british_museum_roof, bubble_shell),
// scalloped edges with ear tips (station), a developable synclastic vault that
// needs seams for its interior anchors (barrel_vault, 16k faces), a
// triangulated quad mesh (inspired_quads_conjugate). bench/table1.sh prints
// the whole table, xochimilco and the others that do not pass yet included.
INSTANTIATE_TEST_SUITE_P(Meshes, DesignRealMesh,
                         ::testing::Values("hypar_quad.obj", "tent.ply", "station.ply", "british_museum_roof.ply",
                                           "inspired_mesh.obj", "barrel_vault.ply", "bubble_shell.ply",
                                           "inspired_quads_conjugate.off"));

// Xochimilco (Candela's groined hypar shell, 1480 faces): its eight sharp
// valleys (four crease lines through the centre) become the first seams, each
// with a valley cable anchored at its ends. The lobes between them need more
// candidate paths than the default seeds give: the refinement runs out, and
// designs again with twice the seeds. The design is valid at the default 2%
// through the simulation and smooth (the earlier 17-patch design crumpled the
// lobes, which the smoothness rule now counts). Without the cables: no design.
TEST(Design, XochimilcoValleysBecomeCabledSeams) {
  const std::string file = std::string(VELUM_DATA_DIR) + "/xochimilco.ply";
  const Surface s = load_surface(file);
  check_design(velum_test::shell_quote(file), s.mesh, "xochimilco");
  const nlohmann::json j = read_json(scratch() / "xochimilco.velum" / "design.json");
  const auto& sum = j.at("summary");
  EXPECT_EQ(sum.at("seam_cables").get<int>(), 4);
  EXPECT_GT(sum.at("candidate_seeds").get<int>(), j.at("params").at("num_seeds").get<int>());
  EXPECT_LE(sum.at("patches").get<int>(), 48);
  EXPECT_LE(sum.at("anchors").get<int>(), 70);
  int seam_spans = 0;
  for (const auto& c : j.at("cables"))
    if (c.at("kind") == "seam") {
      ++seam_spans;
      EXPECT_GT(c.at("tension").get<double>(), 0.0);
      EXPECT_EQ(c.at("loop").get<int>(), -1);
    }
  EXPECT_GE(seam_spans, 4);
  const fs::path none = scratch() / "xochimilco_nocreases.velum";
  const auto n = run_velum("design " + velum_test::shell_quote(file) + " -o " + velum_test::shell_quote(none.string()) +
                               " --quiet --force --no-patterns --no-simulate --creases none",
                           scratch());
  EXPECT_EQ(n.code, 4) << n.err;
  EXPECT_EQ(read_json(none / "design.json").at("summary").at("seam_cables").get<int>(), 0);
}

// Aquadom (Vouga's double-loop dome, 7742 faces, two holes, slivers): at the
// default bending length the developability loop leaves 8 patches beyond the
// stretch limit (smooth, within delta) at the path cap; designed again with
// half of it, the design is valid through the simulation (bench/table1.sh:
// 186 patches, 91 anchors, about 140 s for both designs).
TEST(Design, AquadomIsValidWithSofterBending) {
  const std::string file = std::string(VELUM_DATA_DIR) + "/aquadom.ply";
  const Surface s = load_surface(file);
  check_design(velum_test::shell_quote(file), s.mesh, "aquadom");
  const nlohmann::json j = read_json(scratch() / "aquadom.velum" / "design.json");
  ASSERT_TRUE(j.contains("softer_bending"));
  EXPECT_NE(j["softer_bending"]["first_reason"].get<std::string>().find("stretch"), std::string::npos);
  EXPECT_DOUBLE_EQ(j["params"]["design_bending_length"].get<double>(), 0.5 * j["params"]["bending_length"].get<double>());
  for (const auto& [cause, count] : j["summary"]["unsolved"].items()) EXPECT_EQ(count.get<int>(), 0) << cause;
  EXPECT_EQ(j["timings_s"]["attempts"].get<int>(), 2);
}

// The refinement stages do something: on the dome (no symmetry) the
// simplification removes a path the refinement inserted, and the
// finalization lowers delta below delta_max; without them neither happens
// (nor the anchor descent's step).
TEST(Design, SimplificationRemovesAPathAndFinalizationLowersDelta) {
  auto run = [](const std::string& name, const std::string& extra) {
    const fs::path dir = scratch() / name;
    const auto r = run_velum("design --example dome --symmetry none --no-simulate --no-patterns --quiet --force -o " +
                                 velum_test::shell_quote(dir.string()) + " " + extra,
                             scratch());
    EXPECT_EQ(r.code, 0) << r.err;
    return read_json(dir / "design.json");
  };
  const nlohmann::json with = run("stages_on", "");
  const auto& s = with.at("summary");
  EXPECT_LT(s.at("paths_final").get<int>(), s.at("paths_inserted").get<int>());
  EXPECT_LT(s.at("delta_pct").get<double>(), 100.0 * with.at("params").at("delta_max").get<double>() - 1e-6);
  int removed = 0;
  for (const auto& h : with.at("history")) removed += h.at("stage") == "simplify" && h.at("accepted").get<bool>();
  EXPECT_EQ(removed, s.at("paths_inserted").get<int>() - s.at("paths_final").get<int>());
  // The anchor descent is tried once on the final layout, and not with --no-anchor-descent.
  auto steps = [](const nlohmann::json& j) {
    int n = 0;
    for (const auto& h : j.at("history")) n += h.at("stage") == "anchors";
    return n;
  };
  EXPECT_EQ(steps(with), 1);
  EXPECT_TRUE(with.at("params").at("anchor_descent").get<bool>());
  const nlohmann::json without = run("stages_off", "--no-simplify --no-finalize --no-anchor-descent");
  EXPECT_EQ(steps(without), 0);
  EXPECT_FALSE(without.at("params").at("anchor_descent").get<bool>());
  // No bound without --bound-checks: no gap either (0 would read as optimal).
  EXPECT_EQ(without.at("summary").at("anchor_lower_bound").get<int>(), 0);
  EXPECT_TRUE(without.at("summary").at("anchor_gap").is_null());
  EXPECT_EQ(without.at("summary").at("paths_final").get<int>(), without.at("summary").at("paths_inserted").get<int>());
  EXPECT_DOUBLE_EQ(without.at("summary").at("delta_pct").get<double>(), 100.0 * without.at("params").at("delta_max").get<double>());
}

TEST(Design, DeterministicApartFromTimings) {
  auto run = [](const std::string& name) {
    const fs::path dir = scratch() / name;
    const auto r = run_velum("design --example dome --resolution 16 --seed 7 --bound-checks 20 --quiet --force -o " +
                             velum_test::shell_quote(dir.string()),
                         scratch());
    EXPECT_EQ(r.code, 0) << r.err;
    nlohmann::json j = read_json(dir / "design.json");
    // The bound (a deterministic budget of LPs) is proven: at most the count used.
    const int bound = j["summary"]["anchor_lower_bound"].get<int>(), anchors = j["summary"]["anchors"].get<int>();
    EXPECT_GE(bound, 1);
    EXPECT_LE(bound, anchors);
    EXPECT_EQ(j["summary"]["anchors_proven_optimal"].get<bool>(), bound == anchors);
    EXPECT_NEAR(j["summary"]["anchor_gap"].get<double>(), double(anchors - bound) / anchors, 1e-12);
    j.erase("timings_s");
    j["summary"].erase("time_s");
    return j.dump();
  };
  EXPECT_EQ(run("det_a"), run("det_b"));
}

// Edge cables (the default) against the paper's free edges on the same
// saddle: both valid; the cables need fewer anchors, are written as
// edges.obj spans that cover the whole boundary, and carry the tension that
// design.json reports in anchors.csv; free edges write no cables.
TEST(Design, EdgeCablesNeedFewerAnchorsThanFreeEdges) {
  const TriMesh input = make_example("hypar", 16);
  auto run = [](const std::string& name, const std::string& extra) {
    return design_into(name, "--example hypar --resolution 16", "--no-patterns --no-simulate " + extra);
  };
  const fs::path cable = run("edges_cable", "--edges cable --cable-tension 5 --prestress 2");
  const fs::path free = run("edges_free", "--edges free");
  const nlohmann::json jc = read_json(cable / "design.json"), jf = read_json(free / "design.json");
  EXPECT_EQ(jc["params"]["edges"], "cable");
  EXPECT_EQ(jf["params"]["edges"], "free");
  const int ac = jc["summary"]["anchors"].get<int>(), af = jf["summary"]["anchors"].get<int>();
  EXPECT_LT(ac, af) << "cable " << ac << " anchors, free " << af;
  std::cerr << "[ design ] hypar 16: " << ac << " anchors with cables, " << af << " with free edges\n";
  EXPECT_NEAR(jc["summary"]["cable_tension"].get<double>(), 5.0, 1e-12);
  EXPECT_FALSE(fs::exists(free / "edges.obj"));
  EXPECT_TRUE(jf["cables"].empty());
  // Every boundary edge of the target in exactly one cable span.
  ASSERT_TRUE(fs::exists(cable / "edges.obj"));
  std::ifstream in(cable / "edges.obj");
  std::string line;
  std::set<std::pair<int, int>> seen;
  int segments = 0;
  while (std::getline(in, line)) {
    if (line.rfind("l ", 0) != 0) continue;
    std::istringstream ls(line.substr(2));
    std::vector<int> ids;
    for (int v; ls >> v;) ids.push_back(v - 1);
    for (size_t k = 0; k + 1 < ids.size(); ++k) {
      seen.insert({std::min(ids[k], ids[k + 1]), std::max(ids[k], ids[k + 1])});
      ++segments;
    }
  }
  const Topology t = build_topology(input);
  int boundary_edges = 0;
  for (const auto& loop : t.boundary_loops) boundary_edges += static_cast<int>(loop.size());
  EXPECT_EQ(segments, boundary_edges);
  EXPECT_EQ(static_cast<int>(seen.size()), boundary_edges);
  // Force density model: a segment's tension is T x (its length / its target
  // length), so about T where the membrane keeps the target's edge lengths;
  // the developability loop stretches short spans near the corners most
  // (up to about 26% here).
  for (const auto& c : jc["cables"]) {
    EXPECT_EQ(c["tension"].get<double>(), 5.0) << c.dump();
    EXPECT_GE(c["max_tension"].get<double>(), 0.8 * 5.0) << c.dump();
    EXPECT_LE(c["max_tension"].get<double>(), 1.35 * 5.0) << c.dump();
    EXPECT_LE(c["chord"].get<double>(), c["length"].get<double>() + 1e-12) << c.dump();
  }
  std::ifstream csv(cable / "anchors.csv");
  std::getline(csv, line);
  EXPECT_NE(line.find(",cable_tension"), std::string::npos) << line;
  int with_tension = 0;
  while (std::getline(csv, line))
    if (line.back() != ',') ++with_tension;
  EXPECT_GT(with_tension, 0);
}

// The mast tent's head ring is found by --boundary auto and held as a rigid
// ring: every ring vertex stays at the input, none is counted as an anchor
// or carries an edge cable, and the design needs far fewer point anchors
// than with a cable in the ring (--boundary none).
TEST(Design, MastRingIsHeldAndCountedApart) {
  const TriMesh input = make_example("mast_tent");
  const Topology t = build_topology(input);
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  // The ring: the loop nearer the mast axis.
  const int ring = input.vertex(t.boundary_loops[0][0]).head<2>().norm() < 1.0 ? 0 : 1;
  auto run = [](const std::string& name, const std::string& extra) {
    return read_json(design_into(name, "--example mast_tent", "--no-simulate " + extra) / "design.json");
  };
  const nlohmann::json held = run("mast_ring", ""), cabled = run("mast_cable", "--boundary none");
  const auto& s = held["summary"];
  EXPECT_LE(s["patches"].get<int>(), 8);
  EXPECT_LE(s["anchors"].get<int>(), 20);
  EXPECT_EQ(held["boundary_loops"][ring]["support"], "fixed");
  EXPECT_EQ(held["boundary_loops"][ring]["reason"], "mast ring");
  EXPECT_EQ(held["boundary_loops"][1 - ring]["support"], "default");
  EXPECT_EQ(cabled["boundary_loops"][ring]["support"], "default");
  EXPECT_EQ(cabled["summary"]["edge_vertices"], 0);
  EXPECT_LT(s["anchors"].get<int>(), cabled["summary"]["anchors"].get<int>());
  std::cerr << "[ design ] mast_tent: " << s["anchors"] << " anchors and " << s["edge_vertices"]
            << " ring vertices held; " << cabled["summary"]["anchors"] << " anchors with a cable in the ring\n";
  // The held vertices are the ring's, at the input's positions.
  const double diag = (input.V.colwise().maxCoeff() - input.V.colwise().minCoeff()).norm();
  int edge = 0, counted = 0;
  for (const auto& a : held["anchors"]) {
    if (a["kind"] != "edge") {
      ++counted;
      continue;
    }
    ++edge;
    const Vec3 p(a["position"][0].get<double>(), a["position"][1].get<double>(), a["position"][2].get<double>());
    double nearest = 1e30;
    for (int v : t.boundary_loops[ring]) nearest = std::min(nearest, (input.vertex(v) - p).norm());
    EXPECT_LT(nearest, 1e-6 * diag) << a.dump();
  }
  EXPECT_EQ(edge, s["edge_vertices"].get<int>());
  EXPECT_EQ(edge, static_cast<int>(t.boundary_loops[ring].size()));
  EXPECT_EQ(counted, s["anchors"].get<int>());
  // The patterns' edges along the ring are sewn to a keder: as long as the
  // ring (2 pi 0.4 m, the flattened sewing lines a little shorter).
  EXPECT_NEAR(held["fabrication"]["keder_length_mm"].get<double>(), 2 * M_PI * 400, 0.05 * 2 * M_PI * 400);
  EXPECT_EQ(cabled["fabrication"]["keder_length_mm"].get<double>(), 0.0);
  // Cables along the rim only: no span near the ring.
  ASSERT_FALSE(held["cables"].empty());
  ASSERT_FALSE(held["working_mesh"]["remeshed"].get<bool>());  // so the loops are numbered as the input's
  for (const auto& c : held["cables"]) EXPECT_EQ(c["loop"], 1 - ring) << c.dump();
}

// Two peaks: a mast under each (--masts auto, the default), listed in
// masts.csv with its foot on the ground straight below the head; with
// --masts none there is none.
TEST(Design, TwoPeakTentStandsOnTwoMasts) {
  const TriMesh input = make_example("two_peak");
  auto run = [](const std::string& name, const std::string& extra) {
    return design_into(name, "--example two_peak", "--no-patterns --no-simulate " + extra);
  };
  const fs::path dir = run("two_masts", ""), none = run("no_masts", "--masts none");
  const nlohmann::json j = read_json(dir / "design.json");
  const auto& s = j["summary"];
  EXPECT_EQ(s["masts"], 2);
  EXPECT_LE(s["patches"].get<int>(), 8);
  EXPECT_EQ(read_json(none / "design.json")["summary"]["masts"], 0);
  EXPECT_FALSE(fs::exists(none / "masts.csv"));
  std::ifstream csv(dir / "masts.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "id,anchor,vertex,head_x,head_y,head_z,foot_x,foot_y,foot_z,length,load_down,load_sideways");
  const double ground = input.V.col(2).minCoeff();
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(std::stod(x));
    ASSERT_EQ(f.size(), 12u) << line;
    const auto& a = j["anchors"][static_cast<int>(f[1])];
    EXPECT_EQ(a["kind"], "mast");
    EXPECT_NEAR(f[3], a["position"][0].get<double>(), 1e-9);
    EXPECT_NEAR(f[5], a["position"][2].get<double>(), 1e-9);
    EXPECT_NEAR(std::abs(f[3]), 3.0, 0.3);  // under a peak
    EXPECT_EQ(f[6], f[3]);
    EXPECT_EQ(f[7], f[4]);
    EXPECT_NEAR(f[8], ground, 1e-9);
    EXPECT_NEAR(f[9], f[5] - ground, 1e-9);
    EXPECT_GT(f[10], 0.0) << "the membrane pulls the mast head down";
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  EXPECT_EQ(run_velum("design --example two_peak --masts some -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("membrane --example two_peak --masts -2 -o x", scratch()).code, 2);
}

TEST(Design, BoundaryOptionErrors) {
  const auto r = run_velum("design --example mast_tent --boundary 5=fixed -o x", scratch());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("loop 5 does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(run_velum("design --example mast_tent --boundary 1=glued -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example mast_tent --boundary sideways -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("membrane --example mast_tent --boundary =fixed -o x", scratch()).code, 2);
  for (const char* bad : {"0", "180", "steep", "30deg"}) {
    const auto c = run_velum(std::string("design --example mast_tent --creases ") + bad + " -o x", scratch());
    EXPECT_EQ(c.code, 2) << bad;
    EXPECT_NE(c.err.find("--creases"), std::string::npos) << c.err;
  }
  EXPECT_EQ(run_velum("layout --example mast_tent --creases=-5 -o x", scratch()).code, 2);
  EXPECT_FALSE(fs::exists("x"));
}

TEST(Design, RefusesExistingFolderWithoutForce) {
  const fs::path dir = scratch() / "existing";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "mine";
  const auto r = run_velum("design --example hypar --resolution 8 --quiet -o " + velum_test::shell_quote(dir.string()),
                       scratch());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("exists"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
}

TEST(Design, BadParametersAreUsageOrInputErrors) {
  EXPECT_EQ(run_velum("design --example hypar --delta -1 -o x", scratch()).code, 3);
  // A value that does not parse is a usage error (2), as an unknown option;
  // one that parses but is out of range is bad input (3). The same in every command.
  EXPECT_EQ(run_velum("design --example hypar --ground sideways -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example hypar --ground z=1.5abc -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("membrane --example hypar --ground z=1.5abc -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("flatten --example hypar --ground z= -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example hypar --symmetry q -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example hypar --symmetry 1,0,0 -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example hypar --working-mesh sometimes -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("layout --example hypar -o x", scratch()).code, 2);
  EXPECT_EQ(run_velum("design --example hypar --symmetry 0,0,0,1 -o x", scratch()).code, 3);  // parses; no plane
  EXPECT_EQ(run_velum("design --example nope -o x", scratch()).code, 3);
  EXPECT_EQ(run_velum("design --no-such-flag", scratch()).code, 2);
  EXPECT_FALSE(fs::exists("x"));
}

// The warp of each pattern: along its patch's principal curvature by default
// (the vault curves across its axis everywhere, so every pattern gets it, and
// the fabrication's warp angles are the pieces'), drawn as an arrow on every
// part; --warp outline and u leave it to the outline; a bad value is exit 2.
TEST(Design, WarpFollowsTheCurvatureAndIsDrawn) {
  const fs::path dir = scratch() / "warp";
  auto r = run_velum("design --example vault --quiet --force --no-simulate -o " + velum_test::shell_quote(dir.string()),
                     scratch());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json fab = read_json(dir / "design.json").at("fabrication");
  EXPECT_EQ(fab.at("warp").get<std::string>(), "curvature");
  const nlohmann::json pieces = read_json(dir / "pieces.json").at("pieces");
  int own = 0;  // the patterns that choose their own warp: all but the mirrored images
  for (const auto& p : pieces) own += !(p.at("mirror_of").get<int>() >= 0 && p.at("mirrored").get<bool>());
  EXPECT_EQ(fab.at("warp_along_curvature").get<int>(), own);
  std::map<int, double> given;
  for (const auto& p : pieces)
    if (!p.at("warp_angle").is_null()) given[p.at("id").get<int>()] = p.at("warp_angle").get<double>();
  int checked = 0;
  for (const auto& w : fab.at("warp_angles_deg")) {
    const auto it = given.find(w.at(0).get<int>());
    if (it == given.end()) continue;  // a mirrored image follows its representative
    // The pattern may be turned by 90 degrees to fit the roll (a warning says so).
    const double d = std::remainder(w.at(1).get<double>() * std::numbers::pi / 180 - it->second, std::numbers::pi / 2);
    EXPECT_NEAR(d, 0.0, 1e-9) << w;
    ++checked;
  }
  EXPECT_GT(checked, 0);
  const std::string svg = velum_test::slurp(dir / "patterns.svg");
  EXPECT_NE(svg.find("<g id=\"warp\""), std::string::npos);
  int arrows = 0;
  for (std::size_t at = svg.find("id=\"warp-P"); at != std::string::npos; at = svg.find("id=\"warp-P", at + 1)) ++arrows;
  EXPECT_EQ(arrows, fab.at("parts").get<int>());
  for (const char* mode : {"outline", "u"}) {
    r = run_velum("patterns " + velum_test::shell_quote(dir.string()) + " --warp " + mode, scratch());
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("warp").get<std::string>(), mode);
    EXPECT_EQ(j.at("warp_along_curvature").get<int>(), 0);
  }
  r = run_velum("patterns " + velum_test::shell_quote(dir.string()) + " --warp diagonal", scratch());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--warp"), std::string::npos) << r.err;
}

TEST(Design, PatternsAreRemadeFromTheFolder) {
  const fs::path dir = scratch() / "patterns";
  auto r = run_velum("design --example sail4 --resolution 12 --quiet --force --no-finalize -o " +
                         velum_test::shell_quote(dir.string()),
                     scratch());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "pieces.json"));
  const auto before = fs::file_size(dir / "patterns.svg");
  // A wider allowance makes every cut line longer, so the SVG changes.
  r = run_velum("patterns " + velum_test::shell_quote(dir.string()) + " --allowance 40 --roll-width 20000",
                scratch());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GE(j.at("patterns").get<int>(), 1);
  EXPECT_DOUBLE_EQ(j.at("allowance_mm").get<double>(), 40.0);
  EXPECT_GT(j.at("utilization").get<double>(), 0.0);
  EXPECT_LE(j.at("utilization").get<double>(), 1.0);
  for (const char* f : {"patterns.svg", "patterns.dxf", "patterns.pdf"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_NE(fs::file_size(dir / "patterns.svg"), before);
  EXPECT_FALSE(fs::exists(dir / ".velum.tmp"));
  // Not a design folder: a clear error, exit code 3.
  r = run_velum("patterns " + velum_test::shell_quote(scratch().string()), scratch());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("pieces.json"), std::string::npos) << r.err;
}

namespace {

// Numbers of an SVG path's d, in order.
std::vector<double> path_numbers(const std::string& d) {
  std::vector<double> out;
  static const std::regex number(R"re(-?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)re");
  for (auto it = std::sregex_iterator(d.begin(), d.end(), number); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

// Arc-length position of point q on the closed polygon P (its nearest point).
double arc_position(const std::vector<Eigen::Vector2d>& P, const Eigen::Vector2d& q, double* distance) {
  double best = std::numeric_limits<double>::infinity(), at = 0, s = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    const Eigen::Vector2d a = P[i], b = P[(i + 1) % P.size()];
    const double len = (b - a).norm();
    const double t = len > 0 ? std::clamp((q - a).dot(b - a) / (len * len), 0.0, 1.0) : 0.0;
    const double d = (a + t * (b - a) - q).norm();
    if (d < best) {
      best = d;
      at = s + t * len;
    }
    s += len;
  }
  *distance = best;
  return at;
}

}  // namespace

// Gaps (mm) between consecutive notches along each seam, per cloth, read
// from a design's patterns.svg: seam -> one list per cloth, in mark order.
std::map<int, std::vector<std::vector<double>>> mark_gaps(const fs::path& svg_file) {
  const std::string svg = velum_test::slurp(svg_file);
  std::map<std::string, std::vector<Eigen::Vector2d>> sew;
  static const std::regex sew_path(R"re(<path id="sew-([^"]+)"[^>]* d="([^"]+)")re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), sew_path); it != std::sregex_iterator(); ++it) {
    const std::vector<double> v = path_numbers((*it)[2].str());
    auto& poly = sew[(*it)[1].str()];
    for (size_t k = 0; k + 1 < v.size(); k += 2) poly.emplace_back(v[k], v[k + 1]);
  }
  std::map<int, std::vector<std::vector<double>>> gaps;
  static const std::regex group(R"re(<g id="marks-([^"]+)">([\s\S]*?)</g>)re");
  static const std::regex notch(R"re(<path class="notch" data-seam="([0-9]+)" d="([^"]+)")re");
  for (auto g = std::sregex_iterator(svg.begin(), svg.end(), group); g != std::sregex_iterator(); ++g) {
    const auto& poly = sew.at((*g)[1].str());
    double perimeter = 0;
    for (size_t i = 0; i < poly.size(); ++i) perimeter += (poly[(i + 1) % poly.size()] - poly[i]).norm();
    const std::string body = (*g)[2].str();
    for (auto n = std::sregex_iterator(body.begin(), body.end(), notch); n != std::sregex_iterator(); ++n) {
      const std::vector<double> v = path_numbers((*n)[2].str());
      std::vector<double> s;
      for (size_t k = 0; k + 3 < v.size(); k += 4) {  // M a L b: a on the sewing line
        double off = 0;
        s.push_back(arc_position(poly, Eigen::Vector2d(v[k], v[k + 1]), &off));
        EXPECT_LT(off, 1e-3) << "a notch off the sewing line of " << (*g)[1].str();
      }
      std::vector<double> d;
      for (size_t k = 0; k + 1 < s.size(); ++k) {
        const double step = std::abs(s[k + 1] - s[k]);
        d.push_back(std::min(step, perimeter - step));
      }
      gaps[std::stoi((*n)[1].str())].push_back(d);
    }
  }
  return gaps;
}

// Issue 24: a seam welds true when its two cloths have the same length
// between every pair of consecutive matching marks. Measured on what the
// workshop cuts from: patterns.svg (true scale, mm, after compensation), the
// sewing line of each part and its notches grouped by seam in mark order.
// Without the matching the same measurement sees the cloths differ: 0.16%
// at worst on the wave's design since its anchors changed (22 instead of
// 24), 200 times the matched worst; above 0.5% before.
TEST(Design, SeamsAreOneLengthBetweenEveryPairOfMarksOnTheExportedSvg) {
  auto worst_pct = [](const std::string& name, const std::string& extra, int* pairs) {
    const fs::path dir = scratch() / name;
    const auto r = run_velum("design --example wave --no-simulate --no-panels --mark-spacing 150 --quiet --force -o " +
                                 velum_test::shell_quote(dir.string()) + extra,
                             scratch());
    EXPECT_EQ(r.code, 0) << r.err;
    const auto gaps = mark_gaps(dir / "patterns.svg");
    EXPECT_GE(gaps.size(), 3u);
    double worst = 0, worst_mm = 0;
    *pairs = 0;
    for (const auto& [seam, sides] : gaps) {
      EXPECT_EQ(sides.size(), 2u) << "seam " << seam;
      if (sides.size() != 2 || sides[0].size() != sides[1].size()) continue;
      for (size_t k = 0; k < sides[0].size(); ++k) {
        const double a = sides[0][k], b = sides[1][k];
        EXPECT_GT(a, 50.0) << "seam " << seam;  // real gaps (mark spacing 150 mm), not a dot
        worst = std::max(worst, 100 * std::abs(a - b) / (0.5 * (a + b)));
        worst_mm = std::max(worst_mm, std::abs(a - b));
        ++*pairs;
      }
    }
    std::cerr << "[ marks ] " << name << ": " << *pairs << " gaps between consecutive marks; worst difference "
              << worst << "% (" << worst_mm << " mm)\n";
    if (extra.empty()) {
      EXPECT_LE(worst, 0.1);
      EXPECT_LE(worst_mm, 2.0);
    }
    return worst;
  };
  int matched = 0, unmatched = 0;
  worst_pct("wave_marks.velum", "", &matched);
  EXPECT_GT(matched, 60);
  EXPECT_GT(worst_pct("wave_marks_unmatched.velum", " --no-match-seams", &unmatched), 0.05);
  EXPECT_EQ(unmatched, matched);
}

// The designer's edits (issue 23), replayed from the command line: a pinned
// point becomes an anchor, a removed anchor (with its mirror images) is gone,
// the edit list is saved in the folder and replaying it gives the same design.
TEST(Design, EditsPinAndRemoveAnchorsAndReplayFromTheFolder) {
  namespace fs = std::filesystem;
  const auto anchors_of = [](const fs::path& dir) {
    std::vector<int> vertices;
    const nlohmann::json d = velum_test::read_json(dir / "design.json");
    for (const auto& a : d["anchors"]) vertices.push_back(a["vertex"]);
    return vertices;
  };
  const auto anchor_at = [](const fs::path& dir, double x, double y) {
    const nlohmann::json d = velum_test::read_json(dir / "design.json");
    for (const auto& a : d["anchors"]) {
      const auto& p = a["position"];
      if (std::hypot(p[0].get<double>() - x, p[1].get<double>() - y) < 0.05) return true;
    }
    return false;
  };
  // (Least-squares anchors: the descent would leave the mid-edge ones out.)
  const std::string common =
      "design --example sail4 --no-anchor-descent --no-patterns --no-simulate --quiet --force -o ";
  const fs::path plain = scratch() / "edits_plain", edited = scratch() / "edits_edited", again = scratch() / "edits_again";
  ASSERT_EQ(run_velum(common + velum_test::shell_quote(plain.string()), scratch()).code, 0);
  // The sail's mid-edge anchor near (-0.24, -3.44) and its images; the centre is not an anchor.
  ASSERT_TRUE(anchor_at(plain, -0.2402537073, -3.4356591));
  ASSERT_FALSE(anchor_at(plain, 0, 0));
  const fs::path edits = scratch() / "sail_edits.json";
  std::ofstream(edits) << R"({"schema": 1, "edits": [
      {"op": "remove_anchor", "position": [-0.2402537073, -3.4356591, 2.7252142]},
      {"op": "pin_anchor", "position": [0, 0, 2.0]},
      {"op": "pin_anchor", "position": [3, 3, 3]},
      {"op": "remove_anchor", "position": [3, 3, 3]}]})";
  const auto r = run_velum(common + velum_test::shell_quote(edited.string()) + " --edits " +
                               velum_test::shell_quote(edits.string()),
                           scratch());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json d = velum_test::read_json(edited / "design.json");
  EXPECT_TRUE(d["valid"].get<bool>()) << d["reason"];
  EXPECT_TRUE(anchor_at(edited, 0, 0));                             // pinned
  EXPECT_FALSE(anchor_at(edited, -0.2402537073, -3.4356591));       // removed ...
  EXPECT_FALSE(anchor_at(edited, 0.2402537073, 3.4356591));         // ... with its mirror image
  EXPECT_EQ(d["params"]["pinned_anchors"], nlohmann::json::parse("[[0, 0, 2.0]]"));  // the last pin taken back
  EXPECT_EQ(d["params"]["removed_anchors"].size(), 1u);
  // The edits are in the folder; replaying them gives the same anchors and membrane.
  ASSERT_TRUE(fs::exists(edited / "edits.json"));
  EXPECT_EQ(velum_test::read_json(edited / "edits.json"), velum_test::read_json(edits));
  ASSERT_EQ(run_velum(common + velum_test::shell_quote(again.string()) + " --edits " +
                          velum_test::shell_quote((edited / "edits.json").string()),
                      scratch())
                .code,
            0);
  EXPECT_EQ(anchors_of(again), anchors_of(edited));
  EXPECT_EQ(velum_test::slurp(again / "membrane.obj"), velum_test::slurp(edited / "membrane.obj"));
}

TEST(Design, BadEditsAreRefusedAndNothingIsWritten) {
  namespace fs = std::filesystem;
  const fs::path out = scratch() / "bad_edits_out";
  fs::remove_all(out);
  const auto refused = [&](const std::string& text, const std::string& message) {
    const fs::path edits = scratch() / "bad_edits.json";
    std::ofstream(edits) << text;
    const auto r = run_velum("design --example sail4 --quiet -o " + velum_test::shell_quote(out.string()) +
                                 " --edits " + velum_test::shell_quote(edits.string()),
                             scratch());
    EXPECT_EQ(r.code, 3) << text;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  };
  refused(R"({"schema": 1, "edits": [{"op": "pin_anchor", "position": [0, 0, 0]}, {"op": "explode"}]})",
          "bad_edits.json: edit 2: unknown op 'explode'");
  refused(R"({"schema": 1, "edits": [{"op": "pin_anchor", "position": [0, 0]}]})", "edit 1: needs \"position\"");
  refused(R"({"schema": 1, "edits": [{"op": "set", "edges": "sometimes"}]})", "edit 1: cannot set \"edges\"");
  refused(R"({"edits": []})", "not an edit list of velum");
  refused(R"({"schema": 1, "edits": [{"op": "add_seam", "points": [[0, 0, 2]]}]})", "edit 1: needs \"points\"");
  refused(R"({"schema": 1, "edits": [{"op": "remove_seam", "points": [[0, 0, 2], [1, 1, 1]]}]})",
          "no added seam has these points");
  refused("{not json", "not valid JSON");
  // Removing a point that is also pinned, once mapped to the working mesh, is a contradiction.
  refused(R"({"schema": 1, "edits": [{"op": "pin_anchor", "position": [0, 0, 2]},
                                      {"op": "remove_anchor", "position": [0, 0, 2.001]}]})",
          "which is pinned or must be an anchor");
  EXPECT_EQ(run_velum("design --example sail4 --quiet -o x --edits /nonexistent/e.json", scratch()).code, 3);
}

// An added seam (issue 23) splits the sail, which is one patch otherwise; it
// runs through the points given; remove_seam takes it back.
TEST(Design, AnAddedSeamSplitsThePatchAndCanBeTakenBack) {
  namespace fs = std::filesystem;
  const std::string seam = R"({"op": "add_seam", "points": [[-0.2402537073, -3.4356591, 2.7252142], [0, 0, 2.6],
                                                            [0.2402537073, 3.4356591, 2.7252142]]})";
  const auto design_with = [&](const std::string& name, const std::string& edits) {
    const fs::path file = scratch() / (name + ".json"), out = scratch() / name;
    std::ofstream(file) << R"({"schema": 1, "edits": [)" + edits + "]}";
    const auto r = run_velum("design --example sail4 --no-patterns --no-simulate --quiet --force -o " +
                                 velum_test::shell_quote(out.string()) + " --edits " +
                                 velum_test::shell_quote(file.string()),
                             scratch());
    EXPECT_EQ(r.code, 0) << r.err;
    return velum_test::read_json(out / "design.json");
  };
  const nlohmann::json split = design_with("seam_added", seam);
  EXPECT_TRUE(split["valid"].get<bool>()) << split["reason"];
  EXPECT_EQ(split["summary"]["patches"].get<int>(), 2);
  // Its mirror images would overlap it (it runs across both mirror planes): the seam wins over the symmetry.
  EXPECT_NE(split["symmetry"]["message"].get<std::string>().find("not used: an added seam"), std::string::npos);
  EXPECT_EQ(split["params"]["added_seams"].size(), 1u);
  // The seam passes by the middle point: some seam vertex of the membrane lies within 2% of the diagonal of it.
  const std::string obj = velum_test::slurp(scratch() / "seam_added" / "seams.obj");
  std::istringstream in(obj);
  std::string tag;
  double best = 1e9, x, y, z;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    if (ls >> tag && tag == "v" && ls >> x >> y >> z) best = std::min(best, std::hypot(x, y));
  }
  EXPECT_LT(best, 0.02 * split["input"]["bbox_diagonal"].get<double>());
  const nlohmann::json back = design_with("seam_taken_back", seam + R"(, {"op": "remove_seam", "points":
      [[-0.2402537073, -3.4356591, 2.7252142], [0, 0, 2.6], [0.2402537073, 3.4356591, 2.7252142]]})");
  EXPECT_EQ(back["summary"]["patches"].get<int>(), 1);
  EXPECT_TRUE(back["params"]["added_seams"].empty());
}
