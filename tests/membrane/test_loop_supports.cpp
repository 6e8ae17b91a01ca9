// Per-loop supports (LoopSupport, membrane_model.hpp): a Fixed loop is held
// vertex by vertex and not counted as anchors, a Free loop carries no cable
// under the cable model, and the cable spans follow the cable loops only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "membrane/layout_helpers.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/edge_cables.hpp"
#include "velum/membrane/membrane.hpp"

using namespace velum;
using velum::testing::quadrant_layout;

namespace {

// The mast tent: loop 0 the rim, loop 1 the head ring (checked below).
struct Tent {
  TriMesh mesh = make_example("mast_tent", 10);
  Topology topo = build_topology(mesh);
  int rim = -1, ring = -1;
  Tent() {
    auto length = [&](int l) {
      double s = 0;
      const auto& loop = topo.boundary_loops[l];
      for (size_t i = 0; i < loop.size(); ++i)
        s += (mesh.vertex(loop[i]) - mesh.vertex(loop[(i + 1) % loop.size()])).norm();
      return s;
    };
    rim = length(0) > length(1) ? 0 : 1;
    ring = 1 - rim;
  }
  MembraneOptions options(LoopSupport ring_support, double delta = 0.02) const {
    MembraneOptions o;
    o.delta_max = delta;
    o.model.edges = EdgeModel::Cable;
    o.model.cable_tension = 0.5 * bbox_diagonal(mesh.V);
    o.model.loops.assign(2, LoopSupport::Default);
    o.model.loops[ring] = ring_support;
    return o;
  }
};

}  // namespace

TEST(LoopSupports, ResolveDefaultsAndListFixedVertices) {
  const Tent t;
  ASSERT_EQ(t.topo.boundary_loops.size(), 2u);
  MembraneModelOptions m;
  m.edges = EdgeModel::Cable;
  EXPECT_EQ(loop_support(m, 0), LoopSupport::Cable);
  EXPECT_EQ(loop_support(m, 5), LoopSupport::Cable);  // beyond the list: Default
  m.edges = EdgeModel::Free;
  EXPECT_EQ(loop_support(m, 0), LoopSupport::Free);
  m.loops = {LoopSupport::Cable, LoopSupport::Fixed};
  EXPECT_EQ(loop_support(m, 0), LoopSupport::Cable);
  EXPECT_EQ(loop_support(m, 1), LoopSupport::Fixed);
  std::vector<int> ring = t.topo.boundary_loops[1];
  std::sort(ring.begin(), ring.end());
  EXPECT_EQ(fixed_loop_vertices(t.topo, m), ring);
  m.loops = {static_cast<LoopSupport>(7)};
  EXPECT_THROW(build_membrane_model(t.mesh, t.topo, m), InvalidInputError);
}

TEST(LoopSupports, CableWeightsOnlyOnCableLoops) {
  const Tent t;
  MembraneModelOptions m = t.options(LoopSupport::Default).model;
  const MembraneModel all = build_membrane_model(t.mesh, t.topo, m);
  const int rim_edges = static_cast<int>(t.topo.boundary_loops[t.rim].size());
  const int ring_edges = static_cast<int>(t.topo.boundary_loops[t.ring].size());
  EXPECT_EQ(all.num_cable_edges, rim_edges + ring_edges);
  for (LoopSupport s : {LoopSupport::Free, LoopSupport::Fixed}) {
    m.loops[t.ring] = s;
    const MembraneModel model = build_membrane_model(t.mesh, t.topo, m);
    EXPECT_EQ(model.num_cable_edges, rim_edges);
    const auto& ring = t.topo.boundary_loops[t.ring];
    for (size_t i = 0; i < ring.size(); ++i)
      EXPECT_EQ(model.cable_weight[t.topo.find_edge(ring[i], ring[(i + 1) % ring.size()])], 0.0);
  }
  // A cable loop under the free model gets its cable.
  m.edges = EdgeModel::Free;
  m.loops[t.ring] = LoopSupport::Cable;
  EXPECT_EQ(build_membrane_model(t.mesh, t.topo, m).num_cable_edges, ring_edges);
}

TEST(LoopSupports, FixedRingIsHeldExactlyAndNotCountedAsAnchors) {
  const Tent t;
  const Layout layout = quadrant_layout(t.mesh, t.topo);
  const MembraneOptions fixed = t.options(LoopSupport::Fixed);
  const MembraneResult r = MembraneSolver(t.mesh, t.topo, layout, fixed).solve(fixed);
  ASSERT_TRUE(r.feasible) << r.max_deviation;
  const auto& ring = t.topo.boundary_loops[t.ring];
  EXPECT_EQ(r.num_edge_held(), static_cast<int>(ring.size()));
  EXPECT_EQ(r.num_anchors() + r.num_edge_held(), static_cast<int>(r.anchors.size()));
  for (const Anchor& a : r.anchors) {
    const bool on_ring = std::find(ring.begin(), ring.end(), a.vertex) != ring.end();
    EXPECT_EQ(a.kind == AnchorKind::Edge, on_ring) << a.vertex;
    if (on_ring) {
      EXPECT_EQ((r.positions.row(a.vertex) - t.mesh.V.row(a.vertex)).norm(), 0.0);
    }
  }
  EXPECT_LT(r.residual, 1e-6);
  // Holding the ring takes anchors off it: no more point anchors than with
  // a cable in the ring, and none of them on the ring.
  const MembraneOptions cabled = t.options(LoopSupport::Cable);
  const MembraneResult c = MembraneSolver(t.mesh, t.topo, layout, cabled).solve(cabled);
  ASSERT_TRUE(c.feasible);
  EXPECT_EQ(c.num_edge_held(), 0);
  EXPECT_LT(r.num_anchors(), c.num_anchors());
  // The cable spans run along the rim only.
  std::vector<int> ids;
  for (const Anchor& a : r.anchors) ids.push_back(a.vertex);
  for (const CableSpan& s : cable_spans(t.mesh, t.topo, fixed.model, ids, r.positions)) EXPECT_EQ(s.loop, t.rim);
  EXPECT_STREQ(anchor_kind_name(AnchorKind::Fixed), "ground");
  EXPECT_STREQ(anchor_kind_name(AnchorKind::Free), "free");
  EXPECT_STREQ(anchor_kind_name(AnchorKind::Edge), "edge");
}
