// Edge cables (EdgeModel::Cable, membrane_model.hpp and edge_cables.hpp):
// the model, the sag of a span against the cable tension, the anchor counts
// against free edges, and the cable spans.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "membrane/layout_helpers.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/edge_cables.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;
using velum::testing::quadrant_layout;
using velum::testing::single_patch_layout;

namespace {

MembraneModelOptions cable(double length) { return {.edges = EdgeModel::Cable, .cable_tension = length}; }

/// Vertices at the corners (+-half, +-half) of a square plan.
std::vector<int> square_corners(const TriMesh& m, double half) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(std::abs(m.V(v, 0)) - half) < 1e-9 && std::abs(std::abs(m.V(v, 1)) - half) < 1e-9) out.push_back(v);
  return out;
}

std::vector<int> boundary_vertices(const Topology& t) {
  std::vector<int> out;
  for (int v = 0; v < t.num_vertices; ++v)
    if (t.boundary_vertex[v]) out.push_back(v);
  return out;
}

/// Max sag over the spans of the equilibrium with the given fixed anchors.
double max_sag(const TriMesh& m, const Topology& t, const std::vector<int>& anchors, const MembraneModelOptions& mo,
               std::vector<CableSpan>* spans_out = nullptr) {
  const EquilibriumResult r = equilibrium(m, t, anchors, std::vector<char>(anchors.size(), 1), mo);
  EXPECT_LT(r.residual, 1e-9);
  // The free model has no cables: measure its edges with the same spans.
  const std::vector<CableSpan> spans = cable_spans(m, t, cable(mo.cable_tension), anchors, r.positions);
  double sag = 0;
  for (const CableSpan& s : spans) sag = std::max(sag, s.sag);
  if (spans_out) *spans_out = spans;
  return sag;
}

}  // namespace

// --- model

TEST(EdgeCableModel, CableWeightsOnTheMeshBoundaryOnly) {
  const TriMesh m = make_example("hypar", 12);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);  // seams inside: welded, no cable
  const double length = 3.0;
  const MembraneModel free = build_membrane_model(m, t);
  const MembraneModel cab = build_membrane_model(m, t, cable(length));
  int boundary = 0, seams = 0;
  for (int e = 0; e < t.num_edges(); ++e) {
    const double len = (m.vertex(t.edges(e, 0)) - m.vertex(t.edges(e, 1))).norm();
    if (t.is_boundary_edge(e)) {
      ++boundary;
      EXPECT_NEAR(cab.cable_weight[e], length / len, 1e-12 * length / len);
    } else {
      EXPECT_EQ(cab.cable_weight[e], 0.0);
      seams += L.seam_edge[e];
    }
    EXPECT_EQ(cab.edge_weight[e], free.edge_weight[e]);
  }
  EXPECT_GT(seams, 10);
  EXPECT_EQ(cab.num_cable_edges, boundary);
  EXPECT_EQ(boundary, 48);
  // K = membrane Laplacian + cable Laplacian: symmetric, rows sum to zero.
  const Eigen::MatrixXd K = Eigen::MatrixXd(cab.K), K0 = Eigen::MatrixXd(free.K);
  EXPECT_LT((K - K.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((cab.K * Eigen::VectorXd::Ones(m.num_vertices())).cwiseAbs().maxCoeff(), 1e-9);
  for (int e = 0; e < t.num_edges(); ++e) {
    const int a = t.edges(e, 0), b = t.edges(e, 1);
    EXPECT_NEAR(K(a, b) - K0(a, b), -cab.cable_weight[e], 1e-12);
  }
  // Cable with zero tension and free with a tension set are both the paper's model.
  EXPECT_EQ((Eigen::MatrixXd(build_membrane_model(m, t, cable(0)).K) - K0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((Eigen::MatrixXd(build_membrane_model(m, t, {.cable_tension = 5}).K) - K0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(build_membrane_model(m, t, cable(-1)), InvalidInputError);
  EXPECT_THROW(build_membrane_model(m, t, cable(std::nan(""))), InvalidInputError);
  EXPECT_THROW(build_membrane_model(m, t, cable(INFINITY)), InvalidInputError);
}

TEST(EdgeCableModel, EquilibriumBalancesMembraneAndCableAtEveryBoundaryNode) {
  const TriMesh m = make_example("hypar", 16);
  const Topology t = build_topology(m);
  const double diag = bbox_diagonal(m.V);
  // Corners and edge midpoints, free positions (least squares).
  std::vector<int> anchors = square_corners(m, 5.0);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (t.boundary_vertex[v] && (std::abs(m.V(v, 0)) < 1e-9 || std::abs(m.V(v, 1)) < 1e-9)) anchors.push_back(v);
  ASSERT_EQ(anchors.size(), 8u);
  const MembraneModelOptions mo = cable(0.5 * diag);
  const EquilibriumResult r = equilibrium(m, t, anchors, {}, mo);
  EXPECT_LT(r.residual, 1e-9);
  // Recompute at each non-anchor boundary node: membrane pull (cotangent) and
  // cable pull (force density per boundary edge) cancel; each alone does not.
  const MembraneModel model = build_membrane_model(m, t, mo);
  std::vector<char> is_anchor(m.num_vertices(), 0);
  for (int a : anchors) is_anchor[a] = 1;
  double worst = 0, min_membrane = INFINITY;
  int checked = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (is_anchor[v] || !t.boundary_vertex[v]) continue;
    Vec3 membrane = Vec3::Zero(), cab = Vec3::Zero();
    const auto nb = t.neighbors(v);
    const auto ve = t.vertex_edges(v);
    for (size_t k = 0; k < nb.size(); ++k) {
      const Vec3 d = (r.positions.row(nb[k]) - r.positions.row(v)).transpose();
      membrane += model.edge_weight[ve[k]] * d;
      cab += model.cable_weight[ve[k]] * d;
    }
    worst = std::max(worst, (membrane + cab).norm() / membrane.norm());
    min_membrane = std::min(min_membrane, membrane.norm());
    ++checked;
  }
  EXPECT_EQ(checked, 4 * 16 - 8);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(min_membrane, 1e-4 * mean_edge_length(m, t));  // the membrane does pull on the edge
  // The anchors take what the membrane and the cables bring: all forces sum to zero.
  Vec3 total = Vec3::Zero();
  for (const Vec3& f : r.anchor_forces) total += f;
  EXPECT_LT(total.norm(), 1e-9 * diag);
}

// --- one span: sag against tension

TEST(EdgeCableSpan, SagFallsMonotonicallyToTheChordAsTheTensionGrows) {
  // Flat 10 x 10 square held at its corners: four equal spans of chord 10.
  const TriMesh m = make_grid(16, 16, 10.0, 10.0);
  const Topology t = build_topology(m);
  const std::vector<int> corners = square_corners(m, 5.0);
  ASSERT_EQ(corners.size(), 4u);
  const double free_sag = max_sag(m, t, corners, {});
  double prev = free_sag;
  std::printf("flat square, chord 10: free sag %.4f\n", free_sag);
  for (double length : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 1e3, 1e4}) {
    std::vector<CableSpan> spans;
    const double sag = max_sag(m, t, corners, cable(length), &spans);
    ASSERT_EQ(spans.size(), 4u);
    for (const CableSpan& s : spans) {
      EXPECT_NEAR(s.sag, sag, 1e-9 * 10);  // symmetric
      EXPECT_NEAR(s.chord, 10.0, 1e-9);
      EXPECT_GE(s.length, s.chord);
    }
    EXPECT_LT(sag, prev) << length;
    prev = sag;
    // A cable in a uniform isotropic prestress p is a circular arc of radius
    // T/p: sag = R - sqrt(R^2 - (D/2)^2). The cotangent model approaches it
    // when the sag is small against the span.
    const double arc = length > 5 ? length - std::sqrt(length * length - 25.0) : NAN;
    std::printf("  T/p %8.1f: sag %.5f (circular arc %.5f)\n", length, sag, arc);
    if (length >= 50) {
      EXPECT_NEAR(sag / arc, 1.0, 0.1) << length;
    }
  }
  EXPECT_GT(free_sag, 3.0);   // the paper's free edge: deep inward curve
  EXPECT_LT(prev, 1e-3 * 10);  // stiff cable: the straight chord
}

TEST(EdgeCableSpan, StiffCableStraightensTheHyparEdgesOntoTheTarget) {
  // The hypar's edges are straight lines: a stiff cable between the four
  // corners puts the whole boundary back on its target.
  const TriMesh m = make_example("hypar", 16);
  const Topology t = build_topology(m);
  const std::vector<int> corners = square_corners(m, 5.0);
  const double diag = bbox_diagonal(m.V);
  double prev = max_sag(m, t, corners, {});
  double boundary_dev = 0;
  for (double f : {0.05, 0.2, 1.0, 5.0, 100.0, 1e4}) {
    const double sag = max_sag(m, t, corners, cable(f * diag));
    EXPECT_LT(sag, prev) << f;
    prev = sag;
    const EquilibriumResult r = equilibrium(m, t, corners, std::vector<char>(4, 1), cable(f * diag));
    boundary_dev = 0;
    for (int v : boundary_vertices(t)) boundary_dev = std::max(boundary_dev, (r.positions.row(v) - m.V.row(v)).norm());
  }
  EXPECT_LT(prev, 1e-4 * diag);
  EXPECT_LT(boundary_dev, 1e-4 * diag);
}

TEST(EdgeCableSpan, SagDoesNotDependOnTheMeshResolution) {
  // Same square at two resolutions: with a cable the sag converges (the
  // tension is physical); the free edge's sag keeps growing with resolution.
  auto sag_at = [](int n, const MembraneModelOptions& mo) {
    const TriMesh m = make_grid(n, n, 10.0, 10.0);
    const Topology t = build_topology(m);
    return max_sag(m, t, square_corners(m, 5.0), mo);
  };
  const double c16 = sag_at(16, cable(10)), c32 = sag_at(32, cable(10));
  const double f16 = sag_at(16, {}), f32 = sag_at(32, {});
  std::printf("sag at 16 / 32 cells: cable T/p = 10: %.4f / %.4f, free: %.4f / %.4f\n", c16, c32, f16, f32);
  EXPECT_NEAR(c32 / c16, 1.0, 0.01);
  EXPECT_GT(std::abs(f32 / f16 - 1), 3 * std::abs(c32 / c16 - 1));
}

// --- anchors: free edges against cables

TEST(EdgeCableAnchors, HyparWithBoundaryCandidatesNeedsFewerAnchorsWithCables) {
  // The probe of the issue: 32 x 32 hypar, every boundary vertex a candidate, delta 2%.
  const TriMesh m = make_example("hypar", 32);
  const Topology t = build_topology(m);
  const Layout L = single_patch_layout(m, t);
  const std::vector<int> cand = boundary_vertices(t);
  const double diag = bbox_diagonal(m.V);
  auto count = [&](const MembraneModelOptions& mo) {
    MembraneOptions o;
    o.delta_max = 0.02;
    o.model = mo;
    const MembraneResult r = MembraneSolver(m, t, L, cand, o).solve(o);
    EXPECT_TRUE(r.feasible);
    EXPECT_LE(r.max_deviation, 0.02);
    EXPECT_LT(r.residual, 1e-9);
    return r.num_anchors();
  };
  const int free = count({});
  std::printf("hypar 32x32, delta 2%%, boundary candidates: free edges %d anchors;", free);
  int stiff = 0;
  for (double f : {0.05, 0.2, 1.0, 5.0}) {
    const int n = count(cable(f * diag));
    std::printf(" T/p = %.2f diag: %d;", f, n);
    EXPECT_LT(n, free) << f;
    stiff = n;
  }
  std::printf("\n");
  EXPECT_LE(stiff, 6);
  EXPECT_GT(free, 2 * stiff);
}

TEST(EdgeCableAnchors, RealCanopyNeedsFewerAnchorsWithCables) {
  // station.ply: an undulating canopy with one boundary loop; quadrant
  // patches give seam candidates inside.
  const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/station.ply");
  const TriMesh& m = s.mesh;
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  const double diag = bbox_diagonal(m.V);
  MembraneOptions o;
  o.delta_max = 0.03;
  o.anchor_spacing = 0.03;
  const MembraneResult free = MembraneSolver(m, t, L, o).solve(o);
  o.model = cable(0.5 * diag);
  const MembraneResult cab = MembraneSolver(m, t, L, o).solve(o);
  std::printf("station.ply V=%d, %d candidates, delta 3%%: free %d anchors, cable T/p = 0.5 diag %d\n",
              m.num_vertices(), free.num_candidates, free.num_anchors(), cab.num_anchors());
  EXPECT_LT(cab.residual, 1e-9);
  EXPECT_LT(free.residual, 1e-9);
  ASSERT_TRUE(free.feasible);
  ASSERT_TRUE(cab.feasible);
  EXPECT_LE((cab.positions - m.V).rowwise().norm().maxCoeff(), 0.03 * diag);
  EXPECT_LT(cab.num_anchors(), free.num_anchors());
  // The spans of the result cover every boundary edge once.
  std::vector<int> av;
  for (const Anchor& a : cab.anchors) av.push_back(a.vertex);
  size_t edges = 0, loop_edges = 0;
  for (const CableSpan& sp : cable_spans(m, t, o.model, av, cab.positions)) edges += sp.vertices.size() - 1;
  for (const auto& loop : t.boundary_loops) loop_edges += loop.size();
  EXPECT_EQ(edges, loop_edges);
}

// --- cable spans

TEST(CableSpans, SpansFollowTheLoopsBetweenConsecutiveAnchors) {
  const TriMesh m = make_grid(8, 8, 4.0, 4.0);
  const Topology t = build_topology(m);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  const std::vector<int>& loop = t.boundary_loops[0];
  const std::vector<int> corners = square_corners(m, 2.0);
  const MembraneModelOptions mo = cable(3.0);
  const EquilibriumResult r = equilibrium(m, t, corners, std::vector<char>(4, 1), mo);
  std::vector<int> with_interior = corners;
  with_interior.push_back(40);  // the centre: not on a boundary, ignored
  ASSERT_FALSE(t.boundary_vertex[40]);
  const std::vector<CableSpan> spans = cable_spans(m, t, mo, with_interior, r.positions);
  ASSERT_EQ(spans.size(), 4u);
  double total = 0, perimeter = 0;
  for (size_t i = 0; i < loop.size(); ++i)
    perimeter += (r.positions.row(loop[i]) - r.positions.row(loop[(i + 1) % loop.size()])).norm();
  for (size_t k = 0; k < spans.size(); ++k) {
    const CableSpan& s = spans[k];
    EXPECT_EQ(s.loop, 0);
    ASSERT_EQ(s.vertices.size(), 9u);  // 8 edges per side
    EXPECT_EQ(s.vertices.front(), s.start_anchor);
    EXPECT_EQ(s.vertices.back(), s.end_anchor);
    EXPECT_EQ(s.start_anchor, spans[(k + 3) % 4].end_anchor);  // consecutive
    for (size_t i = 0; i + 1 < s.vertices.size(); ++i) {
      EXPECT_GE(t.find_edge(s.vertices[i], s.vertices[i + 1]), 0);
      EXPECT_NEAR(s.force_density[i], 3.0 / 0.5, 1e-12);  // target edges 0.5 long
      // Tension per unit prestress = T/p up to the segment's strain.
      const double len = (r.positions.row(s.vertices[i]) - r.positions.row(s.vertices[i + 1])).norm();
      EXPECT_NEAR(s.tension[i], 3.0 * len / 0.5, 1e-12);
      // Segments stretch or shorten a little against the straight target side.
      EXPECT_GE(s.tension[i], 3.0 * 0.95);
      EXPECT_LE(s.tension[i], 3.0 * 1.2);
    }
    EXPECT_NEAR(s.nominal_tension, 3.0, 0);
    EXPECT_GE(s.max_tension, s.mean_tension);
    EXPECT_GT(s.sag, 0.01);
    total += s.length;
  }
  EXPECT_NEAR(total, perimeter, 1e-12);
  // Free edges: no cables.
  EXPECT_TRUE(cable_spans(m, t, {}, corners, r.positions).empty());
  // One anchor: one span around the loop back to it; none: the closed ring.
  const std::vector<CableSpan> one = cable_spans(m, t, mo, {corners[1]}, m.V);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].vertices.size(), loop.size() + 1);
  EXPECT_EQ(one[0].start_anchor, corners[1]);
  EXPECT_EQ(one[0].end_anchor, corners[1]);
  EXPECT_NEAR(one[0].length, 16.0, 1e-12);
  EXPECT_NEAR(one[0].sag, std::sqrt(32.0), 1e-12);  // the opposite corner
  const std::vector<CableSpan> ring = cable_spans(m, t, mo, {}, m.V);
  ASSERT_EQ(ring.size(), 1u);
  EXPECT_EQ(ring[0].start_anchor, -1);
  EXPECT_EQ(ring[0].vertices.front(), ring[0].vertices.back());
  EXPECT_NEAR(ring[0].length, 16.0, 1e-12);
  EXPECT_THROW(cable_spans(m, t, mo, {999}, m.V), InvalidInputError);
  EXPECT_THROW(cable_spans(m, t, mo, corners, Eigen::MatrixX3d::Zero(3, 3)), InvalidInputError);
  EXPECT_THROW(cable_spans(m, t, cable(-2), corners, m.V), InvalidInputError);
}

TEST(CableSpans, EachBoundaryLoopHasItsOwnCable) {
  // Catenoid band: two circles; anchors on one only.
  const TriMesh m = make_catenoid(32, 8);
  const Topology t = build_topology(m);
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  const std::vector<int>& l0 = t.boundary_loops[0];
  const std::vector<int> anchors = {l0[0], l0[8], l0[16], l0[24]};
  const std::vector<CableSpan> spans = cable_spans(m, t, cable(1.0), anchors, m.V);
  ASSERT_EQ(spans.size(), 5u);
  int rings = 0;
  for (const CableSpan& s : spans) {
    if (s.loop == 1) {
      ++rings;
      EXPECT_EQ(s.start_anchor, -1);
      EXPECT_EQ(s.vertices.size(), t.boundary_loops[1].size() + 1);
    } else {
      EXPECT_EQ(s.vertices.size(), 9u);
    }
  }
  EXPECT_EQ(rings, 1);
}
