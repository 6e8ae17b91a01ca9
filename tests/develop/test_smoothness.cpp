// The smoothness measure and gate (physics/smoothness.hpp), and the smooth
// developability loop on shapes with known answers: a developable cylinder
// and a spherical cap.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/develop/develop.hpp"
#include "velum/physics/smoothness.hpp"
#include "velum/examples/shapes.hpp"

namespace velum {
namespace {

constexpr double kPi = std::numbers::pi;

// Spherical cap of angular radius phi on the unit sphere: the disk's polar
// radius becomes the geodesic distance from the pole.
TriMesh spherical_cap(int rings, double phi) {
  TriMesh m = make_disk(rings, phi);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.V(v, 0), y = m.V(v, 1), r = std::hypot(x, y);
    const double th = std::atan2(y, x);
    m.V.row(v) << std::sin(r) * std::cos(th), std::sin(r) * std::sin(th), std::cos(r);
  }
  return m;
}

std::vector<int> every_kth_boundary_vertex(const Topology& t, int k) {
  std::vector<int> a;
  for (size_t i = 0; i < t.boundary_loops[0].size(); i += k) a.push_back(t.boundary_loops[0][i]);
  return a;
}

TEST(Smoothness, TheTargetItselfIsSmooth) {
  const TriMesh m = make_example("canopy");
  const Topology t = build_topology(m);
  const SmoothnessResult s = measure_smoothness(m.V, m.V, m.F, t);
  EXPECT_TRUE(s.surface.smooth);
  EXPECT_EQ(s.surface.creased, 0);
  EXPECT_DOUBLE_EQ(s.surface.mean_deg, s.surface.reference_mean_deg);
  EXPECT_GE(s.crease_threshold_deg, 20.0);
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

// A developable half cylinder cut in two patches: flat maps with (almost)
// zero stretch at once, no round needed, the surface unchanged and smooth.
TEST(Develop, CylinderPatchesKeepZeroStretchAndStaySmooth) {
  TriMesh m = make_grid(24, 12, kPi, 2.0);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double a = m.V(v, 0) - kPi / 2, y = m.V(v, 1);
    m.V.row(v) << std::sin(a), y, std::cos(a);
  }
  const Topology t = build_topology(m);
  Eigen::VectorXi fp(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) fp(f) = m.V(m.F(f, 0), 0) + m.V(m.F(f, 1), 0) + m.V(m.F(f, 2), 0) > 0;
  DevelopOptions o;
  o.max_avg_stretch = 0.001;
  o.max_max_stretch = 0.003;
  const DevelopResult r = develop(m, t, fp, every_kth_boundary_vertex(t, 4), o);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_LT(r.max_d, 0.05);  // percent
  EXPECT_TRUE(r.smoothness.surface.smooth);
  EXPECT_LT(std::abs(r.smoothness.surface.mean_deg - r.smoothness.surface.reference_mean_deg), 1e-9);
  for (const auto& p : r.patches) EXPECT_TRUE(p.smoothness.smooth);
}

// A spherical cap of angular radius phi cannot be flattened without stretch:
// flattened with lengths kept along the radii (the azimuthal equidistant
// map) the rim is stretched by phi / sin(phi) - 1 ~ phi^2 / 6; the ARAP
// flattening splits that between the centre and the rim, so its max edge
// stretch lies between phi^2 / 24 and phi^2 / 6. The loop, tethered to 2% of
// the diagonal, lowers the stretch and keeps the cap smooth when its bending
// length is long enough for this one patch (the design's default, shorter,
// lets the gate catch a pleating patch and gives it a seam instead); without
// bending the same loop crumples it.
TEST(Develop, SphericalCapReachesItsCurvatureStretchAndStaysSmooth) {
  const double phi = 0.6;
  const TriMesh m = spherical_cap(20, phi);
  const Topology t = build_topology(m);
  const Eigen::VectorXi fp = Eigen::VectorXi::Zero(m.num_faces());
  DevelopOptions o;
  o.max_avg_stretch = 0.001;
  o.max_max_stretch = 0.003;
  o.tether_centres = m.V;
  o.tether_radius = 0.02 * bbox_diagonal(m.V);
  o.bending_length = 0.004;
  const DevelopResult r = develop(m, t, fp, every_kth_boundary_vertex(t, 4), o);
  const double expected = phi * phi;  // fraction; in percent below
  EXPECT_GT(r.max_d_initial, 100 * expected / 24);
  EXPECT_LT(r.max_d_initial, 100 * expected / 6);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.avg_d, 0.8 * r.avg_d_initial);
  EXPECT_TRUE(r.smoothness.surface.smooth) << "mean " << r.smoothness.surface.mean_deg << " limit "
                                           << r.smoothness.surface.mean_limit_deg << " creased "
                                           << r.smoothness.surface.creased << " max " << r.smoothness.surface.max_deg
                                           << " D " << r.avg_d << " / " << r.max_d << " from " << r.avg_d_initial
                                           << " / " << r.max_d_initial;
  EXPECT_LE((r.V - m.V).rowwise().norm().maxCoeff(), o.tether_radius * (1 + 1e-12));
  o.bending_length = 0;
  const DevelopResult pleated = develop(m, t, fp, every_kth_boundary_vertex(t, 4), o);
  EXPECT_FALSE(pleated.smoothness.surface.smooth);
  EXPECT_FALSE(pleated.converged);
  EXPECT_LT(pleated.avg_d, r.avg_d);  // the pleats buy their low stretch
}

}  // namespace
}  // namespace velum
