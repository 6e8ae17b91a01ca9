// Flattening of single patches: distortion metric, Tutte start, flip-free
// ARAP, injectivity and boundary-overlap checks (paper section 4.2).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"
#include "velum/develop/distortion.hpp"
#include "velum/develop/flatten.hpp"
#include "velum/develop/patches.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"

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

double area_3d(const TriMesh& m) {
  double a = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

TEST(Distortion, UniformScaleGivesKnownStretch) {
  const TriMesh m = make_example("wave", 12);
  const Eigen::MatrixX2d uv = m.V.leftCols(2) / 1.0;  // a projection: stretch > 0
  const Eigen::MatrixX3d V2 = (Eigen::MatrixX3d(m.V.rows(), 3) << uv, Eigen::VectorXd::Zero(m.V.rows())).finished();
  // Scaling the 3D copy by 1.02 gives exactly 2% on every edge of every triangle.
  const DistortionResult d = distortion(1.02 * V2, m.F, uv);
  EXPECT_NEAR(d.max_d, 2.0, 1e-9);
  EXPECT_NEAR(d.avg_d, 2.0, 1e-9);
  EXPECT_NEAR(d.avg_d_area_weighted, 2.0, 1e-9);
  EXPECT_NEAR(d.stretch.minCoeff(), 0.02, 1e-12);
  // The projection of the wave is not isometric: some triangle stretches.
  const DistortionResult p = distortion(m.V, m.F, uv);
  EXPECT_GT(p.max_d, 1.0);
  EXPECT_LE(p.avg_d, p.max_d);
  EXPECT_THROW(distortion(m.V.topRows(3), m.F, uv), InvalidInputError);
}

TEST(Flatten, HalfCylinderIsIsometric) {
  const TriMesh m = half_cylinder(24, 16);
  const FlattenResult r = flatten_patch(m.V, m.F);
  ASSERT_TRUE(r.bijective) << r.message;
  EXPECT_EQ(r.flipped, 0);
  EXPECT_EQ(r.boundary_crossings, 0);
  EXPECT_LT(r.distortion.max_d, 0.05);
  EXPECT_NEAR(signed_areas(r.uv, m.F).sum() / area_3d(m), 1.0, 1e-4);
  // Rigid-motion invariance: a rotated, shifted copy flattens just as well.
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixX3d V2 = (m.V * Q.transpose()).rowwise() + Eigen::RowVector3d(5, -3, 2);
  const FlattenResult r2 = flatten_patch(V2, m.F);
  EXPECT_TRUE(r2.bijective);
  EXPECT_LT(r2.distortion.max_d, 0.05);
}

TEST(Flatten, ConePatchIsIsometric) {
  // A quarter of a cone (half-angle 35 deg) around its axis, apex cut off.
  const double s = std::sin(35.0 * kPi / 180), c = std::cos(35.0 * kPi / 180);
  const TriMesh m = map_vertices(make_grid(20, 12, 1.0, 1.0), [&](const Vec3& p) {
    const double rho = 1.0 + 1.5 * (p.y() + 0.5);  // slant distance from the apex
    const double th = 0.5 * kPi * (p.x() + 0.5);
    return Vec3(rho * s * std::cos(th), rho * s * std::sin(th), -rho * c);
  });
  const FlattenResult r = flatten_patch(m.V, m.F);
  ASSERT_TRUE(r.bijective) << r.message;
  EXPECT_LT(r.distortion.max_d, 0.05);
  EXPECT_NEAR(signed_areas(r.uv, m.F).sum() / area_3d(m), 1.0, 1e-4);
}

TEST(Flatten, BarrelVaultMeshIsOnePatch) {
  const std::string path = std::string(VELUM_DATA_DIR) + "/barrel_vault.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const Surface s = load_surface(path);
  const FlattenResult r = flatten_patch(s.mesh.V, s.mesh.F);
  ASSERT_TRUE(r.bijective) << r.message;
  EXPECT_LT(r.distortion.max_d, 0.05) << "iterations " << r.iterations;
  EXPECT_NEAR(signed_areas(r.uv, s.mesh.F).sum() / area_3d(s.mesh), 1.0, 5e-4);
}

TEST(Flatten, CurvedPatchStaysInjective) {
  // A dome is not developable: the map has distortion but no flips, and ARAP
  // lowers the Tutte start's distortion.
  const TriMesh m = make_example("dome", 12);
  const Topology t = build_topology(m);
  const Eigen::MatrixX2d tutte = tutte_embedding(m.V, m.F, t.boundary_loops[0]);
  EXPECT_EQ(count_flipped(tutte, m.F), 0);
  const FlattenResult r = flatten_patch(m.V, m.F);
  ASSERT_TRUE(r.bijective) << r.message;
  EXPECT_GT(r.distortion.max_d, 1.0);
  EXPECT_LT(r.distortion.max_d, distortion(m.V, m.F, tutte).max_d);
  EXPECT_GT(r.iterations, 0);
  // Warm start from the result: already optimal, stays put.
  const FlattenResult w = flatten_patch(m.V, m.F, r.uv);
  EXPECT_TRUE(w.warm_started);
  EXPECT_TRUE(w.bijective);
  EXPECT_NEAR(w.distortion.max_d, r.distortion.max_d, 0.01);
}

TEST(Flatten, FlippedMapIsDetected) {
  const TriMesh m = make_grid(6, 6);
  Eigen::MatrixX2d uv = m.V.leftCols(2);
  EXPECT_EQ(count_flipped(uv, m.F), 0);
  // Push an interior vertex (3,3) across its neighbours.
  const int v = 3 * 7 + 3;
  uv.row(v) += Eigen::RowVector2d(0.4, 0.0);
  const int flips = count_flipped(uv, m.F);
  EXPECT_GT(flips, 0);
  EXPECT_LT(flips, m.num_faces());
  // Mirroring flips every triangle.
  Eigen::MatrixX2d mirror = m.V.leftCols(2);
  mirror.col(0) *= -1;
  EXPECT_EQ(count_flipped(mirror, m.F), m.num_faces());
  // A flipped warm start is rejected in favour of the Tutte start.
  const FlattenResult r = flatten_patch(m.V, m.F, uv);
  EXPECT_FALSE(r.warm_started);
  EXPECT_TRUE(r.bijective);
}

TEST(Flatten, SelfOverlappingBoundaryIsDetected) {
  // A strip wound 1.5 turns in the plane: every triangle is positive but the
  // boundary crosses itself.
  const TriMesh strip = make_grid(60, 3, 1.0, 1.0);
  const Topology t = build_topology(strip);
  auto wind = [&](double turns) {
    Eigen::MatrixX2d uv(strip.V.rows(), 2);
    for (int v = 0; v < strip.V.rows(); ++v) {
      const double th = -2 * kPi * turns * (strip.V(v, 0) + 0.5);
      const double r = 1.0 + 0.3 * (strip.V(v, 1) + 0.5);
      uv(v, 0) = r * std::cos(th);
      uv(v, 1) = r * std::sin(th);
    }
    return uv;
  };
  const Eigen::MatrixX2d open = wind(0.75), over = wind(1.5);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  // (r, th) -> polar is orientation preserving, so x -> -th, y -> r is too.
  EXPECT_EQ(count_flipped(open, strip.F), 0);
  EXPECT_EQ(count_flipped(over, strip.F), 0);
  EXPECT_EQ(boundary_self_intersections(open, t.boundary_loops[0]), 0);
  EXPECT_GT(boundary_self_intersections(over, t.boundary_loops[0]), 0);
  // A simple square and a bow tie.
  Eigen::MatrixX2d q(4, 2);
  q << 0, 0, 1, 0, 1, 1, 0, 1;
  EXPECT_EQ(boundary_self_intersections(q, {0, 1, 2, 3}), 0);
  EXPECT_EQ(boundary_self_intersections(q, {0, 2, 1, 3}), 1);
}

TEST(Flatten, NonDiskPatchIsReportedNotThrown) {
  const TriMesh cyl = make_cylinder(16, 4);
  const FlattenResult r = flatten_patch(cyl.V, cyl.F);
  EXPECT_FALSE(r.disk);
  EXPECT_FALSE(r.bijective);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.uv.rows(), 0);
  // A zero-area triangle: reported, not thrown.
  TriMesh d = make_grid(3, 3);
  d.V.row(d.F(0, 2)) = 0.5 * (d.V.row(d.F(0, 0)) + d.V.row(d.F(0, 1)));
  const FlattenResult rd = flatten_patch(d.V, d.F);
  EXPECT_TRUE(rd.disk);
  EXPECT_FALSE(rd.bijective);
  EXPECT_NE(rd.message.find("degenerate"), std::string::npos) << rd.message;
  // Unused vertices are invalid input.
  TriMesh g = make_grid(2, 2);
  g.V.conservativeResize(g.V.rows() + 1, 3);
  g.V.row(g.V.rows() - 1) = Eigen::RowVector3d(9, 9, 9);
  EXPECT_THROW(flatten_patch(g.V, g.F), InvalidInputError);
}

TEST(Patches, SeamVerticesAreDuplicated) {
  const TriMesh m = make_grid(8, 4);
  Eigen::VectorXi fp(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const double cx = (m.V(m.F(f, 0), 0) + m.V(m.F(f, 1), 0) + m.V(m.F(f, 2), 0)) / 3;
    fp(f) = cx < 0 ? 3 : 7;  // non-contiguous ids
  }
  const auto P = extract_patches(m.F, m.num_vertices(), fp);
  ASSERT_EQ(P.size(), 2u);
  EXPECT_EQ(P[0].id, 3);
  EXPECT_EQ(P[1].id, 7);
  EXPECT_EQ(P[0].faces.size() + P[1].faces.size(), static_cast<size_t>(m.num_faces()));
  // The seam x = 0 has 5 vertices, present in both patches.
  EXPECT_EQ(P[0].vertices.size() + P[1].vertices.size(), static_cast<size_t>(m.num_vertices() + 5));
  for (const auto& p : P)
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.vertices[p.F(f, k)], m.F(p.faces[f], k));
  EXPECT_EQ(P[0].local_vertex(P[0].vertices[4]), 4);
  Eigen::VectorXi bad = fp;
  bad(0) = -1;
  EXPECT_THROW(extract_patches(m.F, m.num_vertices(), bad), InvalidInputError);
}

}  // namespace
}  // namespace velum
