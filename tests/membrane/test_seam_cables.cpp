// Seam cables (MembraneModelOptions::seam_cables): a ridge or valley cable
// holds a fold the membrane alone pulls flat, its tension fitted so that it
// balances the membrane; a cable cannot push.
#include <gtest/gtest.h>

#include <cmath>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/edge_cables.hpp"
#include "velum/membrane/membrane_model.hpp"
#include "velum/mesh/feature_lines.hpp"

using namespace velum;

namespace {

// A 2 x 1 grid folded along x = 0 into a valley, z = slope |x| + arch (y^2 - 1/4):
// arch < 0 arches the fold line up (a cable along it pulls down, against the
// membrane's pull up the two sides), arch > 0 makes it sag.
struct Fold {
  TriMesh mesh;
  Topology topo;
  SeamCable cable;
  Fold(double slope, double arch) {
    mesh = make_grid(16, 8, 2.0, 1.0);
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const double x = mesh.V(v, 0), y = mesh.V(v, 1);
      mesh.V(v, 2) = slope * std::abs(x) + arch * (y * y - 0.25);
    }
    topo = build_topology(mesh);
    const std::vector<FeatureLine> lines = feature_lines(mesh, topo);
    if (lines.size() == 1) cable.vertices = lines[0].vertices;
  }
  // Sum of |membrane force|^2 over the cable's inner vertices at the target.
  double imbalance(const MembraneModelOptions& o) const {
    const MembraneModel model = build_membrane_model(mesh, topo, o);
    double s = 0;
    for (size_t i = 1; i + 1 < cable.vertices.size(); ++i)
      s += membrane_force(model, mesh.V, cable.vertices[i]).squaredNorm();
    return s;
  }
};

}  // namespace

TEST(SeamCables, FittedTensionBalancesTheMembraneAtAnArchedValley) {
  Fold f(0.5, -0.4);
  ASSERT_EQ(f.cable.vertices.size(), 9u);
  const MembraneModel bare = build_membrane_model(f.mesh, f.topo, {});
  const double T = fit_seam_cable_tension(bare, f.mesh, f.cable);
  EXPECT_GT(T, 0.0);
  MembraneModelOptions with;
  f.cable.tension = T;
  with.seam_cables = {f.cable};
  const double before = f.imbalance({}), after = f.imbalance(with);
  EXPECT_LT(after, 0.5 * before) << "imbalance " << before << " -> " << after;
  // The fitted tension is the least-squares best: more or less is worse.
  for (double k : {0.8, 1.25}) {
    MembraneModelOptions o = with;
    o.seam_cables[0].tension = k * T;
    EXPECT_GT(f.imbalance(o), after) << "x" << k;
  }
  // The model counts the cable edges and gives them (T/p)/len.
  const MembraneModel m = build_membrane_model(f.mesh, f.topo, with);
  EXPECT_EQ(m.num_cable_edges, 8);
  const int e = f.topo.find_edge(f.cable.vertices[0], f.cable.vertices[1]);
  const double len = (f.mesh.vertex(f.cable.vertices[0]) - f.mesh.vertex(f.cable.vertices[1])).norm();
  EXPECT_NEAR(m.cable_weight[e], T / len, 1e-9 * T / len);
}

TEST(SeamCables, ACableThatWouldHaveToPushGetsNoTension) {
  Fold sag(0.5, 0.4);  // the fold line sags: a cable along it would pull up, like the membrane
  ASSERT_EQ(sag.cable.vertices.size(), 9u);
  EXPECT_EQ(fit_seam_cable_tension(build_membrane_model(sag.mesh, sag.topo, {}), sag.mesh, sag.cable), 0.0);
  Fold straight(0.5, 0.0);  // a straight cable has no pull sideways
  EXPECT_NEAR(fit_seam_cable_tension(build_membrane_model(straight.mesh, straight.topo, {}), straight.mesh,
                                     straight.cable),
              0.0, 1e-12);
}

TEST(SeamCables, TheCableHoldsTheFoldInEquilibrium) {
  Fold f(0.5, -0.4);
  // Every boundary vertex held: the fold's own shape is what the membrane makes of it.
  std::vector<int> anchors;
  for (int v = 0; v < f.mesh.num_vertices(); ++v)
    if (f.topo.boundary_vertex[v]) anchors.push_back(v);
  const std::vector<char> fixed(anchors.size(), 1);
  const EquilibriumResult bare = equilibrium(f.mesh, f.topo, anchors, fixed, {});
  MembraneModelOptions with;
  f.cable.tension = fit_seam_cable_tension(build_membrane_model(f.mesh, f.topo, {}), f.mesh, f.cable);
  with.seam_cables = {f.cable};
  const EquilibriumResult held = equilibrium(f.mesh, f.topo, anchors, fixed, with);
  // The halves are not minimal surfaces either; at the fold the cable makes the difference.
  auto fold_deviation = [&](const EquilibriumResult& r) {
    double worst = 0;
    for (int v : f.cable.vertices) worst = std::max(worst, (r.positions.row(v) - f.mesh.V.row(v)).norm());
    return worst;
  };
  EXPECT_LT(fold_deviation(held), 0.5 * fold_deviation(bare)) << fold_deviation(bare) << " -> " << fold_deviation(held);
  EXPECT_LT(held.max_deviation, bare.max_deviation);
  EXPECT_LT(held.residual, 1e-8);
}

TEST(SeamCables, SpansAreCutAtTheAnchorsOnTheCable) {
  Fold f(0.5, -0.4);
  f.cable.tension = 0.3;
  MembraneModelOptions o;
  o.seam_cables = {f.cable};
  const std::vector<int> anchors{f.cable.vertices.front(), f.cable.vertices[4], f.cable.vertices.back()};
  const std::vector<CableSpan> spans = cable_spans(f.mesh, f.topo, o, anchors, f.mesh.V);
  ASSERT_EQ(spans.size(), 2u);
  double length = 0;
  for (const CableSpan& s : spans) {
    EXPECT_EQ(s.loop, -1);
    EXPECT_EQ(s.seam_cable, 0);
    EXPECT_EQ(s.vertices.size(), 5u);
    EXPECT_DOUBLE_EQ(s.nominal_tension, 0.3);
    EXPECT_NEAR(s.max_tension, 0.3, 1e-12);  // at the target lengths the tension is nominal
    EXPECT_GT(s.sag, 0.0);
    length += s.length;
  }
  EXPECT_EQ(spans[0].start_anchor, anchors[0]);
  EXPECT_EQ(spans[0].end_anchor, anchors[1]);
  EXPECT_EQ(spans[1].end_anchor, anchors[2]);
  double arc = 0;
  for (size_t i = 0; i + 1 < f.cable.vertices.size(); ++i)
    arc += (f.mesh.vertex(f.cable.vertices[i]) - f.mesh.vertex(f.cable.vertices[i + 1])).norm();
  EXPECT_NEAR(length, arc, 1e-12);
}

TEST(SeamCables, BadCablesAreRefusedWithTheReason) {
  Fold f(0.5, -0.4);
  MembraneModelOptions o;
  o.seam_cables = {SeamCable{{f.cable.vertices[0], f.cable.vertices[2]}, false, 1.0}};
  try {
    build_membrane_model(f.mesh, f.topo, o);
    FAIL() << "vertices without an edge between them were accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("not joined by an edge"), std::string::npos) << e.what();
  }
  o.seam_cables = {SeamCable{f.cable.vertices, false, -1.0}};
  EXPECT_THROW(build_membrane_model(f.mesh, f.topo, o), InvalidInputError);
  o.seam_cables = {SeamCable{{f.cable.vertices[0]}, false, 1.0}};
  EXPECT_THROW(build_membrane_model(f.mesh, f.topo, o), InvalidInputError);
}
