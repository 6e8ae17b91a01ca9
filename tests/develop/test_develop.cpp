// The developability loop (paper section 4.2, Fig. 4).
#include <gtest/gtest.h>

#include <cmath>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/develop/develop.hpp"
#include "velum/examples/shapes.hpp"

namespace velum {
namespace {

// Every 4th boundary vertex of the first loop.
std::vector<int> boundary_anchors(const Topology& t, int step) {
  std::vector<int> a;
  for (size_t i = 0; i < t.boundary_loops[0].size(); i += step) a.push_back(t.boundary_loops[0][i]);
  return a;
}

// Quadrants of the plan by face centroid.
Eigen::VectorXi quadrants(const TriMesh& m) {
  Eigen::VectorXi fp(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0;
    fp(f) = (c.x() > 0 ? 1 : 0) + (c.y() > 0 ? 2 : 0);
  }
  return fp;
}

// The dome (resolution 16) with every 4th boundary vertex anchored, and the
// tight stretch limits its loop is tested with.
struct DomeCase {
  TriMesh m = make_example("dome", 16);
  Topology t = build_topology(m);
  std::vector<int> anchors = boundary_anchors(t, 4);
};
DevelopOptions tight_limits() {
  DevelopOptions o;
  o.max_avg_stretch = 0.004;
  o.max_max_stretch = 0.012;
  return o;
}

TEST(Develop, DevelopableInputNeedsNoRound) {
  const TriMesh m = make_example("vault", 16);
  const Topology t = build_topology(m);
  Eigen::VectorXi fp(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) fp(f) = m.V(m.F(f, 0), 1) + m.V(m.F(f, 1), 1) + m.V(m.F(f, 2), 1) > 0 ? 1 : 0;
  const DevelopResult r = develop(m, t, fp, boundary_anchors(t, 4));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  ASSERT_EQ(r.patches.size(), 2u);
  EXPECT_LT(r.max_d, 0.05);
  EXPECT_EQ(r.max_displacement, 0.0);
  for (const auto& p : r.patches) {
    EXPECT_TRUE(p.bijective);
    EXPECT_EQ(p.iterations, 0);
  }
}

// Dome as one patch, untethered: ~6.5% Max D initially. With a tight limit
// (0.4% / 1.2%) a smooth surface cannot get there (the first version's PBD
// did, by pleating), but the loop must still cut Max D at least 1.3x and
// Avg D at least 2x, and say honestly whether the result is smooth: converged is
// false unless the patch is both within the limits and smooth.
TEST(Develop, DomePatchBecomesNearlyDevelopable) {
  const DomeCase dome;
  const TriMesh& m = dome.m;
  const Topology& t = dome.t;
  const std::vector<int>& anchors = dome.anchors;
  const Eigen::VectorXi fp = Eigen::VectorXi::Zero(m.num_faces());
  DevelopOptions o = tight_limits();
  const DevelopResult r = develop(m, t, fp, anchors, o);
  ASSERT_EQ(r.patches.size(), 1u);
  const PatchMap& p = r.patches[0];
  EXPECT_TRUE(p.bijective) << p.message;
  EXPECT_EQ(r.converged, p.within_limit && p.smoothness.smooth);
  EXPECT_GT(p.max_d_initial, 3.0);
  EXPECT_GE(p.max_d_initial / p.max_d, 1.3) << p.max_d_initial << " -> " << p.max_d;
  EXPECT_GE(p.avg_d_initial / p.avg_d, 2.0) << p.avg_d_initial << " -> " << p.avg_d;
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.max_displacement, 10.0);
  EXPECT_GT(r.max_displacement, 0.0);
  EXPECT_LE(r.mean_displacement, r.max_displacement);
  for (int v : anchors) EXPECT_EQ(r.V.row(v), m.V.row(v)) << "anchor " << v;
  // Flat area vs 3D area within the stretch bound: each edge ratio l2/l3 is in
  // [1/(1+s), 1/(1-s)], so the area ratio is within the squares.
  const double s = p.max_d / 100;
  const double ratio = p.area_2d / p.area_3d;
  EXPECT_GE(ratio, 1 / ((1 + s) * (1 + s)));
  EXPECT_LE(ratio, 1 / ((1 - s) * (1 - s)));
  // The membrane moved, but stays a dome: the distortion of the first map is
  // recorded against the input.
  EXPECT_NEAR(bbox_diagonal(r.V), r.diagonal, 0.02 * r.diagonal);
}

// Dome in 4 quadrant patches (seams shared): starts near the default limit;
// a tight limit shows the loop works across welded seams. (0.6% max stretch
// was reached by creasing the dome; smooth, it reaches 1%.)
TEST(Develop, DomeQuadrantsAreWeldedAndSolved) {
  const TriMesh m = make_example("dome", 16);
  const Topology t = build_topology(m);
  const Eigen::VectorXi fp = quadrants(m);
  DevelopOptions o;
  o.max_avg_stretch = 0.003;
  o.max_max_stretch = 0.01;
  const DevelopResult r = develop(m, t, fp, boundary_anchors(t, 4), o);
  ASSERT_EQ(r.patches.size(), 4u);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.smoothness.surface.smooth);
  EXPECT_LT(r.max_displacement, 2.0);
  EXPECT_LE(r.max_d, 1.0);
  EXPECT_GE(r.max_d_initial / r.max_d, 2.0);
  int total_faces = 0;
  for (const auto& p : r.patches) {
    EXPECT_TRUE(p.bijective) << "patch " << p.id << ": " << p.message;
    EXPECT_TRUE(p.within_limit);
    EXPECT_LE(p.iterations, r.iterations);
    EXPECT_EQ(p.uv.rows(), static_cast<int>(p.vertices.size()));
    const double s = p.max_d / 100;
    EXPECT_NEAR(p.area_2d / p.area_3d, 1.0, 2 * s + s * s + 1e-12);
    total_faces += static_cast<int>(p.F.rows());
  }
  EXPECT_EQ(total_faces, m.num_faces());
}

TEST(Develop, ResultDoesNotDependOnThreadCount) {
  const TriMesh m = make_example("dome", 12);
  const Topology t = build_topology(m);
  const Eigen::VectorXi fp = quadrants(m);
  DevelopOptions o;
  o.max_avg_stretch = 0.002;
  o.max_max_stretch = 0.006;
  o.max_iterations = 4;
  o.threads = 1;
  const DevelopResult r1 = develop(m, t, fp, boundary_anchors(t, 4), o);
  o.threads = 2;
  const DevelopResult r2 = develop(m, t, fp, boundary_anchors(t, 4), o);
  EXPECT_GT(r1.iterations, 0);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_TRUE(r1.V == r2.V);
  ASSERT_EQ(r1.patches.size(), r2.patches.size());
  for (size_t p = 0; p < r1.patches.size(); ++p) {
    EXPECT_TRUE(r1.patches[p].uv == r2.patches[p].uv) << "patch " << p;
    EXPECT_EQ(r1.patches[p].max_d, r2.patches[p].max_d);
  }
}

TEST(Develop, NonDiskPatchIsReported) {
  // A cylinder as one patch is an annulus: reported, not thrown; the loop
  // leaves it alone.
  const TriMesh m = make_cylinder(16, 6);
  const Topology t = build_topology(m);
  const DevelopResult r = develop(m, t, Eigen::VectorXi::Zero(m.num_faces()), {});
  ASSERT_EQ(r.patches.size(), 1u);
  EXPECT_FALSE(r.patches[0].disk);
  EXPECT_FALSE(r.patches[0].bijective);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.patches[0].message.empty());
  EXPECT_EQ(r.iterations, 0);
  EXPECT_THROW(develop(m, t, Eigen::VectorXi::Zero(3), {}), InvalidInputError);
  EXPECT_THROW(develop(m, t, Eigen::VectorXi::Zero(m.num_faces()), {m.num_vertices()}), InvalidInputError);
}

// The tether is a hard bound: with radius r around the input, no free vertex
// ends farther than r from its input position, though without it the loop
// moves them farther; anchors stay.
TEST(Develop, TetherBoundsTheDisplacement) {
  const DomeCase dome;
  const TriMesh& m = dome.m;
  const Topology& t = dome.t;
  const std::vector<int>& anchors = dome.anchors;
  const Eigen::VectorXi fp = Eigen::VectorXi::Zero(m.num_faces());
  DevelopOptions o = tight_limits();
  const DevelopResult free = develop(m, t, fp, anchors, o);
  const double diag = bbox_diagonal(m.V);
  const double r = 0.5 * (free.max_displacement / 100.0) * diag;  // half of what the free loop needs
  o.tether_centres = m.V;
  o.tether_radius = r;
  const DevelopResult tied = develop(m, t, fp, anchors, o);
  const double moved = (tied.V - m.V).rowwise().norm().maxCoeff();
  EXPECT_LE(moved, r * (1 + 1e-12));
  EXPECT_GT(moved, 0.9 * r);  // the bound is active
  EXPECT_GT(free.max_displacement / 100.0 * diag, 1.9 * r);
  for (int v : anchors) EXPECT_EQ(tied.V.row(v), m.V.row(v)) << "anchor " << v;
  // Still lowers the distortion, within what the bound allows.
  EXPECT_LT(tied.patches[0].max_d, 0.8 * tied.patches[0].max_d_initial);
  o.tether_centres = Eigen::MatrixX3d::Zero(3, 3);
  EXPECT_THROW(develop(m, t, fp, anchors, o), InvalidInputError);
}

// A loop started from its own result needs no round (the patches start
// within the limits) and returns that state with the anchors in place;
// the displacement is still measured from the membrane.
TEST(Develop, WarmStartFromADevelopedStateNeedsNoRound) {
  const DomeCase dome;
  const TriMesh& m = dome.m;
  const Topology& t = dome.t;
  const std::vector<int>& anchors = dome.anchors;
  const Eigen::VectorXi fp = quadrants(m);
  DevelopOptions o = tight_limits();
  const DevelopResult cold = develop(m, t, fp, anchors, o);
  ASSERT_TRUE(cold.converged);
  ASSERT_GT(cold.iterations, 0);
  o.initial_positions = cold.V;
  const DevelopResult warm = develop(m, t, fp, anchors, o);
  EXPECT_TRUE(warm.converged);
  EXPECT_EQ(warm.iterations, 0);
  EXPECT_LT((warm.V - cold.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(warm.max_displacement, cold.max_displacement, 1e-9);
  // A start with the anchors elsewhere: they are put back on the membrane.
  o.initial_positions = cold.V;
  for (int v : anchors) o.initial_positions(v, 2) += 0.1;
  const DevelopResult moved = develop(m, t, fp, anchors, o);
  for (int v : anchors) EXPECT_EQ(moved.V.row(v), m.V.row(v)) << "anchor " << v;
  o.initial_positions = Eigen::MatrixX3d::Zero(2, 3);
  EXPECT_THROW(develop(m, t, fp, anchors, o), InvalidInputError);
}

}  // namespace
}  // namespace velum
