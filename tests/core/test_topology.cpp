#include <gtest/gtest.h>

#include <numbers>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"

using namespace velum;

TEST(Topology, GridIsADisk) {
  const TriMesh m = make_grid(4, 3);
  const Topology t = build_topology(m);
  EXPECT_EQ(m.num_vertices(), 20);
  EXPECT_EQ(m.num_faces(), 24);
  EXPECT_EQ(t.num_edges(), 43);
  EXPECT_EQ(t.euler_characteristic(), 1);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.boundary_loops[0].size(), 14u);
  EXPECT_EQ(t.num_components, 1);
  for (int e = 0; e < t.num_edges(); ++e) {
    EXPECT_LT(t.edges(e, 0), t.edges(e, 1));
    EXPECT_EQ(t.find_edge(t.edges(e, 0), t.edges(e, 1)), e);
    EXPECT_EQ(t.find_edge(t.edges(e, 1), t.edges(e, 0)), e);
  }
}

TEST(Topology, EdgeFacesFollowOrientation) {
  const TriMesh m = make_disk(3);
  const Topology t = build_topology(m);
  for (int e = 0; e < t.num_edges(); ++e) {
    const int f = t.edge_faces(e, 0);
    ASSERT_GE(f, 0);
    if (t.is_boundary_edge(e)) continue;
    // Column 0 uses the edge as edges(e,0) -> edges(e,1).
    bool forward = false;
    for (int k = 0; k < 3; ++k)
      forward |= m.F(f, k) == t.edges(e, 0) && m.F(f, (k + 1) % 3) == t.edges(e, 1);
    EXPECT_TRUE(forward) << "edge " << e;
  }
}

TEST(Topology, ClosedAndAnnularShapes) {
  const Topology sphere = build_topology(make_sphere(2));
  EXPECT_EQ(sphere.euler_characteristic(), 2);
  EXPECT_TRUE(sphere.boundary_loops.empty());
  const Topology cyl = build_topology(make_cylinder(16, 5));
  EXPECT_EQ(cyl.euler_characteristic(), 0);
  EXPECT_EQ(cyl.boundary_loops.size(), 2u);
}

TEST(Topology, RejectsNonManifoldEdge) {
  TriMesh m;
  m.V = Eigen::MatrixX3d::Random(5, 3);
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_THROW(build_topology(m), TopologyError);
}

TEST(Geometry, DiskAreaAndCotanWeights) {
  const TriMesh m = make_disk(20, 2.0);
  const double area = face_areas(m).sum();
  EXPECT_NEAR(area, std::numbers::pi * 4.0, 0.02 * std::numbers::pi * 4.0);
  const Topology t = build_topology(m);
  // Flat mesh: the cotangent Laplacian reproduces linear functions at interior vertices.
  const Eigen::VectorXd w = cotan_weights(m, t);
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (t.boundary_vertex[v]) continue;
    Vec3 lap = Vec3::Zero();
    auto nb = t.neighbors(v);
    auto ed = t.vertex_edges(v);
    for (size_t i = 0; i < nb.size(); ++i) lap += w[ed[i]] * (m.vertex(nb[i]) - m.vertex(v));
    EXPECT_LT(lap.norm(), 1e-10);
  }
}

TEST(Examples, AllOpenManifoldWellShaped) {
  for (const auto& name : example_names()) {
    const TriMesh m = make_example(name);
    const Topology t = build_topology(m);
    EXPECT_GT(m.num_faces(), 500) << name;
    EXPECT_LT(m.num_faces(), 20000) << name;
    EXPECT_FALSE(t.boundary_loops.empty()) << name;
    EXPECT_EQ(t.num_components, 1) << name;
    const int expected_chi = name == "cone" || name == "mast_tent" ? 0 : 1;  // annuli
    EXPECT_EQ(t.euler_characteristic(), expected_chi) << name;
    EXPECT_GT(min_angle_deg(m), 20.0) << name;
    EXPECT_GT(bbox_diagonal(m.V), 1.0) << name;
  }
  EXPECT_THROW(make_example("nope"), InvalidInputError);
  EXPECT_THROW(make_example("hypar", 1), InvalidInputError);
}
