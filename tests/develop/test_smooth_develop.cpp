// The smooth developability loop on shapes with known answers: a
// developable cylinder and a spherical cap.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
