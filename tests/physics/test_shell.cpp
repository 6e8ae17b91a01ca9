// The shell relaxation (physics/shell.hpp): projective dynamics on stretch
// against flat rest triangles + linear thin-shell bending + tether.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <utility>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/physics/smoothness.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/physics/shell.hpp"

namespace velum {
namespace {

using Mat32 = Eigen::Matrix<double, 3, 2>;

std::vector<int> boundary_of(const TriMesh& m) {
  const Topology t = build_topology(m);
  std::vector<int> b;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (t.boundary_vertex[v]) b.push_back(v);
  return b;
}

// A half cylinder (radius 1, length 2) as a grid: x = sin(a), z = cos(a).
TriMesh half_cylinder(int nx, int ny) {
  TriMesh m = make_grid(nx, ny, std::numbers::pi, 2.0);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double a = m.V(v, 0) - std::numbers::pi / 2, y = m.V(v, 1);
    m.V.row(v) << std::sin(a), y, std::cos(a);
  }
  return m;
}

// Its flat pattern: the faceted half cylinder unrolled exactly (each column
// of faces is a flat strip one chord wide).
Eigen::MatrixXd unrolled_rest(int nx, int ny) {
  const double chord = 2 * std::sin(std::numbers::pi / nx / 2);
  const TriMesh flat = make_grid(nx, ny, nx * chord, 2.0);
  return isometric_rest(flat.V, flat.F);
}

// The half cylinder's shell: its unrolled rest, the boundary pinned, the
// bending measured from the cylinder itself.
ShellModel cylinder_shell(const TriMesh& m, int nx, int ny) {
  ShellModel sm;
  sm.F = m.F;
  sm.rest = unrolled_rest(nx, ny);
  sm.fixed = boundary_of(m);
  sm.bending = bending_operator(m.V, m.F);
  sm.bending_reference = m.V;
  return sm;
}

TEST(Shell, GradientProjection) {
  // A rotated, stretched gradient goes back to the rotation; tension-only
  // keeps the compressed direction as it is and brings the stretched one to 1.
  const double c = std::cos(0.3), s = std::sin(0.3);
  Mat32 R;
  R << c, -s, s, c, 0, 0;
  const Eigen::Matrix2d S = (Eigen::Matrix2d() << 1.2, 0, 0, 0.9).finished();
  const Mat32 G = R * S;
  EXPECT_LT((project_gradient(G, MembraneLaw::Isometric) - R).norm(), 1e-12);
  const Eigen::Matrix2d St = (Eigen::Matrix2d() << 1.0, 0, 0, 0.9).finished();
  EXPECT_LT((project_gradient(G, MembraneLaw::TensionOnly) - R * St).norm(), 1e-12);
  // A gradient within the rest shape in every direction is left alone.
  const Mat32 slack = R * 0.8;
  EXPECT_LT((project_gradient(slack, MembraneLaw::TensionOnly) - slack).norm(), 1e-12);
}

// The closed form against the singular value decomposition, G = U S V^T,
// P = U t(S) V^T, on random gradients: stretched, compressed, mixed, nearly
// isotropic (s0 ~ s1) and nearly collapsed (s0 << s1).
TEST(Shell, GradientProjectionMatchesTheSvd) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), scale(0.3, 1.7);
  int cases = 0;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Matrix3d Q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const double a = 0.7 * u(rng);
    const Eigen::Matrix2d V = (Eigen::Matrix2d() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a)).finished();
    double s1 = scale(rng), s0 = scale(rng);
    if (k % 4 == 1) s0 = s1 * (1 + 1e-9 * u(rng));    // nearly isotropic
    if (k % 4 == 2) s0 = s1 * 1e-6 * (1.5 + u(rng));  // nearly a segment
    if (k % 4 == 3) std::tie(s0, s1) = std::pair{1 - 1e-7 * std::abs(u(rng)), 1 + 1e-7 * std::abs(u(rng))};
    const Mat32 U = Q.leftCols<2>();
    const Mat32 G = U * Eigen::Vector2d(s1, s0).asDiagonal() * V.transpose();
    for (const MembraneLaw law : {MembraneLaw::Isometric, MembraneLaw::TensionOnly}) {
      // (dynamic size: Eigen's thin U and V need a dynamic column count)
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(G), Eigen::ComputeThinU | Eigen::ComputeThinV);
      Eigen::Vector2d t = svd.singularValues();
      t = law == MembraneLaw::TensionOnly ? Eigen::Vector2d(t.cwiseMin(1.0)) : Eigen::Vector2d::Ones();
      const Mat32 expected = svd.matrixU() * t.asDiagonal() * svd.matrixV().transpose();
      ASSERT_LT((project_gradient(G, law) - expected).norm(), 1e-8)
          << "case " << k << ", singular values " << s1 << " " << s0;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 8000);
}

// Patch test: rest shapes equal to the 3D triangles, boundary pinned: the
// energy is zero and nothing moves.
TEST(Shell, PatchTestRestShapeStaysPut) {
  const TriMesh m = make_grid(8, 8);
  ShellModel sm;
  sm.F = m.F;
  sm.rest = isometric_rest(m.V, m.F);
  sm.fixed = boundary_of(m);
  sm.bending = bending_operator(m.V, m.F);
  sm.bending_reference = m.V;
  ShellOptions o;
  o.bending_weight = 1e-4;
  const ShellResult r = solve_shell(sm, m.V, o);
  EXPECT_LT((r.X - m.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(r.stretch_energy, 1e-20);
  EXPECT_LT(r.bending_energy, 1e-15);
  EXPECT_TRUE(r.converged);
}

// A developable cylinder patch whose rest shape is its own unrolled pattern
// and whose bending reference is itself is the energy minimum: started from
// a disturbed (smoothly bulged) shape with its boundary pinned it comes back
// to the cylinder, with zero stretch, and stays smooth.
TEST(Shell, DevelopableCylinderReturnsToZeroStretch) {
  const int nx = 16, ny = 10;
  const TriMesh m = half_cylinder(nx, ny);
  const ShellModel sm = cylinder_shell(m, nx, ny);
  Eigen::MatrixX3d X0 = m.V;
  for (int v = 0; v < m.num_vertices(); ++v) {
    // A radial bulge, zero on the boundary (a in [-pi, 0], y in [-1, 1]).
    const double a = std::atan2(m.V(v, 0), m.V(v, 2)), y = m.V(v, 1);
    const double s = 1 + 0.03 * std::sin(-a) * std::cos(std::numbers::pi * y / 2);
    X0(v, 0) *= s;
    X0(v, 2) *= s;
  }
  ShellOptions o;
  o.bending_weight = std::pow(0.05, 2);
  o.max_iterations = 2000;
  o.tolerance = 1e-10;
  const ShellResult r = solve_shell(sm, X0, o);
  EXPECT_LT((r.X - m.V).rowwise().norm().maxCoeff(), 1e-4);
  EXPECT_LT(r.stretch_energy, 1e-8);
  const Topology t = build_topology(m);
  EXPECT_TRUE(measure_smoothness(r.X, m.V, m.F, t).surface.smooth);
}

// A kept factorization (the rounds of a developability loop): the second
// call, with other rest shapes but the same pattern, reuses the ordering and
// gives the same positions as a fresh factorization, bit for bit; a call
// with other fixed vertices (another pattern) analyses again.
TEST(Shell, KeptFactorizationGivesTheSameRelaxation) {
  const int nx = 16, ny = 10;
  const TriMesh m = half_cylinder(nx, ny);
  const ShellModel sm = cylinder_shell(m, nx, ny);
  ShellOptions o;
  o.bending_weight = std::pow(0.05, 2);
  o.max_iterations = 50;
  SpdSolver kept(o.backend);
  for (const double scale : {1.02, 0.99, 1.01}) {
    ShellModel s = sm;
    s.rest *= scale;
    if (scale == 1.01) s.fixed.resize(s.fixed.size() / 2);  // another pattern
    const ShellResult fresh = solve_shell(s, m.V, o);
    const ShellResult again = solve_shell(s, m.V, o, &kept);
    ASSERT_EQ(fresh.iterations, again.iterations) << scale;
    EXPECT_EQ((fresh.X - again.X).cwiseAbs().maxCoeff(), 0.0) << scale;
    EXPECT_GT((fresh.X - m.V).cwiseAbs().maxCoeff(), 1e-4) << scale;  // it moved
  }
}

// Rest triangles 2% too large in both directions, boundary pinned: the
// isometric law pushes the surface out of its plane (it buckles to find the
// room), the tension-only law leaves it flat and slack, and the bending term
// keeps a buckled surface smooth instead of folded.
TEST(Shell, CompressionBucklesUnlessTensionOnly) {
  const TriMesh m = make_grid(12, 12);
  ShellModel sm;
  sm.F = m.F;
  sm.rest = 1.02 * isometric_rest(m.V, m.F);
  sm.fixed = boundary_of(m);
  Eigen::MatrixX3d X0 = m.V;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (int v = 0; v < m.num_vertices(); ++v) X0(v, 2) += u(rng);
  for (int v : sm.fixed) X0(v, 2) = 0;
  ShellOptions o;
  o.max_iterations = 300;
  o.law = MembraneLaw::TensionOnly;
  const ShellResult slack = solve_shell(sm, X0, o);
  EXPECT_LT(slack.stretch_energy, 1e-12);
  EXPECT_LT(slack.X.col(2).cwiseAbs().maxCoeff(), 2e-3);  // never pushed out of plane
  o.law = MembraneLaw::Isometric;
  const ShellResult buckled = solve_shell(sm, X0, o);
  EXPECT_GT(buckled.X.col(2).cwiseAbs().maxCoeff(), 0.02);
  // With bending measured from the flat sheet the buckle is one smooth bulge.
  sm.bending = bending_operator(m.V, m.F);
  sm.bending_reference = m.V;
  o.bending_weight = std::pow(0.02, 2);
  const ShellResult smooth = solve_shell(sm, X0, o);
  const Topology t = build_topology(m);
  const SmoothnessResult s = measure_smoothness(smooth.X, m.V, m.F, t);
  EXPECT_EQ(s.surface.creased, 0);
  EXPECT_LT(s.surface.max_deg, 20.0);
}

// The tether holds by construction: no free vertex ends farther than r from
// its centre, and the fixed vertices do not move.
TEST(Shell, TetherIsAHardBound) {
  const TriMesh m = make_grid(10, 10);
  ShellModel sm;
  sm.F = m.F;
  sm.rest = 1.1 * isometric_rest(m.V, m.F);
  sm.fixed = boundary_of(m);
  sm.tether_centres = m.V;
  sm.tether_radius = 0.01;
  Eigen::MatrixX3d X0 = m.V;
  for (int v = 0; v < m.num_vertices(); ++v) X0(v, 2) += 1e-3 * std::sin(7.0 * v);
  for (int v : sm.fixed) X0(v, 2) = 0;
  ShellOptions o;
  o.max_iterations = 100;
  const ShellResult r = solve_shell(sm, X0, o);
  EXPECT_LE((r.X - m.V).rowwise().norm().maxCoeff(), 0.01 * (1 + 1e-12));
  EXPECT_GT(r.tethered, 0);
  for (int v : sm.fixed) EXPECT_EQ(r.X.row(v), X0.row(v));
}

TEST(Shell, BadInputIsRefused) {
  const TriMesh m = make_grid(3, 3);
  ShellModel sm;
  sm.F = m.F;
  sm.rest = Eigen::MatrixXd::Zero(2, 6);
  EXPECT_THROW(solve_shell(sm, m.V), InvalidInputError);
  sm.rest = isometric_rest(m.V, m.F);
  sm.fixed = {m.num_vertices()};
  EXPECT_THROW(solve_shell(sm, m.V), InvalidInputError);
  sm.fixed = {};
  sm.tether_centres = Eigen::MatrixX3d::Zero(2, 3);
  sm.tether_radius = 0.1;
  EXPECT_THROW(solve_shell(sm, m.V), InvalidInputError);
  Eigen::MatrixX3i bad = m.F;
  bad(0, 0) = 99;
  EXPECT_THROW(bending_operator(m.V, bad), InvalidInputError);
}

// The bending operator annihilates affine motions of a flat sheet
// (L x = 0 for linear x at interior vertices) and is symmetric positive
// semi-definite.
TEST(Shell, BendingOperatorOfAFlatSheet) {
  const TriMesh m = make_grid(6, 5);
  const Eigen::SparseMatrix<double> W = bending_operator(m.V, m.F);
  const Eigen::SparseMatrix<double> D = W - Eigen::SparseMatrix<double>(W.transpose());
  EXPECT_LT(D.norm(), 1e-9 * W.norm());
  Eigen::VectorXd ones = Eigen::VectorXd::Ones(m.num_vertices());
  EXPECT_LT((W * ones).norm(), 1e-9);
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd x(m.num_vertices());
    for (int i = 0; i < x.size(); ++i) x(i) = g(rng);
    EXPECT_GE(x.dot(W * x), -1e-9);
  }
}

}  // namespace
}  // namespace velum
