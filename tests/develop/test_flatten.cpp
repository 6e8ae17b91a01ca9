#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "velum/core/topology.hpp"
#include "velum/develop/distortion.hpp"
#include "velum/develop/flatten.hpp"
#include "velum/examples/shapes.hpp"

namespace velum {
namespace {

constexpr double kPi = std::numbers::pi;

// Half cylinder of radius 1 (angle 0..pi), length 2: developable, a disk.
TriMesh half_cylinder(int nx, int ny) {
  return map_vertices(make_grid(nx, ny, 1.0, 2.0), [](const Vec3& p) {
    const double t = kPi * (p.x() + 0.5);
    return Vec3(std::cos(t), p.y(), std::sin(t));
  });
}

TEST(Flatten, HalfCylinderIsIsometric) {
  const TriMesh m = half_cylinder(24, 16);
  const FlattenResult r = flatten_patch(m.V, m.F);
  ASSERT_TRUE(r.bijective) << r.message;
  EXPECT_LT(r.distortion.max_d, 0.05);
  std::printf("half cylinder: iters %d energy %g avg %g max %g\n", r.iterations, r.energy, r.distortion.avg_d, r.distortion.max_d);
}

}  // namespace
}  // namespace velum
