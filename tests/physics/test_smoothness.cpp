// The smoothness measure and gate (physics/smoothness.hpp): bends of a
// surface against its target, a crumpled surface fails, a smooth bump passes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/physics/smoothness.hpp"

namespace velum {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Smoothness, DihedralAngleSignAndSize) {
  // Flat hinge: angle 0. Face (a,b,c) has normal +z; folding the wing d down
  // (a ridge) is positive, up (a valley) negative, by atan(0.3 / 1).
  const Vec3 a(0, 0, 0);
  EXPECT_NEAR(dihedral_angle(a, Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0)), 0.0, 1e-15);
  EXPECT_NEAR(dihedral_angle(a, Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, -0.3)), std::atan(0.3), 1e-12);
  EXPECT_NEAR(dihedral_angle(a, Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0.3)), -std::atan(0.3), 1e-12);
}

TEST(Smoothness, TheTargetItselfIsSmooth) {
  const TriMesh m = make_example("canopy");
  const Topology t = build_topology(m);
  const SmoothnessResult s = measure_smoothness(m.V, m.V, m.F, t);
  EXPECT_TRUE(s.surface.smooth);
  EXPECT_EQ(s.surface.creased, 0);
  EXPECT_DOUBLE_EQ(s.surface.mean_deg, s.surface.reference_mean_deg);
  int interior = 0;
  for (int e = 0; e < t.num_edges(); ++e) interior += t.edge_faces(e, 1) >= 0;
  EXPECT_EQ(s.surface.edges, interior);
}

// Vertex noise of a third of the mean edge length along the normal is a
// crumpled surface: many edges crease, and the gate fails it; a bump of the
// same height over the whole surface is smooth and passes.
TEST(Smoothness, CrumpledFailsSmoothBumpPasses) {
  const TriMesh m = make_example("canopy");
  const Topology t = build_topology(m);
  const Eigen::MatrixX3d N = vertex_normals(m);
  const double h = mean_edge_length(m, t);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d crumpled = m.V, bumped = m.V;
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  for (int v = 0; v < m.num_vertices(); ++v) {
    crumpled.row(v) += (h / 3) * u(rng) * N.row(v);
    const double sx = (m.V(v, 0) - lo.x()) / (hi.x() - lo.x()), sy = (m.V(v, 1) - lo.y()) / (hi.y() - lo.y());
    bumped.row(v) += (h / 3) * std::sin(kPi * sx) * std::sin(kPi * sy) * N.row(v);
  }
  const SmoothnessResult c = measure_smoothness(crumpled, m.V, m.F, t);
  EXPECT_FALSE(c.surface.smooth);
  EXPECT_GT(c.surface.crease_share, 0.05);
  EXPECT_GT(c.surface.mean_deg, c.surface.mean_limit_deg);
  const SmoothnessResult b = measure_smoothness(bumped, m.V, m.F, t);
  EXPECT_TRUE(b.surface.smooth);
  EXPECT_EQ(b.surface.creased, 0);
}

// Per patch: interior edges of the patch plus its seam edges (counted in
// both patches); a crease in one patch fails that patch only.
TEST(Smoothness, PerPatchGateFindsTheCreasedPatch) {
  const TriMesh m = make_grid(10, 10);
  const Topology t = build_topology(m);
  Eigen::VectorXi fp(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f)
    fp(f) = m.V(m.F(f, 0), 0) + m.V(m.F(f, 1), 0) + m.V(m.F(f, 2), 0) < 0 ? 0 : 1;  // x in [-0.5, 0.5]
  Eigen::MatrixX3d X = m.V;
  // Fold the left end up along the line x = -0.2 (a 40 degree crease).
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V(v, 0) < -0.2 - 1e-9) X(v, 2) = (-0.2 - m.V(v, 0)) * std::tan(40.0 * kPi / 180);
  const SmoothnessResult s = measure_smoothness(X, m.V, m.F, t, fp);
  ASSERT_EQ(s.patches.size(), 2u);
  EXPECT_FALSE(s.patches[0].smooth);
  EXPECT_GT(s.patches[0].creased, 0);
  EXPECT_TRUE(s.patches[1].smooth);
  EXPECT_EQ(s.patches[1].creased, 0);
  int seam = 0, interior = 0;
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.edge_faces(e, 1) < 0) continue;
    ++interior;
    seam += fp(t.edge_faces(e, 0)) != fp(t.edge_faces(e, 1));
  }
  EXPECT_EQ(s.patches[0].edges + s.patches[1].edges, interior + seam);
  EXPECT_THROW(measure_smoothness(X, m.V.topRows(3), m.F, t), InvalidInputError);
  EXPECT_THROW(measure_smoothness(X, m.V, m.F, t, Eigen::VectorXi::Zero(3)), InvalidInputError);
}

// A fold at an anchor is the anchor's cone point, not a crease: exempting
// the vertices on the fold line (and so their neighbours' edges) clears it,
// and an exempt vertex out of range is refused.
TEST(Smoothness, EdgesAtExemptVerticesAreNotCreases) {
  const TriMesh m = make_grid(10, 10);
  const Topology t = build_topology(m);
  Eigen::MatrixX3d X = m.V;
  std::vector<int> line;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 0) < -0.2 - 1e-9) X(v, 2) = (-0.2 - m.V(v, 0)) * std::tan(40.0 * kPi / 180);
    if (std::abs(m.V(v, 0) + 0.2) < 1e-9) line.push_back(v);
  }
  ASSERT_FALSE(line.empty());
  const SmoothnessResult s = measure_smoothness(X, m.V, m.F, t);
  EXPECT_GT(s.surface.creased, 0);
  SmoothnessOptions o;
  o.exempt_vertices = line;
  EXPECT_EQ(measure_smoothness(X, m.V, m.F, t, {}, o).surface.creased, 0);
  o.exempt_vertices = {m.num_vertices()};
  EXPECT_THROW(measure_smoothness(X, m.V, m.F, t, {}, o), InvalidInputError);
}

// A target with a sharp valley (a 60 degree fold along x = 0): its fold
// edges are features, left out of the means, and do not blunt the crease
// rule, so a surface crumpled beside the valley fails (a threshold taken
// from the target's 99th percentile bend, 2 x 60 degrees, missed it).
TEST(Smoothness, CrumpledLobesBesideASharpValleyCrease) {
  const TriMesh m = make_grid(20, 20);
  const Topology t = build_topology(m);
  TriMesh target = m;
  for (int v = 0; v < m.num_vertices(); ++v) target.V(v, 2) = std::abs(m.V(v, 0)) * std::tan(kPi / 6);
  const SmoothnessResult flat = measure_smoothness(target.V, target.V, m.F, t);
  EXPECT_TRUE(flat.surface.smooth);
  EXPECT_EQ(flat.surface.feature_edges, 20);  // the grid edges on the fold line
  EXPECT_NEAR(flat.surface.mean_deg, 0.0, 1e-9);  // the planes beside it
  EXPECT_GT(flat.surface.max_deg, 59.9);
  const double h = mean_edge_length(m, t);
  const Eigen::MatrixX3d N = vertex_normals(target);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d crumpled = target.V;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V(v, 0) > 0.1) crumpled.row(v) += (h / 3) * u(rng) * N.row(v);
  const SmoothnessResult c = measure_smoothness(crumpled, target.V, m.F, t);
  EXPECT_FALSE(c.surface.smooth);
  EXPECT_GT(c.surface.crease_share, 0.05);
  EXPECT_GT(c.surface.mean_deg, c.surface.mean_limit_deg);
}

// The mean rule needs enough edges to mean something: a bump that doubles
// the mean bend of a flat sheet fails it on a 12 x 12 grid (over 60 edges)
// and leaves a 4 x 4 grid (33 edges) to the crease rule, which it passes.
TEST(Smoothness, SmallSetsAreJudgedByTheirCreases) {
  for (const int n : {4, 12}) {
    const TriMesh m = make_grid(n, n);
    const Topology t = build_topology(m);
    Eigen::MatrixX3d X = m.V;
    for (int v = 0; v < m.num_vertices(); ++v)
      X(v, 2) = 0.05 * std::cos(kPi * m.V(v, 0)) * std::cos(kPi * m.V(v, 1));
    const SmoothnessResult s = measure_smoothness(X, m.V, m.F, t);
    EXPECT_EQ(s.surface.creased, 0);
    EXPECT_GT(s.surface.mean_deg, s.surface.mean_limit_deg);
    EXPECT_EQ(s.surface.smooth, s.surface.edges < SmoothnessOptions{}.min_edges_for_mean) << n;
  }
}

}  // namespace
}  // namespace velum
