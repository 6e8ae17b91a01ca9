// Isotropic remeshing and the working-mesh choice: edge lengths, boundary and
// topology preservation on generated meshes, the sliver-ridden real meshes
// (aquadom, camelhead), distance to the input, determinism, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/remesh.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

/// Fraction of the edges of m with length in [lo, hi].
double fraction_in(const TriMesh& m, double lo, double hi) {
  const Topology t = build_topology(m);
  const Eigen::VectorXd len = edge_lengths(m, t);
  return double(((len.array() >= lo) && (len.array() <= hi)).count()) / len.size();
}

bool has_vertex_at(const TriMesh& m, const Vec3& p, double tol) {
  return ((m.V.rowwise() - p.transpose()).rowwise().norm().array() <= tol).any();
}

}  // namespace

TEST(Remesh, GridGetsTargetEdgesAndKeepsItsSquareBoundary) {
  const TriMesh g = make_grid(12, 12);  // edges 1/12 ~ 0.083 (and diagonals)
  RemeshOptions o;
  o.target_edge_length = 0.03;
  const RemeshResult r = remesh_isotropic(g, o);
  const TriMesh& m = r.mesh;
  EXPECT_EQ(r.faces_before, g.num_faces());
  EXPECT_EQ(r.faces_after, m.num_faces());
  // Area of the unit square / area of an equilateral triangle of side L.
  const double ideal_faces = 1.0 / (std::sqrt(3.0) / 4 * 0.03 * 0.03);
  EXPECT_GT(m.num_faces(), 0.7 * ideal_faces);
  EXPECT_LT(m.num_faces(), 1.4 * ideal_faces);
  EXPECT_GT(fraction_in(m, 0.5 * 0.03, 1.6 * 0.03), 0.97);
  EXPECT_NEAR(r.mean_edge_length_after, 0.03, 0.2 * 0.03);
  EXPECT_GT(r.min_angle_after_deg, 20.0);
  EXPECT_EQ(r.sliver_fraction_after, 0.0);

  const Topology t = build_topology(m);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.euler_characteristic(), 1);
  EXPECT_EQ(t.num_components, 1);
  // Flat, same area, boundary vertices on the square, corners kept.
  EXPECT_LT(m.V.col(2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(face_areas(m).sum(), 1.0, 1e-9);
  for (int v : t.boundary_loops[0]) {
    const double dx = 0.5 - std::abs(m.V(v, 0)), dy = 0.5 - std::abs(m.V(v, 1));
    EXPECT_LT(std::min(dx, dy), 1e-12) << "boundary vertex " << v << " left the square";
  }
  for (double x : {-0.5, 0.5})
    for (double y : {-0.5, 0.5}) EXPECT_TRUE(has_vertex_at(m, Vec3(x, y, 0), 1e-12)) << x << "," << y;
  // Orientation kept: normals still +z.
  EXPECT_GT(face_normals(m).col(2).minCoeff(), 0.99);
}

TEST(Remesh, CoarseningAFineGridAlsoWorks) {
  const TriMesh g = make_grid(60, 60);
  RemeshOptions o;
  o.target_edge_length = 0.08;
  const RemeshResult r = remesh_isotropic(g, o);
  EXPECT_LT(r.faces_after, r.faces_before / 5);
  EXPECT_GT(fraction_in(r.mesh, 0.5 * 0.08, 1.6 * 0.08), 0.95);
  const Topology t = build_topology(r.mesh);
  EXPECT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.euler_characteristic(), 1);
  EXPECT_NEAR(face_areas(r.mesh).sum(), 1.0, 1e-9);
}

TEST(Remesh, CylinderAndSphereKeepTheirTopologyAndStayOnTheSurface) {
  {
    const TriMesh c = make_cylinder(48, 20, 1.0, 2.0);
    RemeshOptions o;
    o.target_edge_length = 0.1;
    const RemeshResult r = remesh_isotropic(c, o);
    const Topology t = build_topology(r.mesh);
    EXPECT_EQ(t.boundary_loops.size(), 2u);
    EXPECT_EQ(t.euler_characteristic(), 0);
    const HausdorffResult h = two_sided_distance(r.mesh, c);
    EXPECT_LT(h.hausdorff, 0.1 * 0.1);  // chord errors of a radius-1 circle, ~L^2/8
    // The two rims stay at z = +-1.
    for (const auto& loop : t.boundary_loops)
      for (int v : loop) EXPECT_NEAR(std::abs(r.mesh.V(v, 2)), 1.0, 1e-12);
  }
  {
    const TriMesh s = make_sphere(3);
    RemeshOptions o;
    o.target_edge_length = 0.15;
    const RemeshResult r = remesh_isotropic(s, o);
    const Topology t = build_topology(r.mesh);
    EXPECT_TRUE(t.boundary_loops.empty());
    EXPECT_EQ(t.euler_characteristic(), 2);
    EXPECT_GT(r.min_angle_after_deg, 25.0);
    const HausdorffResult h = two_sided_distance(r.mesh, s);
    EXPECT_LT(h.hausdorff, 0.15 * 0.15);
  }
}

TEST(Remesh, KeepBoundaryVerticesKeepsEveryInputBoundaryVertex) {
  const TriMesh d = make_disk(6);
  const Topology t0 = build_topology(d);
  RemeshOptions o;
  o.target_edge_length = 0.08;
  o.keep_boundary_vertices = true;
  const RemeshResult r = remesh_isotropic(d, o);
  for (int v : t0.boundary_loops[0]) EXPECT_TRUE(has_vertex_at(r.mesh, d.vertex(v), 1e-14)) << v;
  const Topology t = build_topology(r.mesh);
  EXPECT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.euler_characteristic(), 1);
  EXPECT_GT(fraction_in(r.mesh, 0.5 * 0.08, 1.6 * 0.08), 0.95);
}

TEST(Remesh, IsDeterministic) {
  const TriMesh m = make_example("hypar");
  RemeshOptions o;
  o.target_edge_length = 0.03 * bbox_diagonal(m.V);
  const RemeshResult a = remesh_isotropic(m, o), b = remesh_isotropic(m, o);
  ASSERT_EQ(a.mesh.num_faces(), b.mesh.num_faces());
  EXPECT_EQ((a.mesh.V - b.mesh.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.mesh.F - b.mesh.F).cwiseAbs().maxCoeff(), 0);
}

TEST(Remesh, BadOptionsThrow) {
  const TriMesh g = make_grid(4, 4);
  EXPECT_THROW(remesh_isotropic(g, {}), InvalidInputError);
  EXPECT_THROW(remesh_isotropic(g, {.target_edge_length = -1}), InvalidInputError);
  EXPECT_THROW(remesh_isotropic(g, {.target_edge_length = 1e-6}), InvalidInputError);  // 10^12 faces
  EXPECT_THROW(remesh_isotropic(g, {.target_edge_length = 0.1, .iterations = 0}), InvalidInputError);
  EXPECT_THROW(remesh_isotropic(TriMesh{}, {.target_edge_length = 0.1}), InvalidInputError);
  // Two faces using edge 0-1 in the same direction: not orientable as given.
  TriMesh bad;
  bad.V.resize(4, 3);
  bad.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0;
  bad.F.resize(2, 3);
  bad.F << 0, 1, 2, 0, 1, 3;
  EXPECT_THROW(remesh_isotropic(bad, {.target_edge_length = 0.1}), TopologyError);
}

// The sliver meshes of the data folder (SOURCES.md: aquadom min angle 0.13
// degrees, camelhead 0.55 degrees with 316 faces below 5 degrees).
struct SliverCase {
  const char* file;
  double min_angle_after;   ///< measured 17.9 / 27.6 degrees at the mean edge length
  double hausdorff_over_l;  ///< measured 0.24 / 0.62 (camelhead: sub-L folds of the input)
};

class RemeshSlivers : public ::testing::TestWithParam<SliverCase> {};

TEST_P(RemeshSlivers, BecomeWellShapedWithTheSameTopologyAndClose) {
  const SliverCase c = GetParam();
  const Surface s = load_surface(data(c.file));
  const TriMesh& in = s.mesh;
  RemeshOptions o;
  o.target_edge_length = mean_edge_length(in, s.topology);
  const RemeshResult r = remesh_isotropic(in, o);
  EXPECT_LT(r.min_angle_before_deg, 1.0);
  EXPECT_GT(r.sliver_fraction_before, 0.0);
  EXPECT_GT(r.min_angle_after_deg, c.min_angle_after);
  EXPECT_EQ(r.sliver_fraction_after, 0.0);
  const Topology t = build_topology(r.mesh);
  EXPECT_EQ(t.boundary_loops.size(), s.topology.boundary_loops.size());
  EXPECT_EQ(t.euler_characteristic(), s.topology.euler_characteristic());
  EXPECT_EQ(t.num_components, s.topology.num_components);
  EXPECT_NEAR(r.faces_after, r.faces_before, 0.2 * r.faces_before);
  EXPECT_GT(fraction_in(r.mesh, 0.5 * o.target_edge_length, 1.6 * o.target_edge_length), 0.99);
  const HausdorffResult h = two_sided_distance(r.mesh, in);
  const double L = o.target_edge_length;
  EXPECT_LT(h.hausdorff, c.hausdorff_over_l * L);
  EXPECT_LT(h.a_to_b.mean, 0.03 * L);
  EXPECT_LT(h.b_to_a.mean, 0.03 * L);
}

INSTANTIATE_TEST_SUITE_P(RealMeshes, RemeshSlivers,
                         ::testing::Values(SliverCase{"aquadom.ply", 15.0, 0.35},
                                           SliverCase{"camelhead.off", 22.0, 0.8}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           return n.substr(0, n.find('.'));
                         });

TEST(WorkingMesh, WellShapedSmallInputIsKept) {
  const TriMesh m = make_example("canopy");
  const WorkingMeshResult w = working_mesh(m);
  EXPECT_FALSE(w.remeshed);
  EXPECT_FALSE(w.reason.empty());
  EXPECT_EQ(w.mesh.num_faces(), m.num_faces());
  EXPECT_EQ((w.mesh.V - m.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(w.distance_to_input.hausdorff, 0.0);
  EXPECT_EQ(w.target_edge_length, 0.0);
}

TEST(WorkingMesh, ForceAndSkip) {
  const TriMesh m = make_example("canopy");
  WorkingMeshOptions o;
  o.mode = WorkingMeshMode::force;
  o.edge_length_rel = 0.04;
  const WorkingMeshResult w = working_mesh(m, o);
  EXPECT_TRUE(w.remeshed);
  EXPECT_NEAR(w.target_edge_length, 0.04 * bbox_diagonal(m.V), 1e-12);
  EXPECT_GT(w.distance_to_input.hausdorff, 0.0);
  EXPECT_LT(w.distance_to_input.hausdorff, 0.3 * w.target_edge_length);
  EXPECT_NEAR(w.remesh.mean_edge_length_after, w.target_edge_length, 0.2 * w.target_edge_length);

  const Surface slivers = load_surface(data("aquadom.ply"));
  o.mode = WorkingMeshMode::skip;
  const WorkingMeshResult k = working_mesh(slivers.mesh, o);
  EXPECT_FALSE(k.remeshed);
  EXPECT_EQ(k.mesh.num_faces(), slivers.mesh.num_faces());
  EXPECT_LT(k.remesh.min_angle_after_deg, 1.0);
  EXPECT_THROW(working_mesh(m, {.edge_length_rel = -1}), InvalidInputError);
}

TEST(WorkingMesh, TooFineInputIsCoarsenedToAboutTheTargetVertexCount) {
  const TriMesh fine = make_grid(150, 150);  // 22801 vertices
  WorkingMeshOptions o;
  o.target_vertices = 5000;
  const WorkingMeshResult w = working_mesh(fine, o);
  ASSERT_TRUE(w.remeshed);
  EXPECT_NE(w.reason.find("22801"), std::string::npos) << w.reason;
  EXPECT_GT(w.mesh.num_vertices(), 0.7 * 5000);
  EXPECT_LT(w.mesh.num_vertices(), 1.3 * 5000);
  EXPECT_LE(w.mesh.num_vertices(), o.max_vertices);
  EXPECT_LT(w.distance_to_input.hausdorff, 1e-9);  // flat: no geometric error
}

TEST(WorkingMesh, SliverInputIsRemeshedAtItsMedianEdgeLength) {
  const Surface s = load_surface(data("camelhead.off"));
  ASSERT_LT(s.mesh.num_vertices(), 20000);
  const WorkingMeshResult w = working_mesh(s.mesh);
  ASSERT_TRUE(w.remeshed);
  EXPECT_NE(w.reason.find("below 5 degrees"), std::string::npos) << w.reason;
  EXPECT_GT(w.remesh.min_angle_after_deg, 20.0);
  EXPECT_LT(w.target_edge_length, mean_edge_length(s.mesh, s.topology));
  EXPECT_GT(w.distance_to_input.hausdorff, 0.0);
  // Measured 1.04 L: thin folds of skinny input triangles, narrower than L,
  // are cut across; the mean stays tiny.
  EXPECT_LT(w.distance_to_input.hausdorff, 1.3 * w.target_edge_length);
  EXPECT_LT(w.distance_to_input.hausdorff, 0.012 * bbox_diagonal(s.mesh.V));
  EXPECT_LT(w.distance_to_input.a_to_b.mean, 0.03 * w.target_edge_length);
}
