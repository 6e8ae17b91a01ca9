// DistanceQuery and the sampled two-sided distance: analytic cases (flat grids
// shifted by known amounts, an icosphere), segment and ray tests, batch /
// thread determinism, errors, and a real mesh.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

/// Barycentric coordinates of p projected on the plane of face f.
Eigen::Vector3d barycentric(const TriMesh& m, int f, const Vec3& p) {
  const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
  const Vec3 n = (b - a).cross(c - a);
  const double area2 = n.squaredNorm();
  const double u = (c - b).cross(p - b).dot(n) / area2;
  const double v = (a - c).cross(p - c).dot(n) / area2;
  return {u, v, 1 - u - v};
}

double plane_distance(const TriMesh& m, int f, const Vec3& p) {
  const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
  return std::abs((b - a).cross(c - a).normalized().dot(p - a));
}

/// Smallest distance from the origin to a face plane: every point of the
/// icosphere mesh has |x| in [inner, 1].
double inner_radius(const TriMesh& m) {
  double r = 1;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    r = std::min(r, std::abs((b - a).cross(c - a).normalized().dot(a)));
  }
  return r;
}

}  // namespace

TEST(DistanceQuery, ClosestPointOnSphereLiesOnTheReportedFaceAndIsMinimal) {
  const TriMesh s = make_sphere(3);
  ASSERT_GT(s.num_faces(), 1000);
  const double inner = inner_radius(s);
  ASSERT_GT(inner, 0.98);
  const DistanceQuery q(s);
  EXPECT_EQ(q.num_faces(), s.num_faces());
  // Dense reference samples of the surface: no closest point may be farther
  // than the nearest reference sample.
  DistanceOptions dense;
  dense.target_samples = 200000;
  const SurfaceSamples ref = sample_surface(s, dense);
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 40; ++i) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    const double radius = i % 2 ? 2.0 : 0.3;  // outside and inside
    const Vec3 p = radius * dir;
    const ClosestPoint c = q.closest_point(p);
    ASSERT_GE(c.face, 0);
    ASSERT_LT(c.face, s.num_faces());
    const Eigen::Vector3d bc = barycentric(s, c.face, c.point);
    EXPECT_GT(bc.minCoeff(), -1e-9) << "closest point outside its face";
    EXPECT_LT(plane_distance(s, c.face, c.point), 1e-12);
    EXPECT_NEAR(c.distance, (c.point - p).norm(), 1e-14);
    EXPECT_NEAR(q.distance(p), c.distance, 1e-15);
    // Radial bounds: the mesh lies between the inner radius and 1.
    if (radius > 1) {
      EXPECT_GE(c.distance, radius - 1 - 1e-12);
      EXPECT_LE(c.distance, radius - inner + 1e-12);
    } else {
      EXPECT_GE(c.distance, inner - radius - 1e-12);
      EXPECT_LE(c.distance, 1 - radius + 1e-12);
    }
    const double nearest_ref = (ref.points.rowwise() - p.transpose()).rowwise().norm().minCoeff();
    EXPECT_LE(c.distance, nearest_ref + 1e-12);
  }
}

TEST(DistanceQuery, BatchMatchesSingleAndDoesNotDependOnThreads) {
  const TriMesh s = make_sphere(3);
  const DistanceQuery q(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  Eigen::MatrixX3d P(20000, 3);
  for (int i = 0; i < P.rows(); ++i) P.row(i) << u(rng), u(rng), u(rng);
  const Eigen::VectorXd d1 = q.distances(P, 1);
  const Eigen::VectorXd d4 = q.distances(P, 4);
  EXPECT_EQ((d1 - d4).cwiseAbs().maxCoeff(), 0.0);
  for (int i = 0; i < P.rows(); i += 997) EXPECT_EQ(d1(i), q.distance(P.row(i).transpose()));
  Eigen::MatrixX3d C;
  Eigen::VectorXi F;
  q.closest_points(P, C, F, 3);
  EXPECT_NEAR(((C - P).rowwise().norm() - d1).cwiseAbs().maxCoeff(), 0.0, 1e-14);
  EXPECT_GE(F.minCoeff(), 0);
  EXPECT_LT(F.maxCoeff(), s.num_faces());
}

TEST(DistanceQuery, SegmentIntersections) {
  const TriMesh s = make_sphere(2);
  const DistanceQuery q(s);
  EXPECT_TRUE(q.segment_intersects(Vec3(0, 0, 0), Vec3(2, 0.1, 0.2)));     // from inside out
  EXPECT_FALSE(q.segment_intersects(Vec3(0, 0, 0), Vec3(0.5, 0.1, 0.2)));  // inside only
  EXPECT_FALSE(q.segment_intersects(Vec3(2, 0, 0), Vec3(3, 1, 0)));        // outside only
  EXPECT_FALSE(q.segment_intersects(Vec3(-2, 1.5, 0), Vec3(2, 1.5, 0)));   // passes beside
  EXPECT_TRUE(q.segment_intersects(Vec3(-2, 0.3, 0.1), Vec3(2, 0.3, 0.1))); // goes through
  EXPECT_EQ(q.segment_intersection_count(Vec3(-2, 0.3, 0.11), Vec3(2, 0.31, 0.1)), 2);
  EXPECT_EQ(q.segment_intersection_count(Vec3(2, 0, 0), Vec3(3, 1, 0)), 0);

  // Flat grid z = 0 on [-0.5, 0.5]^2.
  const TriMesh g = make_grid(8, 8);
  const DistanceQuery qg(g);
  EXPECT_TRUE(qg.segment_intersects(Vec3(0.1, 0.2, -1), Vec3(0.13, 0.21, 1)));
  EXPECT_FALSE(qg.segment_intersects(Vec3(0.6, 0.2, -1), Vec3(0.6, 0.2, 1)));    // beside the grid
  EXPECT_FALSE(qg.segment_intersects(Vec3(-1, 0, 1e-3), Vec3(1, 0, 1e-3)));      // parallel, above
  EXPECT_FALSE(qg.segment_intersects(Vec3(0.1, 0.1, 0.2), Vec3(0.1, 0.1, 1e-9)));  // stops short
  // An endpoint on the surface counts (a rope leaving an anchor must be trimmed).
  EXPECT_TRUE(qg.segment_intersects(Vec3(0.1, 0.1, 0), Vec3(0.3, 0.1, 1)));
  EXPECT_TRUE(qg.segment_intersects(Vec3(0.1, 0.1, 0), Vec3(0.1, 0.1, 0)));  // a point on it
  EXPECT_FALSE(qg.segment_intersects(Vec3(0.1, 0.1, 0.5), Vec3(0.1, 0.1, 0.5)));
}

TEST(DistanceQuery, FirstRayHit) {
  const TriMesh s = make_sphere(3);
  const double inner = inner_radius(s);
  const DistanceQuery q(s);
  // From the centre: hits the sphere at t in [inner, 1].
  auto h = q.first_ray_hit(Vec3::Zero(), Vec3(0.2, 0.3, 2.0));
  ASSERT_TRUE(h.has_value());
  EXPECT_GE(h->t, inner - 1e-12);
  EXPECT_LE(h->t, 1 + 1e-12);
  EXPECT_NEAR(h->point.norm(), h->t, 1e-12);
  EXPECT_GT(barycentric(s, h->face, h->point).minCoeff(), -1e-9);
  // From outside, pointing at it: the near side first (t ~ 2), not the far side (t ~ 4).
  h = q.first_ray_hit(Vec3(0.01, 0.02, 3), Vec3(0, 0, -5));
  ASSERT_TRUE(h.has_value());
  EXPECT_GT(h->t, 2 - 1e-12);
  EXPECT_LT(h->t, 3 - inner + 1e-12);
  EXPECT_GT(h->point.z(), 0.9);
  // t_min skips the first crossing.
  h = q.first_ray_hit(Vec3(0.01, 0.02, 3), Vec3(0, 0, -1), 3.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_GT(h->t, 3 + inner - 1e-12);
  EXPECT_LT(h->point.z(), -0.9);
  // Pointing away, or starting beyond the exit.
  EXPECT_FALSE(q.first_ray_hit(Vec3(0, 0, 3), Vec3(0, 0, 1)).has_value());
  EXPECT_FALSE(q.first_ray_hit(Vec3::Zero(), Vec3(1, 0, 0), 1.5).has_value());
  EXPECT_THROW(q.first_ray_hit(Vec3::Zero(), Vec3::Zero()), InvalidInputError);
}

TEST(DistanceQuery, BadInputThrows) {
  EXPECT_THROW(DistanceQuery(TriMesh{}), InvalidInputError);
  TriMesh m = make_grid(2, 2);
  m.F(1, 2) = 99;
  EXPECT_THROW(DistanceQuery{m}, InvalidInputError);
  m = make_grid(2, 2);
  m.V(3, 1) = std::nan("");
  EXPECT_THROW(DistanceQuery{m}, InvalidInputError);
  // All faces degenerate (collinear).
  TriMesh line;
  line.V.resize(3, 3);
  line.V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  line.F.resize(1, 3);
  line.F << 0, 1, 2;
  EXPECT_THROW(DistanceQuery{line}, InvalidInputError);
  const DistanceQuery q(make_grid(2, 2));
  EXPECT_THROW(q.distance(Vec3(0, std::nan(""), 0)), InvalidInputError);
}

TEST(Sampling, WeightsSumToTheAreaAndSamplesLieOnFaces) {
  const TriMesh m = make_example("canopy");
  DistanceOptions o;
  o.target_samples = 30000;
  const SurfaceSamples s = sample_surface(m, o);
  EXPECT_NEAR(s.weights.sum(), face_areas(m).sum(), 1e-9 * face_areas(m).sum());
  EXPECT_GE(s.points.rows(), m.num_vertices() + m.num_faces());
  // sum ceil(sqrt(x_f))^2 <= sum (x_f + 2 sqrt(x_f) + 1) <= N + 2 sqrt(N F) + F.
  EXPECT_LE(s.points.rows(), m.num_vertices() + 30000 + 2 * std::sqrt(30000.0 * m.num_faces()) + m.num_faces());
  const DistanceQuery q(m);
  EXPECT_LT(q.distances(s.points).maxCoeff(), 1e-12);
  // Deterministic.
  const SurfaceSamples s2 = sample_surface(m, o);
  EXPECT_EQ((s.points - s2.points).cwiseAbs().maxCoeff(), 0.0);
}

TEST(TwoSidedDistance, MeshWithItselfIsZero) {
  for (const TriMesh& m : {make_sphere(3), make_example("hypar"), make_example("dome")}) {
    const HausdorffResult h = two_sided_distance(m, m);
    EXPECT_LT(h.hausdorff, 1e-12);
    EXPECT_LT(h.a_to_b.mean, 1e-12);
    EXPECT_LT(h.b_to_a.mean, 1e-12);
    EXPECT_GT(h.a_to_b.samples, m.num_vertices());
  }
}

TEST(TwoSidedDistance, GridTranslatedAlongItsNormal) {
  const TriMesh a = make_grid(10, 10, 2.0, 1.0);
  for (double d : {1e-3, 0.05, 0.4}) {
    const TriMesh b = map_vertices(a, [d](const Vec3& p) { return Vec3(p + Vec3(0, 0, d)); });
    const HausdorffResult h = two_sided_distance(a, b);
    EXPECT_NEAR(h.a_to_b.mean, d, 1e-12 + 1e-9 * d);
    EXPECT_NEAR(h.a_to_b.max, d, 1e-12 + 1e-9 * d);
    EXPECT_NEAR(h.b_to_a.mean, d, 1e-12 + 1e-9 * d);
    EXPECT_NEAR(h.b_to_a.max, d, 1e-12 + 1e-9 * d);
    EXPECT_NEAR(h.hausdorff, d, 1e-12 + 1e-9 * d);
  }
}

TEST(TwoSidedDistance, GridShiftedSidewaysHasTheAnalyticAreaWeightedMean) {
  // A = [-0.5,0.5]^2, B = A shifted by s along x. Points of A with
  // x < s - 0.5 lie beside B at distance (s - 0.5) - x in (0, s]; the rest is
  // on B. Over the unit area: mean = integral_0^s t dt = s^2 / 2, max = s.
  const TriMesh a = make_grid(20, 20);
  const double s = 0.2;
  const TriMesh b = map_vertices(a, [s](const Vec3& p) { return Vec3(p + Vec3(s, 0, 0)); });
  DistanceOptions o;
  o.target_samples = 100000;
  const HausdorffResult h = two_sided_distance(a, b, o);
  EXPECT_NEAR(h.a_to_b.max, s, 1e-12);
  EXPECT_NEAR(h.b_to_a.max, s, 1e-12);
  EXPECT_NEAR(h.a_to_b.mean, s * s / 2, 0.01 * s * s / 2);
  EXPECT_NEAR(h.b_to_a.mean, s * s / 2, 0.01 * s * s / 2);
  // A fine grid gets more samples per unit area where its faces are: the mean
  // must not depend on the tessellation (area weighting).
  const TriMesh fine = make_grid(60, 20);
  const HausdorffResult hf = two_sided_distance(fine, b, o);
  EXPECT_NEAR(hf.a_to_b.mean, s * s / 2, 0.01 * s * s / 2);
}

TEST(TwoSidedDistance, SphereAgainstLargerSphere) {
  const TriMesh a = make_sphere(3);
  const TriMesh b = map_vertices(a, [](const Vec3& p) { return Vec3(1.1 * p); });
  const HausdorffResult h = two_sided_distance(a, b);
  // Corresponding points are 0.1 |p| apart radially; |p| in [inner, 1].
  const double inner = inner_radius(a);
  EXPECT_GT(h.a_to_b.mean, 0.1 * inner - 1e-3);
  EXPECT_LT(h.hausdorff, 0.1 + 1e-9);
  EXPECT_GT(h.hausdorff, 0.1 * inner - 1e-3);
}

TEST(TwoSidedDistance, RealMeshAgainstItsDisplacedCopy) {
  const Surface s = load_surface(data("tent.ply"));
  const double diag = bbox_diagonal(s.mesh.V);
  const Eigen::MatrixX3d N = vertex_normals(s.mesh);
  TriMesh moved = s.mesh;
  const double d = 1e-3 * diag;
  moved.V += d * N;
  const HausdorffResult h = two_sided_distance(s.mesh, moved);
  // Displacing vertices by d along their normals moves the surface by at most
  // d and, on this smooth roof, at least about d/2 almost everywhere.
  EXPECT_LT(h.hausdorff, d * (1 + 1e-9));
  EXPECT_GT(h.a_to_b.mean, 0.5 * d);
  EXPECT_GT(h.b_to_a.mean, 0.5 * d);
  const HausdorffResult self = two_sided_distance(s.mesh, s.mesh);
  EXPECT_LT(self.hausdorff, 1e-12 * diag);
}
