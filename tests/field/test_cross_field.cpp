// Tests of the principal curvatures and the cross field (src/velum/field/).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {


/// Angle (degrees, 0..45) between the cross at v and the tangent projection of d.
double cross_deviation_deg(const CrossField& f, int v, Vec3 d) {
  const Vec3 n = f.normal.row(v).transpose();
  d -= d.dot(n) * n;
  const double phi = std::atan2(d.dot(f.e2.row(v).transpose()), d.dot(f.e1.row(v).transpose()));
  return std::abs(std::remainder(f.theta[v] - phi, kPi / 2)) * 180 / kPi;
}

Surface load(const std::string& name) { return load_surface(std::string(VELUM_DATA_DIR) + "/" + name); }

TriMesh hypar(int n) {
  return map_vertices(make_grid(n, n, 2, 2), [](const Vec3& p) { return Vec3(p.x(), p.y(), p.x() * p.y()); });
}

TriMesh ellipsoid(int subdivisions) {
  return map_vertices(make_sphere(subdivisions), [](const Vec3& p) { return Vec3(p.x(), 1.4 * p.y(), 1.9 * p.z()); });
}

/// Two disjoint meshes in one.
TriMesh disjoint_union(const TriMesh& a, const TriMesh& b, const Vec3& shift) {
  TriMesh m;
  m.V.resize(a.num_vertices() + b.num_vertices(), 3);
  m.F.resize(a.num_faces() + b.num_faces(), 3);
  m.V.topRows(a.num_vertices()) = a.V;
  m.V.bottomRows(b.num_vertices()) = b.V.rowwise() + shift.transpose();
  m.F.topRows(a.num_faces()) = a.F;
  m.F.bottomRows(b.num_faces()) = b.F.array() + a.num_vertices();
  return m;
}

}  // namespace

// --- curvature --------------------------------------------------------------

TEST(Curvature, SphereOfRadiusR) {
  for (double r : {0.01, 2.5, 300.0}) {
    const TriMesh m = map_vertices(make_sphere(3), [r](const Vec3& p) { return Vec3(r * p); });
    const Topology t = build_topology(m);
    const Curvature c = principal_curvatures(m, t);
    const Eigen::MatrixX3d N = vertex_normals(m);
    for (int v = 0; v < m.num_vertices(); ++v) {
      // Outward normals: the sphere bends away from them, so k < 0.
      ASSERT_GT(N.row(v).dot(m.V.row(v)), 0);
      EXPECT_NEAR(c.k1[v] * r, -1.0, 0.02) << "vertex " << v << " r " << r;
      EXPECT_NEAR(c.k2[v] * r, -1.0, 0.02) << "vertex " << v << " r " << r;
      EXPECT_GE(c.k1[v], c.k2[v]);
      EXPECT_NEAR(c.d1.row(v).norm(), 1.0, 1e-12);
      EXPECT_NEAR(c.d1.row(v).dot(N.row(v)), 0.0, 1e-12);
      EXPECT_NEAR(c.d1.row(v).dot(c.d2.row(v)), 0.0, 1e-12);
    }
  }
}

TEST(Curvature, CylinderIncludingBoundary) {
  const double r = 1.5;
  const TriMesh m = make_cylinder(64, 20, r, 3.0);
  const Topology t = build_topology(m);
  const Curvature c = principal_curvatures(m, t);
  int boundary = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    boundary += t.boundary_vertex[v];
    // Outward normals: k1 ~ 0 along the axis, k2 ~ -1/r around.
    EXPECT_NEAR(c.k1[v] * r, 0.0, 0.02) << "vertex " << v;
    EXPECT_NEAR(c.k2[v] * r, -1.0, 0.02) << "vertex " << v;
    EXPECT_GT(std::abs(c.d1(v, 2)), std::cos(1.0 * kPi / 180)) << "k1 direction not along the axis at " << v;
  }
  EXPECT_EQ(boundary, 128);
}

TEST(Curvature, HyparCentre) {
  // z = xy: k = +-1 at the origin, directions along x = +-y.
  const TriMesh m = hypar(40);
  const Topology t = build_topology(m);
  const Curvature c = principal_curvatures(m, t);
  int centre = -1;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V.row(v).head<2>().norm() < 1e-9) centre = v;
  ASSERT_GE(centre, 0);
  EXPECT_NEAR(c.k1[centre], 1.0, 0.02);
  EXPECT_NEAR(c.k2[centre], -1.0, 0.02);
  EXPECT_NEAR(std::abs(c.d1(centre, 0)), std::sqrt(0.5), 0.01);
  EXPECT_NEAR(std::abs(c.d1(centre, 1)), std::sqrt(0.5), 0.01);
}

TEST(Curvature, NoisySphereStaysClose) {
  // Radial noise (seeded) of 3% and 10% of the edge length: the fit averages
  // it out, the noisier mesh with larger neighbourhoods.
  const TriMesh base = make_sphere(4);
  const Topology t = build_topology(base);
  const double h = mean_edge_length(base, t);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::VectorXd noise = Eigen::VectorXd::NullaryExpr(base.num_vertices(), [&] { return u(rng); });
  for (double amp : {0.03, 0.1}) {
    TriMesh m = base;
    for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) *= 1 + amp * h * noise[v];
    const Curvature c = principal_curvatures(m, t);
    std::vector<double> err;
    for (int v = 0; v < m.num_vertices(); ++v) {
      ASSERT_TRUE(std::isfinite(c.k1[v]) && std::isfinite(c.k2[v]));
      err.push_back(std::abs(0.5 * (c.k1[v] + c.k2[v]) + 1.0));
    }
    std::sort(err.begin(), err.end());
    std::cout << "noise " << amp << ": median mean-curvature error " << err[err.size() / 2] << ", rings mean "
              << c.rings.cast<double>().mean() << "\n";
    EXPECT_LT(err[err.size() / 2], amp < 0.05 ? 0.15 : 0.25) << "noise " << amp;
  }
}

TEST(Curvature, CoarseAndBoundaryNeighbourhoodsGrow) {
  // A 3 x 3 grid: corner vertices have only 3 neighbours. With automatic rings
  // every vertex gets a well-posed fit (a plane: zero curvature).
  const TriMesh m = make_grid(3, 3);
  const Topology t = build_topology(m);
  const Curvature c = principal_curvatures(m, t);
  for (int v = 0; v < m.num_vertices(); ++v) {
    EXPECT_NEAR(c.k1[v], 0.0, 1e-9);
    EXPECT_NEAR(c.k2[v], 0.0, 1e-9);
  }
  // A fixed single ring on the hypar's boundary still gives finite values.
  const TriMesh hp = hypar(6);
  const Curvature c1 = principal_curvatures(hp, build_topology(hp), {.rings = 1});
  for (int v = 0; v < hp.num_vertices(); ++v) EXPECT_TRUE(std::isfinite(c1.k1[v]) && std::isfinite(c1.k2[v]));
}

TEST(Curvature, ThreadCountDoesNotChangeTheResult) {
  const TriMesh m = ellipsoid(4);
  const Topology t = build_topology(m);
  const Curvature a = principal_curvatures(m, t, {.threads = 1});
  const Curvature b = principal_curvatures(m, t, {.threads = 3});
  EXPECT_EQ((a.k1 - b.k1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.d1 - b.d1).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Curvature, RejectsBadInput) {
  const TriMesh m = make_grid(3, 3);
  const Topology t = build_topology(make_grid(4, 3));
  EXPECT_THROW(principal_curvatures(m, t), InvalidInputError);
  EXPECT_THROW(principal_curvatures(m, build_topology(m), {.rings = -1}), InvalidInputError);
}

// --- cross field ------------------------------------------------------------

TEST(CrossField, CylinderFollowsAxisAndCircumference) {
  const TriMesh m = make_cylinder(48, 16, 1.0, 2.0);
  const Topology t = build_topology(m);
  const CrossField f = compute_cross_field(m, t);
  double sum = 0;
  for (int v = 0; v < m.num_vertices(); ++v) sum += cross_deviation_deg(f, v, Vec3::UnitZ());
  EXPECT_LT(sum / m.num_vertices(), 2.0);
  EXPECT_TRUE(f.singularities.empty());
  const FieldStats s = field_stats(f, t);
  EXPECT_EQ(s.alignment_vertices, m.num_vertices());
  EXPECT_LT(s.alignment_mean_deg, 2.0);
  EXPECT_EQ(s.fallback_components, 0);
}

TEST(CrossField, BarrelVaultFollowsItsAxis) {
  const Surface s = load("barrel_vault.ply");
  const CrossField f = compute_cross_field(s.mesh, s.topology);
  double sum = 0, worst = 0;
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const double d = cross_deviation_deg(f, v, Vec3::UnitY());  // the vault's axis is y
    sum += d;
    worst = std::max(worst, d);
  }
  EXPECT_LT(sum / s.mesh.num_vertices(), 2.0);
  EXPECT_LT(worst, 10.0);
  EXPECT_TRUE(f.singularities.empty());
  const FieldStats st = field_stats(f, s.topology);
  EXPECT_LT(st.alignment_p95_deg, 2.0);
}

TEST(CrossField, NoisyBarrelVaultStaysAligned) {
  Surface s = load("barrel_vault.ply");
  const double h = mean_edge_length(s.mesh, s.topology);
  const Eigen::MatrixX3d N = vertex_normals(s.mesh);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::VectorXd noise = Eigen::VectorXd::NullaryExpr(s.mesh.num_vertices(), [&] { return u(rng); });
  for (double amp : {0.03, 0.1}) {
    TriMesh m = s.mesh;
    for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) += amp * h * noise[v] * N.row(v);
    const CrossField f = compute_cross_field(m, s.topology);
    double sum = 0;
    for (int v = 0; v < m.num_vertices(); ++v) sum += cross_deviation_deg(f, v, Vec3::UnitY());
    std::cout << "noise " << amp << ": mean deviation " << sum / m.num_vertices() << " deg, rings mean " << f.curvature.rings.cast<double>().mean() << "\n";
    EXPECT_LT(sum / m.num_vertices(), 5.0) << "noise " << amp << " of the edge length";
  }
}

TEST(CrossField, FlatDiskIsSmoothWithoutSingularities) {
  const TriMesh m = make_disk(12);
  const Topology t = build_topology(m);
  const CrossField f = compute_cross_field(m, t);
  EXPECT_TRUE(f.singularities.empty());
  EXPECT_EQ(f.fallback_components, 1);
  const FieldStats s = field_stats(f, t);
  EXPECT_LT(s.jump_max_deg, 1.0);
  EXPECT_NEAR(f.anisotropy.maxCoeff(), 0.0, 1e-6);
}

TEST(CrossField, SphereIndexSumIsTwo) {
  for (int sub : {2, 3}) {
    const TriMesh m = make_sphere(sub);
    const Topology t = build_topology(m);
    const CrossField f = compute_cross_field(m, t);
    EXPECT_EQ(f.index_sum(), 8) << "subdivisions " << sub;  // 4 x chi = 8 quarter turns
    EXPECT_EQ(f.fallback_components, 1);                    // umbilic everywhere
    for (const auto& x : f.singularities) EXPECT_NEAR(x.position.norm(), 1.0, 0.05);
  }
  const TriMesh e = ellipsoid(3);
  const CrossField fe = compute_cross_field(e, build_topology(e));
  EXPECT_EQ(fe.index_sum(), 8);
  EXPECT_EQ(fe.fallback_components, 0);
}

TEST(CrossField, SpotIndexSumIsTwo) {
  const Surface s = load("spot.ply");
  ASSERT_EQ(s.topology.euler_characteristic(), 2);
  const CrossField f = compute_cross_field(s.mesh, s.topology);
  EXPECT_EQ(f.index_sum(), 8);
  const FieldStats st = field_stats(f, s.topology);
  EXPECT_GT(st.alignment_vertices, 0);
  EXPECT_LT(st.alignment_mean_deg, 10.0);
  std::cout << "spot: " << st.singularities << " singularities, alignment mean " << st.alignment_mean_deg
            << " deg, p95 " << st.alignment_p95_deg << " deg over " << st.alignment_vertices << " vertices\n";
}

TEST(CrossField, ThreeHolesIndexSumIsMinusFour) {
  const Surface s = load("three_holes.off");
  ASSERT_EQ(s.topology.euler_characteristic(), -4);
  const CrossField f = compute_cross_field(s.mesh, s.topology);
  EXPECT_EQ(f.index_sum(), -16);
}

TEST(CrossField, HyparFollowsTheDiagonalsNearTheCentre) {
  const TriMesh m = hypar(40);
  const Topology t = build_topology(m);
  const CrossField f = compute_cross_field(m, t);
  int n = 0;
  double sum = 0, worst = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V.row(v).head<2>().norm() > 0.3) continue;
    const double d = cross_deviation_deg(f, v, Vec3(1, 1, 0));
    sum += d;
    worst = std::max(worst, d);
    ++n;
  }
  ASSERT_GT(n, 20);
  EXPECT_LT(sum / n, 1.0);
  EXPECT_LT(worst, 2.0);
  EXPECT_TRUE(f.singularities.empty());
}

TEST(CrossField, MatchingsMapDirectionsAcrossEdges) {
  // After transport, direction k at edges(e,0) is the closest of the four
  // directions at edges(e,1) to direction (k + matching) mod 4, checked in 3D
  // on a smooth field (the ellipsoid).
  const TriMesh m = ellipsoid(3);
  const Topology t = build_topology(m);
  const CrossField f = compute_cross_field(m, t);
  int agree = 0;
  for (int e = 0; e < t.num_edges(); ++e) {
    const int i = t.edges(e, 0), j = t.edges(e, 1);
    ASSERT_GE(f.matching[e], 0);
    ASSERT_LT(f.matching[e], 4);
    // Rotate direction 0 at i into the tangent plane of j (the smallest rotation n_i -> n_j).
    const Vec3 ni = f.normal.row(i).transpose(), nj = f.normal.row(j).transpose();
    const Vec3 d = Eigen::Quaterniond::FromTwoVectors(ni, nj) * f.direction(i, 0);
    int best = 0;
    for (int k = 1; k < 4; ++k)
      if (d.dot(f.direction(j, k)) > d.dot(f.direction(j, best))) best = k;
    agree += best == f.matching[e];
  }
  EXPECT_GT(agree, 0.99 * t.num_edges());
}

TEST(CrossField, RigidMotionScaleAndReindexingMoveTheFieldAlong) {
  const TriMesh m = ellipsoid(3);
  const Topology t = build_topology(m);
  const CrossField f = compute_cross_field(m, t);
  ASSERT_FALSE(f.singularities.empty());

  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const double scale = 37.0;
  const Vec3 shift(5, -2, 11);
  std::mt19937 rng(11);
  std::vector<int> vperm(m.num_vertices()), fperm(m.num_faces());  // new index -> old index
  std::iota(vperm.begin(), vperm.end(), 0);
  std::iota(fperm.begin(), fperm.end(), 0);
  std::shuffle(vperm.begin(), vperm.end(), rng);
  std::shuffle(fperm.begin(), fperm.end(), rng);
  std::vector<int> vinv(m.num_vertices());
  for (int k = 0; k < m.num_vertices(); ++k) vinv[vperm[k]] = k;
  TriMesh m2;
  m2.V.resize(m.num_vertices(), 3);
  m2.F.resize(m.num_faces(), 3);
  for (int k = 0; k < m.num_vertices(); ++k) m2.V.row(k) = (scale * R * m.vertex(vperm[k]) + shift).transpose();
  for (int k = 0; k < m.num_faces(); ++k)
    for (int c = 0; c < 3; ++c) m2.F(k, c) = vinv[m.F(fperm[k], (c + k) % 3)];  // also rotate the corners
  const Topology t2 = build_topology(m2);
  const CrossField f2 = compute_cross_field(m2, t2);

  // Curvature scales with 1 / scale.
  for (int k = 0; k < m.num_vertices(); ++k) EXPECT_NEAR(f2.curvature.k1[k] * scale, f.curvature.k1[vperm[k]], 1e-6);
  // The field turns with the mesh.
  std::vector<double> dev;
  for (int k = 0; k < m.num_vertices(); ++k) dev.push_back(cross_deviation_deg(f2, k, R * f.direction(vperm[k], 0)));
  std::sort(dev.begin(), dev.end());
  EXPECT_LT(dev[dev.size() / 2], 1e-4);
  EXPECT_LT(dev[dev.size() * 99 / 100], 1e-2);
  // Same singularities, same places.
  ASSERT_EQ(f2.singularities.size(), f.singularities.size());
  EXPECT_EQ(f2.index_sum(), f.index_sum());
  for (const auto& s : f.singularities) {
    const Vec3 p = scale * R * s.position + shift;
    double best = 1e300;
    int index = 0;
    for (const auto& s2 : f2.singularities)
      if ((s2.position - p).norm() < best) {
        best = (s2.position - p).norm();
        index = s2.index;
      }
    EXPECT_LT(best, 1e-9 * scale);
    EXPECT_EQ(index, s.index);
  }
}

TEST(CrossField, ComponentsWithoutCurvatureFallBackOnTheirOwn) {
  const TriMesh cyl = make_cylinder(32, 12, 1.0, 2.0);
  const TriMesh disk = make_disk(6);
  const TriMesh m = disjoint_union(cyl, disk, Vec3(5, 0, 0));
  const Topology t = build_topology(m);
  ASSERT_EQ(t.num_components, 2);
  const CrossField f = compute_cross_field(m, t);
  EXPECT_EQ(f.fallback_components, 1);
  EXPECT_TRUE(f.singularities.empty());
  for (int v = 0; v < cyl.num_vertices(); ++v) EXPECT_LT(cross_deviation_deg(f, v, Vec3::UnitZ()), 2.0);
  EXPECT_LT(field_stats(f, t).jump_max_deg, 5.0);
}

TEST(CrossField, AlignmentStrengthTradesAlignmentForSmoothness) {
  const Surface s = load("spot.ply");
  double previous_alignment = -1, previous_jump = 1e9;
  for (double a : {0.1, 1.0, 10.0}) {
    const CrossField f = compute_cross_field(s.mesh, s.topology, {.alignment = a, .curvature = {}});
    const FieldStats st = field_stats(f, s.topology);
    EXPECT_EQ(st.index_sum, 8);
    if (previous_alignment >= 0) {
      EXPECT_LT(st.alignment_mean_deg, previous_alignment) << "alignment " << a;
      EXPECT_GT(st.jump_mean_deg, previous_jump) << "alignment " << a;
    }
    previous_alignment = st.alignment_mean_deg;
    previous_jump = st.jump_mean_deg;
  }
  const CrossField smooth = compute_cross_field(s.mesh, s.topology, {.alignment = 0, .curvature = {}});
  EXPECT_EQ(smooth.fallback_components, 1);
  EXPECT_EQ(smooth.index_sum(), 8);
}

TEST(CrossField, RejectsBadInput) {
  const TriMesh m = make_grid(3, 3);
  const Topology t = build_topology(m);
  EXPECT_THROW(compute_cross_field(m, build_topology(make_grid(4, 3))), InvalidInputError);
  EXPECT_THROW(compute_cross_field(m, t, {.alignment = -1, .curvature = {}}), InvalidInputError);
  EXPECT_THROW(compute_cross_field(m, t, {.alignment = std::nan(""), .curvature = {}}), InvalidInputError);
}
