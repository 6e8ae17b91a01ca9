// Mast candidates (mast_candidates, MembraneOptions::masts): the peaks of a
// surface, and anchors of kind Mast when the solver picks them.
#include <gtest/gtest.h>

#include <cmath>

#include "membrane/layout_helpers.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/membrane/membrane.hpp"

using namespace velum;
using velum::testing::layout_from_rule;

TEST(Masts, CandidatesAreThePeaks) {
  const TriMesh two = make_example("two_peak");
  const Topology t2 = build_topology(two);
  const std::vector<int> peaks = mast_candidates(two, t2);
  ASSERT_EQ(peaks.size(), 2u);
  for (int v : peaks) {
    EXPECT_NEAR(std::abs(two.V(v, 0)), 3.0, 0.2) << v;  // the peaks at (+-3, 0)
    EXPECT_NEAR(two.V(v, 1), 0.0, 0.2) << v;
    EXPECT_FALSE(t2.boundary_vertex[v]);
    for (int u = 0; u < two.num_vertices(); ++u) {
      if ((two.V.row(u) - two.V.row(v)).norm() <= 0.1 * bbox_diagonal(two.V)) {
        EXPECT_LE(two.V(u, 2), two.V(v, 2));
      }
    }
  }
  EXPECT_EQ(mast_candidates(two, t2, 0.1, 0.01, 1).size(), 1u);
  EXPECT_TRUE(mast_candidates(two, t2, 0.1, 0.01, 0).empty());
  EXPECT_TRUE(mast_candidates(two, t2, 0.1, 0.5).empty());  // no peak half a diagonal high
  // A saddle has no peak. The dome's top is one, but a flat one: it drops
  // 0.06 m (0.7% of the diagonal) over the 10% around it, under the default
  // prominence of 1%.
  const TriMesh hypar = make_example("hypar");
  EXPECT_TRUE(mast_candidates(hypar, build_topology(hypar)).empty());
  const TriMesh dome = make_example("dome");
  EXPECT_TRUE(mast_candidates(dome, build_topology(dome)).empty());
  const std::vector<int> top = mast_candidates(dome, build_topology(dome), 0.1, 0.005);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_LT(std::hypot(dome.V(top[0], 0), dome.V(top[0], 1)), 0.3);
  EXPECT_THROW(mast_candidates(dome, build_topology(dome), 0.0), InvalidInputError);
}

TEST(Masts, ChosenMastsAreAnchorsOfTheirOwnKind) {
  const TriMesh m = make_example("two_peak", 24);
  const Topology t = build_topology(m);
  // Two patches split at x = 0: the candidates on the rim and that seam, none near the peaks.
  const Layout layout = layout_from_rule(m, t, [](const Vec3& c) { return c.x() < 0 ? 0 : 1; });
  MembraneOptions o;
  // This coarse two-patch layout holds the peaks within 3% with masts and
  // only from about 7% without (the anchors moved within delta; at least
  // squares 9.8%): delta 5% tells the two apart.
  o.delta_max = 0.05;
  o.model.edges = EdgeModel::Cable;
  o.model.cable_tension = 0.5 * bbox_diagonal(m.V);
  const MembraneResult without = MembraneSolver(m, t, layout, o).solve(o);
  o.masts = mast_candidates(m, t);
  ASSERT_EQ(o.masts.size(), 2u);
  const MembraneSolver solver(m, t, layout, o);
  const MembraneResult with = solver.solve(o);
  ASSERT_TRUE(with.feasible) << with.max_deviation << " without masts " << without.max_deviation;
  EXPECT_EQ(with.num_candidates, without.num_candidates + 2);
  EXPECT_EQ(with.num_masts(), 2);  // the peaks sag without them
  for (const Anchor& a : with.anchors)
    EXPECT_EQ(a.kind == AnchorKind::Mast, a.vertex == o.masts[0] || a.vertex == o.masts[1]) << a.vertex;
  EXPECT_STREQ(anchor_kind_name(AnchorKind::Mast), "mast");
  EXPECT_TRUE(is_selected(AnchorKind::Mast));
  EXPECT_FALSE(is_selected(AnchorKind::Edge));
  // Without them the rim cannot hold the peaks.
  EXPECT_FALSE(without.feasible) << without.max_deviation;
  EXPECT_LT(with.max_deviation, without.max_deviation);
  o.masts = {m.num_vertices()};
  EXPECT_THROW(MembraneSolver(m, t, layout, o), InvalidInputError);
}
