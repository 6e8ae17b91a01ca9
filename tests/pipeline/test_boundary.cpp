// Supports of the boundary loops (pipeline/boundary.hpp): the automatic
// rules (mast ring, loop on the ground), given loops, errors, the transfer
// to another triangulation, and the cable fit over the cable loops only.
#include <gtest/gtest.h>

#include <algorithm>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/pipeline/boundary.hpp"
#include "velum/pipeline/stages.hpp"

using namespace velum;

namespace {

struct Shape {
  TriMesh mesh;
  Topology topo;
  explicit Shape(TriMesh m) : mesh(std::move(m)), topo(build_topology(mesh)) {}
  double length(int l) const {
    const auto& loop = topo.boundary_loops[l];
    double s = 0;
    for (size_t i = 0; i < loop.size(); ++i) s += (mesh.vertex(loop[i]) - mesh.vertex(loop[(i + 1) % loop.size()])).norm();
    return s;
  }
  // The shortest loop (the inner one of the tents).
  int shortest() const {
    int best = 0;
    for (size_t l = 1; l < topo.boundary_loops.size(); ++l)
      if (length(static_cast<int>(l)) < length(best)) best = static_cast<int>(l);
    return best;
  }
};

}  // namespace

TEST(BoundaryLoops, MastRingOfTheTentIsFixedAndTheRimFollowsTheEdges) {
  const Shape s(make_example("mast_tent"));
  const std::vector<BoundaryLoop> loops = classify_loops(s.mesh, s.topo, BoundarySpec{});
  ASSERT_EQ(loops.size(), 2u);
  const int ring = s.shortest(), rim = 1 - ring;
  EXPECT_FALSE(loops[ring].outer);
  EXPECT_TRUE(loops[rim].outer);
  // Head ring of radius 0.4 against a diagonal of about 14.3: 8% across.
  EXPECT_NEAR(loops[ring].size, 2 * 0.4 * std::sqrt(2.0) / bbox_diagonal(s.mesh.V), 1e-3);
  EXPECT_LT(loops[ring].size, 0.1);
  EXPECT_EQ(loops[ring].support, LoopSupport::Fixed);
  EXPECT_EQ(loops[ring].reason, "mast ring");
  EXPECT_EQ(loops[rim].support, LoopSupport::Default);
  EXPECT_NEAR(loops[ring].length, 2 * M_PI * 0.4, 0.02);  // a polygon inscribed in the circle
  EXPECT_EQ(loops[ring].vertices, static_cast<int>(s.topo.boundary_loops[ring].size()));

  BoundarySpec none;
  none.auto_rings = false;
  for (const BoundaryLoop& b : classify_loops(s.mesh, s.topo, none)) EXPECT_EQ(b.support, LoopSupport::Default);
  BoundarySpec given;
  given.loops = {{rim, LoopSupport::Free}, {ring, LoopSupport::Cable}};
  const auto g = classify_loops(s.mesh, s.topo, given);
  EXPECT_EQ(g[rim].support, LoopSupport::Free);
  EXPECT_EQ(g[ring].support, LoopSupport::Cable);  // given beats the rule
  EXPECT_EQ(g[ring].reason, "given");
  given.loops = {{2, LoopSupport::Fixed}};
  try {
    classify_loops(s.mesh, s.topo, given);
    FAIL() << "loop 2 of 2 accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("loop 2 does not exist: the surface has 2 boundary loops"), std::string::npos)
        << e.what();
  }
  BoundarySpec bad;
  bad.ring_size = 0;
  EXPECT_THROW(classify_loops(s.mesh, s.topo, bad), InvalidInputError);
}

TEST(BoundaryLoops, LargeInnerLoopIsNoRingAndGroundLoopIsFixed) {
  // The cone's centre ring is 15% of the diagonal across: not a mast ring
  // at the default size, one at 0.2.
  const Shape cone(make_example("cone"));
  const int ring = cone.shortest();
  EXPECT_EQ(classify_loops(cone.mesh, cone.topo, BoundarySpec{})[ring].support, LoopSupport::Default);
  BoundarySpec wide;
  wide.ring_size = 0.2;
  EXPECT_EQ(classify_loops(cone.mesh, cone.topo, wide)[ring].support, LoopSupport::Fixed);
  // The cone's rim lies on z = 0: with those vertices as the ground it is fixed.
  std::vector<char> ground(cone.mesh.num_vertices(), 0);
  for (int v = 0; v < cone.mesh.num_vertices(); ++v) ground[v] = cone.topo.boundary_vertex[v] && cone.mesh.V(v, 2) < 1e-9;
  const auto loops = classify_loops(cone.mesh, cone.topo, BoundarySpec{}, ground);
  EXPECT_TRUE(loops[1 - ring].on_ground);
  EXPECT_EQ(loops[1 - ring].support, LoopSupport::Fixed);
  EXPECT_EQ(loops[1 - ring].reason, "on the ground");
  EXPECT_FALSE(loops[ring].on_ground);
}

TEST(BoundaryLoops, SupportsFollowTheLoopsToAnotherTriangulation) {
  const Shape coarse(make_example("mast_tent", 8)), fine(make_example("mast_tent", 20));
  std::vector<LoopSupport> s(2, LoopSupport::Cable);
  s[coarse.shortest()] = LoopSupport::Fixed;
  const std::vector<LoopSupport> t = transfer_loop_supports(coarse.mesh, coarse.topo, s, fine.mesh, fine.topo);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[fine.shortest()], LoopSupport::Fixed);
  EXPECT_EQ(t[1 - fine.shortest()], LoopSupport::Cable);
}

TEST(BoundaryLoops, CableFitUsesTheCableLoopsOnly) {
  const Shape s(make_example("mast_tent"));
  const int ring = s.shortest();
  std::vector<char> rim_only(2, 1);
  rim_only[ring] = 0;
  const double both = fit_cable_ratio(s.mesh, s.topo), rim = fit_cable_ratio(s.mesh, s.topo, rim_only);
  EXPECT_GT(rim, 0);
  EXPECT_NE(rim, both);  // the ring's tight curvature pulls the fit of both down
  EXPECT_LT(both, rim);
  EXPECT_EQ(fit_cable_ratio(s.mesh, s.topo, std::vector<char>(2, 0)), 0.0);
}

TEST(BoundaryLoops, PreparedSurfaceCarriesTheRingToTheWorkingMesh) {
  DesignParams p;
  const PreparedSurface s = prepare_surface(make_example("mast_tent"), p);
  ASSERT_EQ(s.loops.size(), s.topo.boundary_loops.size());
  ASSERT_EQ(s.input_loops.size(), 2u);
  int fixed = 0;
  for (size_t l = 0; l < s.loops.size(); ++l)
    if (s.loops[l] == LoopSupport::Fixed) {
      ++fixed;
      // The fixed loop of the working mesh is the small one.
      for (int v : s.topo.boundary_loops[l]) EXPECT_LT(std::hypot(s.work.V(v, 0), s.work.V(v, 1)), 0.05);
    }
  EXPECT_EQ(fixed, 1);
}
