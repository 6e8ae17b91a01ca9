// Symmetric designs (paper Fig. 12): on a mirror-symmetric input the seams,
// the anchors and the cutting patterns map onto their mirror images, measured
// on the geometry of the result; an asymmetric input is designed without
// symmetry and says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/pipeline/design.hpp"

namespace velum {
namespace {

DesignParams fast_params() {
  DesignParams p;
  p.finalize = false;  // the symmetry does not depend on the final delta
  return p;
}

// Sorted 2D edge lengths of a pattern: equal for congruent patterns.
std::vector<double> edge_lengths_2d(const PatchMap& pm) {
  std::vector<double> l;
  for (int f = 0; f < pm.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) l.push_back((pm.uv.row(pm.F(f, k)) - pm.uv.row(pm.F(f, (k + 1) % 3))).norm());
  std::sort(l.begin(), l.end());
  return l;
}

double signed_area(const PatchMap& pm) {
  double a = 0;
  for (int f = 0; f < pm.F.rows(); ++f) {
    const Vec2 p = pm.uv.row(pm.F(f, 0)), q = pm.uv.row(pm.F(f, 1)), r = pm.uv.row(pm.F(f, 2));
    a += 0.5 * ((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
  }
  return a;
}

// The checks every symmetric design must pass, from the result's geometry.
void expect_symmetric(const DesignResult& r, int planes) {
  ASSERT_EQ(static_cast<int>(r.symmetry.planes.size()), planes) << r.symmetry.message;
  ASSERT_EQ(static_cast<int>(r.symmetry.group.elements.size()), planes == 2 ? 3 : planes);
  const double diag = r.bbox_diagonal;
  // Seams: every seam vertex's mirror image is a seam vertex (0.5% of the diagonal, the bar).
  const Topology t = build_topology(r.target);
  std::vector<Vec3> seam;
  for (int e = 0; e < t.num_edges(); ++e)
    if (r.layout.seam_edge[e])
      for (int c = 0; c < 2; ++c) seam.push_back(r.membrane.vertex(t.edges(e, c)));
  ASSERT_FALSE(seam.empty());
  for (const auto& g : r.symmetry.group.elements)
    for (const Vec3& p : seam) {
      double best = 1e300;
      for (const Vec3& q : seam) best = std::min(best, (g.apply(p) - q).norm());
      EXPECT_LE(best, 0.005 * diag);
    }
  EXPECT_LE(r.symmetry.seam_mismatch, 0.005);
  // Anchors: the set maps onto itself exactly (positions, not only ids).
  for (const auto& g : r.symmetry.group.elements)
    for (const Anchor& a : r.anchors) {
      double best = 1e300;
      for (const Anchor& b : r.anchors) best = std::min(best, (g.apply(a.position) - b.position).norm());
      EXPECT_LE(best, 1e-6 * diag);
    }
  EXPECT_EQ(r.symmetry.unmatched_anchors, 0);
  // The membrane itself is symmetric.
  EXPECT_LE(r.symmetry.group.asymmetry(r.membrane.V), 1e-6 * diag);
  // Mirror patterns are congruent: same sorted edge lengths and area, positive orientation.
  int images = 0;
  for (const PatchMap& pm : r.patterns) {
    if (pm.mirror_of < 0) continue;
    ++images;
    const auto it = std::find_if(r.patterns.begin(), r.patterns.end(), [&](const PatchMap& q) { return q.id == pm.mirror_of; });
    ASSERT_NE(it, r.patterns.end());
    EXPECT_LT(it->id, pm.id);
    const auto a = edge_lengths_2d(pm), b = edge_lengths_2d(*it);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9 * diag);
    EXPECT_NEAR(signed_area(pm), signed_area(*it), 1e-9 * diag * diag);
    EXPECT_GT(signed_area(pm), 0);
  }
  EXPECT_GT(images, 0);
  EXPECT_EQ(r.summary.distinct_patterns, r.summary.patches - images);
  EXPECT_LT(r.summary.distinct_patterns, r.summary.patches);
}

TEST(SymmetryDesign, DomeIsSymmetricAboutTwoPlanes) {
  const DesignResult r = design(make_example("dome"), fast_params());
  ASSERT_TRUE(r.valid) << r.reason;
  expect_symmetric(r, 2);
}

TEST(SymmetryDesign, WaveIsSymmetricAboutOnePlane) {
  const DesignResult r = design(make_example("wave"), fast_params());
  ASSERT_TRUE(r.valid) << r.reason;
  expect_symmetric(r, 1);
  EXPECT_NEAR(std::abs(r.symmetry.planes[0].normal.x()), 1.0, 1e-6);
}

TEST(SymmetryDesign, NoiseBelowTheToleranceIsStillSymmetric) {
  TriMesh m = make_example("dome");
  const double diag = bbox_diagonal(m.V);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int v = 0; v < m.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) m.V(v, k) += 1e-4 * diag * u(rng);
  const DesignResult r = design(m, fast_params());
  ASSERT_TRUE(r.valid) << r.reason;
  expect_symmetric(r, 2);
  for (double d : r.symmetry.distance) EXPECT_LE(d, 0.005);
}

TEST(SymmetryDesign, AsymmetricInputSaysSo) {
  const DesignResult r = design(make_example("canopy"), fast_params());
  EXPECT_TRUE(r.symmetry.planes.empty());
  EXPECT_TRUE(r.symmetry.group.empty());
  EXPECT_NE(r.symmetry.message.find("no mirror plane"), std::string::npos) << r.symmetry.message;
  EXPECT_EQ(r.summary.distinct_patterns, r.summary.patches);
}

TEST(SymmetryDesign, NoneTurnsItOff) {
  DesignParams p = fast_params();
  p.symmetry.mode = SymmetryMode::None;
  const DesignResult r = design(make_example("dome"), p);
  EXPECT_TRUE(r.symmetry.planes.empty());
  for (const PatchMap& pm : r.patterns) EXPECT_LT(pm.mirror_of, 0);
}

// Real meshes with mirror planes (mesh/symmetry tests list which qualify):
// station (one plane, rebuilt), british_museum_roof (two planes).
TEST(SymmetryDesign, RealMeshesAreSymmetric) {
  for (const auto& [file, planes] : std::vector<std::pair<const char*, int>>{{"station.ply", 1}, {"british_museum_roof.ply", 2}}) {
    SCOPED_TRACE(file);
    const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/" + file);
    const DesignResult r = design(s.mesh, fast_params());
    ASSERT_TRUE(r.valid) << r.reason;
    expect_symmetric(r, planes);
  }
}

}  // namespace
}  // namespace velum
