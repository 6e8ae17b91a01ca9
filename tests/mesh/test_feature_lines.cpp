// Feature lines (mesh/feature_lines.hpp): crease edges chained into lines,
// ridges told from valleys, lines crossing at a junction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/feature_lines.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

// A 2 x 1 grid folded along x = 0: z = slope |x| + arch (y^2 - 1/4) (the
// fold line bends by `arch`). slope 1 folds the two halves at 90 degrees.
TriMesh folded(double slope, double arch, int n = 8) {
  TriMesh m = make_grid(2 * n, n, 2.0, 1.0);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.V(v, 0), y = m.V(v, 1);
    m.V(v, 2) = slope * std::abs(x) + arch * (y * y - 0.25);
  }
  return m;
}

}  // namespace

TEST(FeatureLines, AFoldIsOneValleyFromBoundaryToBoundary) {
  const TriMesh m = folded(1.0, 0.0);
  const Topology t = build_topology(m);
  const std::vector<FeatureLine> lines = feature_lines(m, t);
  ASSERT_EQ(lines.size(), 1u);
  const FeatureLine& f = lines[0];
  EXPECT_EQ(f.kind, FeatureKind::Valley);
  EXPECT_TRUE(f.boundary_to_boundary);
  EXPECT_FALSE(f.closed);
  EXPECT_EQ(f.vertices.size(), 9u);  // the grid's column at x = 0
  EXPECT_EQ(f.edges.size(), 8u);
  EXPECT_NEAR(f.length, 1.0, 1e-9);
  EXPECT_NEAR(f.mean_angle_deg, 90.0, 1e-6);
  for (int v : f.vertices) EXPECT_NEAR(m.V(v, 0), 0.0, 1e-12);
  // Consecutive vertices are joined by the listed edges.
  for (size_t i = 0; i < f.edges.size(); ++i) EXPECT_EQ(t.find_edge(f.vertices[i], f.vertices[i + 1]), f.edges[i]);
}

TEST(FeatureLines, RidgesAreToldFromValleysAndGentleBendsAreNone) {
  TriMesh m = folded(-0.6, 0.0);  // falls on both sides: a ridge of about 62 degrees
  Topology t = build_topology(m);
  std::vector<FeatureLine> lines = feature_lines(m, t);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].kind, FeatureKind::Ridge);
  EXPECT_NEAR(lines[0].mean_angle_deg, 2 * std::atan(0.6) * 180 / std::numbers::pi, 1e-6);
  // The same fold under the threshold is no feature.
  FeatureLineOptions o;
  o.min_angle_deg = 65;
  EXPECT_TRUE(feature_lines(m, t, o).empty());
  // A flat sheet and a smooth bend have none.
  const TriMesh flat = make_grid(12, 6, 2.0, 1.0);
  EXPECT_TRUE(feature_lines(flat, build_topology(flat)).empty());
  m = make_grid(24, 8, 2.0, 1.0);
  for (int v = 0; v < m.num_vertices(); ++v) m.V(v, 2) = 0.3 * std::cos(3.0 * m.V(v, 0));
  t = build_topology(m);
  EXPECT_TRUE(feature_lines(m, t).empty());
  for (double a : dihedral_angles(m, t)) EXPECT_LT(a, 25.0);
}

TEST(FeatureLines, ShortLinesAreDropped) {
  const TriMesh m = folded(1.0, 0.0);
  const Topology t = build_topology(m);
  FeatureLineOptions o;
  o.min_length = 0.5;  // the fold is 1 long, the diagonal sqrt(4 + 1 + 1) ~ 2.45
  EXPECT_TRUE(feature_lines(m, t, o).empty());
}

// Xochimilco (Candela's groined vault): eight valleys from the centre to the
// supports, which the junction rule pairs into four straight lines through
// the centre, each from boundary to boundary.
TEST(FeatureLines, XochimilcoHasFourValleysCrossingAtTheCentre) {
  const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/xochimilco.ply");
  const std::vector<FeatureLine> lines = feature_lines(s.mesh, s.topology);
  ASSERT_EQ(lines.size(), 4u);
  std::set<int> common(lines[0].vertices.begin(), lines[0].vertices.end());
  for (const FeatureLine& f : lines) {
    EXPECT_EQ(f.kind, FeatureKind::Valley);
    EXPECT_TRUE(f.boundary_to_boundary);
    EXPECT_GT(f.mean_angle_deg, 60.0);
    EXPECT_NEAR(f.length, lines[0].length, 1e-3 * lines[0].length);  // the shell is 8-fold symmetric
    std::set<int> here(f.vertices.begin(), f.vertices.end()), both;
    for (int v : common)
      if (here.count(v)) both.insert(v);
    common = both;
  }
  EXPECT_EQ(common.size(), 1u);  // the centre
}

// Aquadom's valleys end inside the surface; crease_seams carries the ends on
// to the boundary (straight on, edge by edge) so they can be seams, and gives
// up when that would add more than extend_length.
TEST(FeatureLines, CreasesEndingInsideAreCarriedOnToTheBoundary) {
  const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/aquadom.ply");
  const Topology& t = s.topology;
  for (const FeatureLine& f : feature_lines(s.mesh, t)) EXPECT_FALSE(f.boundary_to_boundary);
  const std::vector<FeatureLine> seams = crease_seams(s.mesh, t);
  ASSERT_GE(seams.size(), 1u);
  for (const FeatureLine& f : seams) {
    EXPECT_TRUE(f.boundary_to_boundary);
    EXPECT_TRUE(t.boundary_vertex[f.vertices.front()] && t.boundary_vertex[f.vertices.back()]);
    EXPECT_GT(f.extension, 0.0);
    EXPECT_LE(f.extension, 0.5 * bbox_diagonal(s.mesh.V));
    std::set<int> distinct(f.vertices.begin(), f.vertices.end());
    EXPECT_EQ(distinct.size(), f.vertices.size());
    ASSERT_EQ(f.edges.size() + 1, f.vertices.size());
    double length = 0;
    for (size_t i = 0; i < f.edges.size(); ++i) {
      EXPECT_EQ(t.find_edge(f.vertices[i], f.vertices[i + 1]), f.edges[i]);
      length += (s.mesh.vertex(f.vertices[i]) - s.mesh.vertex(f.vertices[i + 1])).norm();
    }
    EXPECT_NEAR(length, f.length, 1e-9 * length);
  }
  FeatureLineOptions o;
  o.extend_length = 0.01;
  EXPECT_TRUE(crease_seams(s.mesh, t, o).empty());
}
