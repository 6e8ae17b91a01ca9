#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>

#include "membrane/layout_helpers.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/membrane/exact_selection.hpp"
#include "velum/membrane/fast_selection.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/membrane/minimax_bound.hpp"
#include "velum/membrane/reduced_problem.hpp"
#include "velum/mesh/symmetry.hpp"

using namespace velum;
using velum::testing::quadrant_layout;
using velum::testing::single_patch_layout;

namespace {

/// Max |v_i - t_i| / diagonal recomputed from returned positions.
double max_dev(const TriMesh& target, const Eigen::MatrixX3d& P) {
  return (P - target.V).rowwise().norm().maxCoeff() / bbox_diagonal(target.V);
}

/// The two boundary models: free edges (the paper's) and edge cables with
/// T/p = 0.3 bbox diagonals (moderate). The bars of the membrane hold in both.
std::vector<MembraneModelOptions> both_models(const TriMesh& m) {
  return {MembraneModelOptions{},
          MembraneModelOptions{.edges = EdgeModel::Cable, .cable_tension = 0.3 * bbox_diagonal(m.V)}};
}
const char* model_name(const MembraneModelOptions& mo) { return mo.edges == EdgeModel::Cable ? "cable" : "free"; }

std::vector<int> boundary_vertices(const Topology& t) {
  std::vector<int> out;
  for (int v = 0; v < t.num_vertices; ++v)
    if (t.boundary_vertex[v]) out.push_back(v);
  return out;
}

}  // namespace

// --- model and equilibrium

TEST(MembraneModel, WeightsArePositiveAndRowsSumToZero) {
  // A sheared grid has obtuse triangles: some cotangent weights are negative.
  const TriMesh m = map_vertices(make_grid(6, 6), [](const Vec3& p) { return Vec3(p.x() + 0.9 * p.y(), p.y(), 0); });
  const Topology t = build_topology(m);
  ASSERT_LT(cotan_weights(m, t).minCoeff(), 0.0);
  const MembraneModel model = build_membrane_model(m, t);
  EXPECT_GT(model.num_clamped, 0);
  EXPECT_GT(model.edge_weight.minCoeff(), 0.0);
  const Eigen::VectorXd rows = model.K * Eigen::VectorXd::Ones(m.num_vertices());
  EXPECT_LT(rows.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(model.K) - Eigen::MatrixXd(model.K).transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(build_membrane_model(m, t, {.min_weight_fraction = 0}), InvalidInputError);
}

TEST(Equilibrium, EveryVertexAnAnchorGivesTheTarget) {
  const TriMesh m = make_example("canopy", 10);
  const Topology t = build_topology(m);
  std::vector<int> all(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) all[v] = v;
  const EquilibriumResult r = equilibrium(m, t, all);
  EXPECT_LT((r.positions - m.V).cwiseAbs().maxCoeff(), 1e-12 * bbox_diagonal(m.V));
  EXPECT_LT(r.max_deviation, 1e-12);
}

TEST(Equilibrium, FlatDiskAnchoredOnItsBoundaryStaysFlat) {
  const TriMesh m = make_disk(10, 3.0);
  const Topology t = build_topology(m);
  const std::vector<int> b = boundary_vertices(t);
  for (bool fixed : {false, true})
    for (const auto& mo : both_models(m)) {
      const EquilibriumResult r = equilibrium(m, t, b, std::vector<char>(b.size(), fixed), mo);
      EXPECT_LT(r.positions.col(2).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT(r.residual, 1e-9);
      // Linear functions are harmonic for the cotangent Laplacian of a flat mesh; the
      // clamped obtuse weights of the ring mesh break that a little: small in-plane motion.
      EXPECT_LT(r.max_deviation, 1e-2);
    }
}

TEST(Equilibrium, CatenoidAnchoredOnItsCirclesBarelyMoves) {
  const TriMesh m = make_catenoid(64, 16);
  const Topology t = build_topology(m);
  const std::vector<int> b = boundary_vertices(t);
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  const EquilibriumResult r = equilibrium(m, t, b, std::vector<char>(b.size(), 1));
  EXPECT_LT(r.max_deviation, 0.01);
  EXPECT_LT(max_dev(m, r.positions), 0.01);
  EXPECT_LT(r.residual, 1e-9);
  // A cylinder (not minimal) anchored the same way pulls in: a real deviation.
  const TriMesh c = make_cylinder(64, 16, 1.0, 1.2);
  const Topology tc = build_topology(c);
  const std::vector<int> bc = boundary_vertices(tc);
  EXPECT_GT(equilibrium(c, tc, bc, std::vector<char>(bc.size(), 1)).max_deviation, 0.05);
}

// Held anchors (the editor's preview keeps a design's anchors where it held
// them): they stay at their given positions, the membrane between is in
// equilibrium, and with positive weights no vertex rises above the highest
// held one (maximum principle).
TEST(Equilibrium, HeldAnchorsStayWhereTheyAreHeld) {
  const TriMesh m = make_disk(10, 3.0);
  const Topology t = build_topology(m);
  const std::vector<int> b = boundary_vertices(t);
  const std::vector<char> fixed(b.size(), 1);
  // Held at their targets: as without held positions.
  const EquilibriumResult plain = equilibrium(m, t, b, fixed);
  EXPECT_LT((equilibrium(m, t, b, fixed, {}, m.V).positions - plain.positions).cwiseAbs().maxCoeff(), 1e-12);
  // Lifted: z = 0.4 x + 0.2 sin(3 atan2(y, x)) on the rim.
  Eigen::MatrixX3d held = m.V;
  for (int v : b) held(v, 2) = 0.4 * m.V(v, 0) + 0.2 * std::sin(3 * std::atan2(m.V(v, 1), m.V(v, 0)));
  const EquilibriumResult r = equilibrium(m, t, b, fixed, {}, held);
  double lo = 1e300, hi = -1e300;
  for (int v : b) {
    EXPECT_LT((r.positions.row(v) - held.row(v)).norm(), 1e-12) << v;
    lo = std::min(lo, held(v, 2)), hi = std::max(hi, held(v, 2));
  }
  EXPECT_LT(r.residual, 1e-9);
  EXPECT_GT(r.positions.col(2).maxCoeff(), 0.5 * hi) << "the membrane follows the lifted rim";
  EXPECT_LE(r.positions.col(2).maxCoeff(), hi + 1e-12);
  EXPECT_GE(r.positions.col(2).minCoeff(), lo - 1e-12);
  EXPECT_THROW(equilibrium(m, t, b, fixed, {}, Eigen::MatrixX3d::Zero(3, 3)), InvalidInputError);
}

TEST(Equilibrium, RejectsBadAnchors) {
  const TriMesh m = make_grid(3, 3);
  const Topology t = build_topology(m);
  EXPECT_THROW(equilibrium(m, t, {0, 0}), InvalidInputError);
  EXPECT_THROW(equilibrium(m, t, {99}), InvalidInputError);
  EXPECT_THROW(equilibrium(m, t, {}), InvalidInputError);  // nothing holds the membrane
}

// --- candidates and ground

TEST(AnchorCandidates, CornersAndEvenlySpacedSidePoints) {
  const TriMesh m = make_grid(40, 40, 10.0, 10.0);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  MembraneOptions o;
  o.anchor_spacing = 0.05;  // 0.707 m: every 3rd vertex (cells 0.25 m)
  const std::vector<int> c = anchor_candidates(m, t, L, o);
  std::vector<char> is_c(m.num_vertices(), 0);
  for (int v : c) is_c[v] = 1;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (L.corner_vertex[v]) {
      EXPECT_TRUE(is_c[v]) << v;
    }
  // Side length: boundary 40 + seams 20 = 60 m; about 60 / 0.707 = 85 points.
  EXPECT_GT(c.size(), 70u);
  EXPECT_LT(c.size(), 100u);
  // Every candidate is on a side; on the bottom boundary y = -5 consecutive ones are 0.5-1 m apart.
  std::vector<double> xs;
  for (int v : c) {
    const Vec3 p = m.vertex(v);
    EXPECT_TRUE(std::abs(std::abs(p.x()) - 5) < 1e-9 || std::abs(std::abs(p.y()) - 5) < 1e-9 ||
                std::abs(p.x()) < 1e-9 || std::abs(p.y()) < 1e-9);
    if (std::abs(p.y() + 5) < 1e-9) xs.push_back(p.x());
  }
  std::sort(xs.begin(), xs.end());
  for (size_t i = 1; i < xs.size(); ++i) {
    EXPECT_GE(xs[i] - xs[i - 1], 0.49);
    EXPECT_LE(xs[i] - xs[i - 1], 1.01);
  }
  // A closed boundary circle without corners still gets evenly spaced candidates.
  const TriMesh d = make_disk(12);
  const Topology td = build_topology(d);
  const auto cd = anchor_candidates(d, td, single_patch_layout(d, td), o);
  const double circumference = 2 * std::numbers::pi, spacing = 0.05 * bbox_diagonal(d.V);
  EXPECT_NEAR(static_cast<double>(cd.size()), circumference / spacing, 2.0);
}

TEST(GroundVertices, AutoPicksTheLowestBoundary) {
  const TriMesh m = make_example("vault", 12);  // half cylinder: the two long edges are on z = 0
  const Topology t = build_topology(m);
  MembraneOptions automatic;
  automatic.ground = GroundMode::Auto;
  const std::vector<int> g = ground_vertices(m, t, automatic);
  ASSERT_FALSE(g.empty());
  for (int v : g) EXPECT_LT(std::abs(m.V(v, 2)), 1e-9);
  int on_ground = 0;
  for (int v = 0; v < m.num_vertices(); ++v) on_ground += t.boundary_vertex[v] && std::abs(m.V(v, 2)) < 1e-9;
  EXPECT_EQ(static_cast<int>(g.size()), on_ground);
  MembraneOptions high;
  high.ground = GroundMode::Height;
  high.ground_height = 100.0;
  EXPECT_TRUE(ground_vertices(m, t, high).empty());
  EXPECT_TRUE(ground_vertices(m, t, {}).empty());
}

// --- anchor selection

namespace {

struct Instance {
  const char* name;
  int resolution;
  double spacing;
  double delta;
};

// Small instances with a quadrant layout on which CBC proves optimality in
// well under a second (the anchor problem gets hard fast: a 49-vertex sail at
// delta 5% already takes CBC ~15 s).
const Instance kSmall[] = {
    {"hypar", 6, 0.1, 0.03}, {"sail4", 6, 0.1, 0.03}, {"wave", 8, 0.1, 0.03},
    {"vault", 6, 0.1, 0.03}, {"hypar", 10, 0.15, 0.05},
};
// With edge cables the MILP's bound is much harder to prove (fewer anchors,
// weaker big-M relaxation: the same instances take CBC 1-30 s or more), so
// the cable runs use sparser candidates.
const Instance kSmallCable[] = {
    {"hypar", 6, 0.2, 0.03}, {"sail4", 6, 0.2, 0.03}, {"wave", 8, 0.2, 0.04},
    {"vault", 6, 0.2, 0.03}, {"hypar", 10, 0.25, 0.05},
};
// Larger instances (about 55-70 candidates) that the exact search proves in
// about a second or less; the fast answer is within 10% of the optimum there
// (issue #19's target).
// The last of each list: the exact search finds one anchor fewer than the
// fast answer (canopy 23 / 24, wave 12 / 13) and proves it (since the
// master's swaps and the rows in play: under 2 s in release).
const Instance kMedium[] = {{"hypar", 12, 0.05, 0.01},
                            {"canopy", 12, 0.05, 0.02},
                            {"wave", 12, 0.05, 0.02},
                            {"canopy", 12, 0.05, 0.03}};
const Instance kMediumCable[] = {{"hypar", 12, 0.05, 0.01},
                                  {"sail4", 12, 0.05, 0.03},
                                  {"canopy", 12, 0.05, 0.02},
                                  {"hypar", 12, 0.05, 0.02},
                                  {"wave", 12, 0.05, 0.03}};
const std::span<const Instance> kProven[] = {kSmall, kSmallCable, kMedium, kMediumCable};

}  // namespace

// The subset problem in its two forms (reduced_problem.cpp): the dual
// solve_subset and the primal solve_weighted agree, meet the equations of the
// membrane candidates, and are the minimum of their energy (the weighted one
// for solve_weighted: its gradient vanishes on the equilibrium manifold).
namespace {

// f(name, model, rp) for the reduced problems of four small examples
// (resolution 10, quadrant layout) with both edge models.
template <class F>
void for_each_small_reduced(F&& f) {
  for (const char* name : {"hypar", "sail4", "dome", "wave"}) {
    const TriMesh m = make_example(name, 10);
    const Topology t = build_topology(m);
    const Layout L = quadrant_layout(m, t);
    for (const auto& model : both_models(m)) {
      const MembraneOptions mo{.model = model};
      detail::ReducedProblem rp;
      detail::build_reduced(rp, m, t, L, anchor_candidates(m, t, L, mo), mo);
      f(name, model, rp);
    }
  }
}

// f(every, sel, dev) for the anchor sets of every 3rd and every 7th
// candidate of rp, with the deviations (#V) of their least squares.
template <class F>
void for_each_spaced_set(const detail::ReducedProblem& rp, F&& f) {
  for (const int every : {3, 7}) {
    std::vector<char> sel(rp.num_c(), 0);
    for (int c = 0; c < rp.num_c(); c += every) sel[c] = 1;
    f(every, sel, detail::all_deviations(rp, detail::solve_subset(rp, sel)));
  }
}

}  // namespace

TEST(ReducedProblem, TheDualAndThePrimalSubsetSolvesAgreeAndAreOptimal) {
  int checked = 0;
  for_each_small_reduced([&](const char* name, const MembraneModelOptions& model, const detail::ReducedProblem& rp) {
    const int nc = rp.num_c();
    ASSERT_GT(nc, 6) << name;
    for (const int every : {2, 3, 7}) {
      SCOPED_TRACE(std::string(name) + " " + model_name(model) + " every " + std::to_string(every));
      std::vector<char> sel(nc, 0);
      for (int c = 0; c < nc; c += every) sel[c] = 1;
      const Eigen::MatrixX3d dual = detail::solve_subset(rp, sel);
      const detail::SubsetSystem sys = detail::subset_system(rp, sel);
      const Eigen::MatrixX3d primal = detail::solve_weighted(rp, sys, {});
      EXPECT_LT((dual - primal).cwiseAbs().maxCoeff(), 1e-9);
      std::vector<int> U;
      for (int c = 0; c < nc; ++c)
        if (!sel[c]) U.push_back(c);
      const Eigen::MatrixX3d eq = rp.S(U, Eigen::all) * dual + rp.g(U, Eigen::all);
      EXPECT_LT(eq.cwiseAbs().maxCoeff(), 1e-9) << "the membrane candidates are in equilibrium";
      // Weights on a few candidates and other vertices; the gradient of the
      // weighted energy x^T Qw x - 2 qw^T x along the manifold (E^T) is zero.
      detail::EnergyWeights w{
          .cand = {0, nc / 2}, .cand_m = {3.0, 0.5}, .rest = {0, rp.num_n() / 3}, .rest_m = {2.0, 7.0}};
      Eigen::MatrixXd Qw = rp.Q;
      Eigen::MatrixX3d qw = rp.q;
      for (size_t k = 0; k < w.cand.size(); ++k) {
        Qw(w.cand[k], w.cand[k]) += w.cand_m[k];
        qw.row(w.cand[k]) += w.cand_m[k] * rp.TC.row(w.cand[k]);
      }
      for (size_t k = 0; k < w.rest.size(); ++k) {
        const Eigen::RowVectorXd br = rp.B.row(w.rest[k]);
        Qw += w.rest_m[k] * br.transpose() * br;
        qw += w.rest_m[k] * br.transpose() * (rp.TN.row(w.rest[k]) - rp.X0.row(w.rest[k]));
      }
      const Eigen::MatrixX3d xw = detail::solve_weighted(rp, sys, w);
      EXPECT_LT((rp.S(U, Eigen::all) * xw + rp.g(U, Eigen::all)).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LT((sys.E.transpose() * (Qw * xw - qw)).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_GT((sys.E.transpose() * (Qw * dual - qw)).cwiseAbs().maxCoeff(), 1e-6) << "the weights change the minimum";
      ++checked;
    }
  });
  EXPECT_EQ(checked, 24);
}

// A smaller subset's problem solved on a larger one's system, the dropped
// anchors' equations as constraints (subset_constraints, the fast search's
// repair during the pruning), has the same minimum as on its own system,
// weighted or not, and the dropped candidates are in equilibrium there.
TEST(ReducedProblem, ASmallerSubsetOnALargerOnesSystemHasTheSameMinimum) {
  int checked = 0, with_ground = 0;
  for (const char* name : {"hypar", "dome", "wave"}) {
    const TriMesh m = make_example(name, 10);
    const Topology t = build_topology(m);
    const Layout L = quadrant_layout(m, t);
    for (const auto& model : both_models(m))
      for (const GroundMode ground : {GroundMode::None, GroundMode::Auto}) {
        const MembraneOptions mo{.ground = ground, .model = model};
        detail::ReducedProblem rp;
        detail::build_reduced(rp, m, t, L, anchor_candidates(m, t, L, mo), mo);
        const int nc = rp.num_c();
        for (const int every : {3, 7}) {
          SCOPED_TRACE(std::string(name) + " " + model_name(model) + (rp.ground.empty() ? "" : " ground") + " every " +
                       std::to_string(every));
          std::vector<char> sel(nc, 0), larger(nc, 0);
          std::vector<int> dropped;
          for (int c = 0; c < nc; ++c) {
            sel[c] = c % every == 0;
            larger[c] = sel[c] || c % every == 1;
            if (larger[c] && !sel[c]) dropped.push_back(c);
          }
          const detail::SubsetSystem big = detail::subset_system(rp, larger);
          const detail::SubsetConstraints cons = detail::subset_constraints(rp, big, dropped);
          // With ground anchors the equations have a constant part (g, e0).
          if (!rp.ground.empty()) {
            EXPECT_GT(cons.d.cwiseAbs().maxCoeff(), 1e-9);
            ++with_ground;
          }
          const detail::SubsetSystem own = detail::subset_system(rp, sel);
          const detail::EnergyWeights w{
              .cand = {0, nc / 2}, .cand_m = {3.0, 0.5}, .rest = {0, rp.num_n() / 3}, .rest_m = {2.0, 7.0}};
          for (const auto& weights : {detail::EnergyWeights{}, w}) {
            const Eigen::MatrixX3d on_big = detail::solve_weighted(rp, big, weights, &cons);
            const Eigen::MatrixX3d on_own = detail::solve_weighted(rp, own, weights);
            EXPECT_LT((on_big - on_own).cwiseAbs().maxCoeff(), 1e-9);
            const Eigen::MatrixX3d eq = rp.S(dropped, Eigen::all) * on_big + rp.g(dropped, Eigen::all);
            EXPECT_LT(eq.cwiseAbs().maxCoeff(), 1e-9) << "the dropped candidates are in equilibrium";
            EXPECT_GT((detail::solve_weighted(rp, big, weights) - on_own).cwiseAbs().maxCoeff(), 1e-6)
                << "the larger subset alone has another minimum";
          }
          ++checked;
        }
      }
  }
  EXPECT_EQ(checked, 24);
  EXPECT_GE(with_ground, 6);
}

// The exact search's fast test (minimax_bound.cpp): a witness is an exact
// equilibrium within the radius; a proof's bound holds for every
// equilibrium of every set that leaves its support unanchored: the least
// squares and the best minimax positions of random such supersets never go
// below it. Both starts: every vertex in play, and the searches' start on
// the rows near the worst least-squares deviation (lawson_start), where
// the certificate is built on the rows of B of the vertices in play.
TEST(MinimaxBound, WitnessesHoldAndEveryCutIsValid) {
  int feasible = 0, infeasible = 0, supersets = 0;
  unsigned seed = 7;
  auto coin = [&seed] {
    seed = seed * 1103515245u + 12345u;
    return (seed >> 16) & 1u;
  };
  for_each_small_reduced([&](const char* name, const MembraneModelOptions& model, const detail::ReducedProblem& rp) {
    const int nc = rp.num_c();
    for_each_spaced_set(rp, [&](int every, const std::vector<char>& sel, const Eigen::VectorXd& ls_dev) {
      const double ls = ls_dev.maxCoeff();
      for (const double f : {0.5, 0.9, 0.97})
        for (const bool warm : {false, true}) {
          SCOPED_TRACE(std::string(name) + " " + model_name(model) + " every " + std::to_string(every) + " radius " +
                       std::to_string(f) + " of the least squares" + (warm ? ", rows in play" : ""));
          const double radius = f * ls;
          const detail::MinimaxBound b =
              warm ? detail::minimax_bound(rp, sel, radius, 300, detail::lawson_start(rp, ls_dev, radius))
                   : detail::minimax_bound(rp, sel, radius);
          EXPECT_LE(b.lower, b.upper * (1 + 1e-9));
          if (!warm) {
            EXPECT_LE(b.upper, ls * (1 + 1e-9)) << "Lawson starts from the least squares";
          }
          if (b.verdict == detail::MinimaxBound::Verdict::Feasible) {
            ++feasible;
            EXPECT_LE(detail::all_deviations(rp, b.x).maxCoeff(), radius);
            std::vector<int> U;
            for (int c = 0; c < nc; ++c)
              if (!sel[c]) U.push_back(c);
            EXPECT_LT((rp.S(U, Eigen::all) * b.x + rp.g(U, Eigen::all)).cwiseAbs().maxCoeff(), 1e-9);
          }
          if (b.verdict != detail::MinimaxBound::Verdict::Infeasible) continue;
          ++infeasible;
          EXPECT_GT(b.lower, radius);
          ASSERT_FALSE(b.support.empty());
          for (const int c : b.support) EXPECT_FALSE(sel[c]) << "the support is of membrane candidates";
          EXPECT_LT(b.support.size(), static_cast<size_t>(nc)) << "a cut smaller than the whole set";
          for (int trial = 0; trial < 4; ++trial) {
            std::vector<char> more(nc, 1);  // trial 0: every candidate but the support
            for (int c = 0; c < nc; ++c)
              if (trial > 0 && !sel[c]) more[c] = coin();
            for (const int c : b.support) more[c] = 0;
            const double ls_more = detail::all_deviations(rp, detail::solve_subset(rp, more)).maxCoeff();
            EXPECT_GE(ls_more, b.lower * (1 - 1e-9));
            const detail::MinimaxBound m2 = detail::minimax_bound(rp, more, b.lower * (1 - 1e-6));
            EXPECT_NE(m2.verdict, detail::MinimaxBound::Verdict::Feasible);
            EXPECT_GE(m2.upper, b.lower * (1 - 1e-9));
            ++supersets;
          }
        }
    });
  });
  std::printf("minimax_bound: %d feasible, %d infeasible (%d supersets checked)\n", feasible, infeasible, supersets);
  EXPECT_GE(feasible, 6);
  EXPECT_GE(infeasible, 16);
}

// A warm start with no vertex in play and every candidate an anchor: the
// normal equations are the anchors' own rows alone (their diagonal, no rank
// update; Eigen's product crashed without rows, as on tent with free
// edges). The vertices beyond the radius then join, and a witness still
// holds every vertex.
TEST(MinimaxBound, AnchorsAloneInPlayStillDecide) {
  int decided = 0;
  for_each_small_reduced([&](const char* name, const MembraneModelOptions& model, const detail::ReducedProblem& rp) {
    SCOPED_TRACE(std::string(name) + " " + model_name(model));
    const int nc = rp.num_c(), nn = rp.num_n();
    const std::vector<char> every(nc, 1);
    const detail::MinimaxBound cold = detail::minimax_bound(rp, every, 0.0);
    Eigen::VectorXd start = Eigen::VectorXd::Zero(nc + nn);
    start.head(nc).setOnes();
    const double radius = 1.5 * cold.upper;
    const detail::MinimaxBound b = detail::minimax_bound(rp, every, radius, 300, start);
    EXPECT_LE(b.lower, b.upper * (1 + 1e-9));
    ASSERT_EQ(b.verdict, detail::MinimaxBound::Verdict::Feasible) << "radius 1.5 times the cold start's best";
    EXPECT_LE(detail::all_deviations(rp, b.x).maxCoeff(), radius);
    ++decided;
  });
  EXPECT_GE(decided, 6);
}

// proof_only (a cut's member in the exact search): the same iterates as a
// full test until it gives up, so every verdict it reaches is the full
// test's (the same proof); it gives up on sets whose certificate's bound
// rises too slowly to pass the radius within the iterations, well before
// them.
TEST(MinimaxBound, ProofOnlyGivesUpEarlyAndDecidesAsTheFullTest) {
  int decided = 0, gave_up_early = 0, lost = 0, cases = 0;
  for_each_small_reduced([&](const char* name, const MembraneModelOptions& model, const detail::ReducedProblem& rp) {
    for_each_spaced_set(rp, [&](int every, const std::vector<char>& sel, const Eigen::VectorXd& ls_dev) {
      // Radii by bisection towards the minimax value (the full test's
      // verdict moves them): the last ones come slowly to a verdict or to
      // none.
      double lo = 0, hi = ls_dev.maxCoeff();
      for (int step = 0; step < 10; ++step) {
        const double radius = 0.5 * (lo + hi);
        SCOPED_TRACE(std::string(name) + " " + model_name(model) + " every " + std::to_string(every) + " step " +
                     std::to_string(step));
        const Eigen::VectorXd start = detail::lawson_start(rp, ls_dev, radius);
        const detail::MinimaxBound full = detail::minimax_bound(rp, sel, radius, 100, start);
        const detail::MinimaxBound quick =
            detail::minimax_bound(rp, sel, radius, 100, start, std::numeric_limits<double>::infinity(), true);
        ++cases;
        if (full.verdict == detail::MinimaxBound::Verdict::Infeasible) lo = radius;
        if (full.verdict == detail::MinimaxBound::Verdict::Feasible) hi = radius;
        EXPECT_LE(quick.iterations, full.iterations);
        if (quick.verdict != detail::MinimaxBound::Verdict::Unknown) {
          ++decided;
          EXPECT_EQ(quick.verdict, full.verdict);
          EXPECT_EQ(quick.iterations, full.iterations);
          EXPECT_EQ(quick.support, full.support);
          EXPECT_EQ(quick.lower, full.lower);
        } else {
          EXPECT_LE(quick.lower, radius);
          EXPECT_LE(quick.lower, full.lower) << "the same iterates, fewer of them";
          if (2 * quick.iterations <= full.iterations) ++gave_up_early;
          if (full.verdict != detail::MinimaxBound::Verdict::Unknown) ++lost;
        }
      }
    });
  });
  std::printf(
      "proof_only: %d of %d decided as the full test, %d given up in half its iterations or less, %d verdicts lost\n",
      decided, cases, gave_up_early, lost);
  EXPECT_GE(decided, cases / 4);
  EXPECT_GE(gave_up_early, 10);
}

namespace {

// The examples at resolution 12 in quadrant patches, with each edge model:
// f(name, mesh, model, solver).
template <class F>
void for_each_quadrant_solver(F&& f) {
  for (const char* name : {"hypar", "sail4", "dome", "wave", "canopy", "vault", "cone"}) {
    const TriMesh m = make_example(name, 12);
    const Topology t = build_topology(m);
    const Layout L = quadrant_layout(m, t);
    for (const auto& mo : both_models(m)) f(name, m, mo, MembraneSolver(m, t, L, {.model = mo}));
  }
}

}  // namespace

TEST(SolveMembrane, FeasibleResultsMeetDeltaMax) {
  int feasible = 0, total = 0;
  for_each_quadrant_solver(
      [&](const char* name, const TriMesh& m, const MembraneModelOptions& mo, const MembraneSolver& solver) {
        for (double delta : {0.01, 0.02, 0.04}) {
          const MembraneResult r = solver.solve({.delta_max = delta, .model = mo});
          ++total;
          ASSERT_EQ(r.positions.rows(), m.num_vertices());
          EXPECT_LT(r.residual, 1e-9) << name << " " << model_name(mo);
          EXPECT_EQ(r.patch_max_deviation.size(), 4u);
          EXPECT_NEAR(*std::max_element(r.patch_max_deviation.begin(), r.patch_max_deviation.end()), r.max_deviation,
                      1e-15);
          EXPECT_EQ(r.feasible, max_dev(m, r.positions) <= delta) << name << " " << delta << " " << model_name(mo);
          if (!r.feasible) continue;
          ++feasible;
          EXPECT_LE(max_dev(m, r.positions), delta) << name << " " << delta << " " << model_name(mo);
          EXPECT_LT(r.num_anchors(), r.num_candidates) << name << " " << delta << " " << model_name(mo);
        }
      });
  EXPECT_GE(feasible, total / 2);
}

namespace {

// The fast and the exact answer of an instance (quadrant layout; edge
// cables when cable).
struct FastAndExact {
  TriMesh mesh;
  MembraneModelOptions model;
  MembraneResult fast, exact;
};
FastAndExact solve_fast_and_exact(const Instance& in, bool cable) {
  FastAndExact r;
  r.mesh = make_example(in.name, in.resolution);
  const Topology t = build_topology(r.mesh);
  const Layout L = quadrant_layout(r.mesh, t);
  r.model = both_models(r.mesh)[cable ? 1 : 0];
  MembraneOptions o;
  o.delta_max = in.delta;
  o.anchor_spacing = in.spacing;
  o.model = r.model;
  // Far above the release times (under 2 s): the sanitizer build is 5-20x
  // slower (wave, cable edges, 3%: 21 s) and must prove them too, also
  // beside other tests.
  o.time_limit_s = 120;
  const MembraneSolver solver(r.mesh, t, L, o);
  r.fast = solver.solve(o);
  o.solver = AnchorSolver::Exact;
  r.exact = solver.solve(o);
  return r;
}

}  // namespace

TEST(SolveMembrane, FastIsCloseToExact) {
  int proven = 0;
  for (int set = 0; set < 4; ++set) {
    for (const Instance& in : kProven[set]) {
      const auto [m, mo, fast, exact] = solve_fast_and_exact(in, set % 2 == 1);
      ASSERT_TRUE(fast.feasible) << in.name << " " << model_name(mo);
      ASSERT_TRUE(exact.feasible) << in.name << " " << model_name(mo);
      proven += exact.stats.proven_optimal;
      EXPECT_LE(exact.stats.lower_bound, exact.num_anchors()) << in.name << " " << model_name(mo);
      EXPECT_LE(max_dev(m, fast.positions), in.delta) << in.name << " " << model_name(mo);
      EXPECT_LE(max_dev(m, exact.positions), in.delta) << in.name << " " << model_name(mo);
      EXPECT_LT(exact.residual, 1e-8) << in.name << " " << model_name(mo);
      EXPECT_LE(fast.num_anchors(), 1.1 * exact.num_anchors()) << in.name << " " << model_name(mo);
      EXPECT_LT(fast.num_anchors(), fast.num_candidates) << in.name << " " << model_name(mo);
      std::printf(
          "%-7s %-5s V=%3d C=%3d  fast %2d anchors (%.3fs, %d evals)  exact %2d >= %2d (%.3fs, %d masters, "
          "%d cuts, max dev %.5f)\n",
          in.name, model_name(mo), m.num_vertices(), fast.num_candidates, fast.num_anchors(), fast.stats.time_s,
          fast.stats.evaluations, exact.num_anchors(), exact.stats.lower_bound, exact.stats.time_s,
          exact.stats.iterations, exact.stats.bound_cuts, exact.max_deviation);
    }
  }
  // Every proof is checked by its own dual bound. With the minimax
  // certificates each of the 19 is proven in under 2 s (2 cores, Release).
  EXPECT_EQ(proven, 19);
}

// The exact search's primal step (exact_selection.cpp, primal_from): at
// each new bound, the fast search started from the master's solution. On
// the instances where the optimum is one anchor below the fast answer, the
// search proves it, every set it returns holds delta, and the primal step
// finds the optimum before a master proposes it on at least three (on all
// four in Release, with 2, 9, 6 and 53 masters). (Two earlier instances,
// wave at 8 with free edges and at 12 with cables, left this list when the
// fast search's triples reached their optima.)
TEST(SolveMembrane, ExactSearchStartsTheFastSearchFromTheMaster) {
  const std::pair<Instance, bool> below[] = {{{"vault", 6, 0.1, 0.03}, false},
                                             {{"canopy", 12, 0.05, 0.03}, false},
                                             {{"wave", 12, 0.1, 0.03}, true},
                                             {{"canopy", 10, 0.1, 0.05}, false}};
  int primal = 0;
  for (const auto& [in, cable] : below) {
    SCOPED_TRACE(std::string(in.name) + (cable ? " cable" : " free"));
    const TriMesh m = make_example(in.name, in.resolution);
    const Topology t = build_topology(m);
    const Layout L = quadrant_layout(m, t);
    MembraneOptions o;
    o.delta_max = in.delta;
    o.anchor_spacing = in.spacing;
    o.model = both_models(m)[cable ? 1 : 0];
    detail::ReducedProblem rp;
    detail::build_reduced(rp, m, t, L, anchor_candidates(m, t, L, o), o);
    const MembraneResult fast = detail::select_fast(rp, o);
    ASSERT_TRUE(fast.feasible);
    const std::vector<char> incumbent = detail::selection_of(rp, fast);
    const int fast_count = static_cast<int>(std::count(incumbent.begin(), incumbent.end(), 1));
    const detail::AnchorBound b = detail::bound_anchors(rp, o, incumbent, {.seconds = 120});
    ASSERT_FALSE(b.selection.empty());
    const int count = static_cast<int>(std::count(b.selection.begin(), b.selection.end(), 1));
    EXPECT_EQ(count, fast_count - 1);
    EXPECT_EQ(b.lower_bound, count) << "proven";
    EXPECT_FALSE(b.hit_limit);
    EXPECT_LE(detail::all_deviations(rp, b.positions).maxCoeff(), in.delta);
    primal += b.primal_sets;
    std::printf("%-6s %-5s fast %d, exact %d >= %d (%d masters, %d by the primal step)\n", in.name,
                cable ? "cable" : "free", fast_count, count, b.lower_bound, b.master_solves, b.primal_sets);
  }
  EXPECT_GE(primal, 3);
}

// Respacing the anchors along the boundary (fast_selection.cpp, respace):
// on these instances the fast answer had one anchor more than the proven
// optimum before (wave 23 / 22, canopy 14 / 13 and 11 / 10), with a run of
// anchors along an edge that fewer, evenly spaced, hold; now it is the
// optimum.
TEST(SolveMembrane, RespacingAlongTheEdgesReachesTheOptimum) {
  struct Case {
    Instance in;
    bool cable;
  };
  for (const Case& c : {Case{{"wave", 12, 0.05, 0.03}, false}, Case{{"canopy", 12, 0.05, 0.02}, true},
                        Case{{"canopy", 12, 0.05, 0.03}, true}}) {
    SCOPED_TRACE(std::string(c.in.name) + (c.cable ? " cable " : " free ") + std::to_string(c.in.delta));
    const auto [m, mo, fast, exact] = solve_fast_and_exact(c.in, c.cable);
    ASSERT_TRUE(fast.feasible);
    ASSERT_TRUE(exact.stats.proven_optimal);
    EXPECT_LE(max_dev(m, fast.positions), c.in.delta);
    EXPECT_LT(fast.residual, 1e-8);
    EXPECT_EQ(fast.num_anchors(), exact.num_anchors());
  }
}

// Three anchors replaced by two (fast_selection.cpp, merge_triples): on
// these instances the fast answer had one anchor more than the proven
// optimum before (wave with free edges 25 / 24, with cables 13 / 12); now
// it is the optimum.
TEST(SolveMembrane, MergingTriplesReachesTheOptimum) {
  for (const auto& [in, cable] : {std::pair<Instance, bool>{{"wave", 8, 0.1, 0.03}, false},
                                  std::pair<Instance, bool>{{"wave", 12, 0.05, 0.03}, true}}) {
    SCOPED_TRACE(std::string(in.name) + (cable ? " cable" : " free"));
    const auto [m, mo, fast, exact] = solve_fast_and_exact(in, cable);
    ASSERT_TRUE(fast.feasible);
    ASSERT_TRUE(exact.stats.proven_optimal);
    EXPECT_LE(max_dev(m, fast.positions), in.delta);
    EXPECT_LT(fast.residual, 1e-8);
    EXPECT_EQ(fast.num_anchors(), exact.num_anchors());
  }
}

// The fast solver's descent (MembraneOptions::descent_iterations) leaves an
// anchor out when minimax positions of the others still hold delta: never
// more anchors than without it, every result an exact equilibrium within
// delta, and fewer anchors in all.
TEST(SolveMembrane, DescentLetsAnchorsMoveAndNeedsFewer) {
  int with = 0, without = 0, rescued = 0, runs = 0, fewer = 0;
  for_each_quadrant_solver(
      [&](const char* name, const TriMesh& m, const MembraneModelOptions& mo, const MembraneSolver& solver) {
        for (const double delta : {0.015, 0.03}) {
          SCOPED_TRACE(std::string(name) + " " + model_name(mo) + " delta " + std::to_string(delta));
          MembraneOptions o{.delta_max = delta, .model = mo};
          const MembraneResult on = solver.solve(o);
          o.descent_iterations = 0;
          const MembraneResult off = solver.solve(o);
          if (off.feasible) {
            EXPECT_TRUE(on.feasible);
          }
          if (!on.feasible) continue;
          EXPECT_LE(max_dev(m, on.positions), delta);
          EXPECT_LT(on.residual, 1e-8);
          if (!off.feasible) {
            ++rescued;
            continue;
          }
          ++runs;
          EXPECT_LE(on.num_anchors(), off.num_anchors());
          with += on.num_anchors();
          without += off.num_anchors();
          fewer += on.num_anchors() < off.num_anchors();
        }
      });
  std::printf("descent: %d anchors over %d runs, %d without it (fewer in %d); %d runs feasible only with it\n", with,
              runs, without, fewer, rescued);
  // At the time of writing: 580 against 643, fewer in 19 of 24.
  EXPECT_GE(runs, 20);
  EXPECT_GE(fewer, 8);
  EXPECT_LT(with, 0.97 * without);
}

// The exact solver proves its count: the lower bound equals it. The fast
// solver's bound (bound_checks) is a valid bound: at most the proven optimum.
TEST(SolveMembrane, LowerBoundsAreProvenAndBelowEveryFeasibleCount) {
  const TriMesh m = make_example("sail4", 6);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  for (const auto& mo : both_models(m)) {
    MembraneOptions o;
    o.delta_max = 0.02;
    o.anchor_spacing = 0.06;
    o.model = mo;
    o.time_limit_s = 60;
    const MembraneSolver solver(m, t, L, o);
    const MembraneResult fast = solver.solve(o);
    EXPECT_EQ(fast.stats.lower_bound, 0) << "no bound without bound_checks";
    o.bound_checks = 30;
    const MembraneResult bounded = solver.solve(o);
    o.bound_checks = 0;
    o.solver = AnchorSolver::Exact;
    const MembraneResult exact = solver.solve(o);
    ASSERT_TRUE(fast.feasible && bounded.feasible && exact.feasible) << model_name(mo);
    ASSERT_TRUE(exact.stats.proven_optimal) << model_name(mo);
    EXPECT_EQ(exact.stats.lower_bound, exact.num_anchors()) << model_name(mo);
    EXPECT_GE(bounded.stats.lower_bound, 1) << model_name(mo);
    EXPECT_LE(bounded.stats.lower_bound, exact.num_anchors()) << model_name(mo);
    EXPECT_LE(exact.num_anchors(), fast.num_anchors()) << model_name(mo);
    EXPECT_LE(bounded.num_anchors(), fast.num_anchors()) << model_name(mo);
    EXPECT_LE(max_dev(m, exact.positions), o.delta_max) << model_name(mo);
    EXPECT_LT(exact.residual, 1e-8) << model_name(mo);
    std::printf("sail4 %s: C=%d fast %d, bound after 30 checks %d, exact %d (proven, %d cuts, %.2fs)\n",
                model_name(mo), exact.num_candidates, fast.num_anchors(), bounded.stats.lower_bound,
                exact.num_anchors(), exact.stats.bound_cuts, exact.stats.time_s);
  }
}

// Every cut of the exact search must be valid: no anchor set smaller than
// the proven bound may hold the membrane within delta. Checked against all
// subsets of the candidates on instances small enough to enumerate, with the
// least-squares positions (evaluate()): a least-squares feasible subset is
// feasible, so its size is at least the proven optimum.
TEST(SolveMembrane, NoSubsetBelowTheProvenBoundIsFeasible) {
  struct Case {
    const char* name;
    int resolution;
    double spacing, delta;
  };
  int proven = 0, tight = 0;
  for (const Case& cs : {Case{"sail4", 6, 0.3, 0.05}, Case{"hypar", 6, 0.3, 0.04}, Case{"wave", 8, 0.3, 0.06},
                         Case{"dome", 6, 0.3, 0.08}}) {
    const TriMesh m = make_example(cs.name, cs.resolution);
    const Topology t = build_topology(m);
    const Layout L = quadrant_layout(m, t);
    for (const auto& mo : both_models(m)) {
      MembraneOptions o{.delta_max = cs.delta, .anchor_spacing = cs.spacing, .model = mo};
      o.solver = AnchorSolver::Exact;
      o.time_limit_s = 10;
      const MembraneSolver solver(m, t, L, o);
      const std::vector<int>& cand = solver.candidates();
      const int nc = static_cast<int>(cand.size());
      ASSERT_LE(nc, 16) << cs.name << " " << model_name(mo);
      const MembraneResult exact = solver.solve(o);
      // The smallest least-squares feasible subset, by enumeration.
      int smallest = nc + 1;
      for (unsigned mask = 0; mask < (1u << nc); ++mask) {
        const int size = std::popcount(mask);
        if (size >= smallest) continue;
        std::vector<int> subset;
        for (int c = 0; c < nc; ++c)
          if (mask & (1u << c)) subset.push_back(cand[c]);
        if (subset.empty()) continue;
        if (solver.evaluate(subset, o).max_deviation <= cs.delta) smallest = size;
      }
      const int ground = static_cast<int>(solver.ground().size());
      std::printf("%-6s %-5s C=%2d exact %2d (feasible %d, max dev %.5f, bound %2d, proven %d), least-squares "
                  "optimum %2d\n",
                  cs.name, model_name(mo), nc, exact.num_anchors() - ground, exact.feasible,
                  max_dev(m, exact.positions), exact.stats.lower_bound - ground, exact.stats.proven_optimal, smallest);
      EXPECT_LE(exact.stats.lower_bound - ground, smallest) << cs.name << " " << model_name(mo);
      if (exact.stats.proven_infeasible) {
        ++proven;
        EXPECT_EQ(smallest, nc + 1) << cs.name << " " << model_name(mo);
      }
      if (!exact.stats.proven_optimal) continue;
      ++proven;
      EXPECT_LE(exact.num_anchors() - ground, smallest) << cs.name << " " << model_name(mo);
      EXPECT_LE(max_dev(m, exact.positions), cs.delta * (1 + 1e-9)) << cs.name << " " << model_name(mo);
      tight += exact.num_anchors() - ground == smallest;
    }
  }
  EXPECT_GE(proven, 6);
  EXPECT_GE(tight, 1);  // the enumeration finds the optimum on some: the test can tell
}

TEST(SolveMembrane, Deterministic) {
  const TriMesh m = make_example("canopy", 14);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  for (const auto& mo : both_models(m)) {
    const MembraneResult a = solve_membrane(m, t, L, {.model = mo}), b = solve_membrane(m, t, L, {.model = mo});
    ASSERT_EQ(a.num_anchors(), b.num_anchors());
    for (int k = 0; k < a.num_anchors(); ++k) EXPECT_EQ(a.anchors[k].vertex, b.anchors[k].vertex);
    EXPECT_EQ((a.positions - b.positions).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(SolveMembrane, DoesNotDependOnUnitsOrPlacement) {
  const TriMesh m = make_example("sail4", 12);
  const TriMesh s = map_vertices(m, [](const Vec3& p) { return Vec3(1000 * p + Vec3(5e4, -3e4, 200)); });
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  for (const auto& mo : both_models(m)) {
    // T/p is a length: it scales with the mesh.
    MembraneModelOptions scaled = mo;
    scaled.cable_tension *= 1000;
    const MembraneResult a = solve_membrane(m, t, L, {.model = mo}), b = solve_membrane(s, t, L, {.model = scaled});
    ASSERT_EQ(a.num_anchors(), b.num_anchors()) << model_name(mo);
    for (int k = 0; k < a.num_anchors(); ++k) EXPECT_EQ(a.anchors[k].vertex, b.anchors[k].vertex);
    EXPECT_NEAR(a.max_deviation, b.max_deviation, 1e-9);
  }
}

TEST(SolveMembrane, SynclasticDomeWithBoundaryCandidatesOnlyIsInfeasible) {
  const TriMesh m = make_example("dome", 10);
  const Topology t = build_topology(m);
  const Layout L = single_patch_layout(m, t);
  // Edge cables do not change that: they hold the boundary, the interior still sags.
  for (const auto& mo : both_models(m))
    for (AnchorSolver s : {AnchorSolver::Fast, AnchorSolver::Exact}) {
      const MembraneResult r =
          solve_membrane(m, t, L, {.delta_max = 0.01, .solver = s, .anchor_spacing = 0.1, .model = mo});
      EXPECT_FALSE(r.feasible);
      ASSERT_EQ(r.patch_max_deviation.size(), 1u);
      EXPECT_GT(r.patch_max_deviation[0], 0.01);
      EXPECT_GT(max_dev(m, r.positions), 0.01);
    }
}

// When every candidate as an anchor is still beyond delta, the fast solver
// says so at once (a few evaluations, not one per candidate) and returns
// that best case: every candidate an anchor, its deviation per patch.
TEST(MembraneSolver, HopelessDeltaEndsAtOnceWithEveryCandidate) {
  const TriMesh m = make_example("dome", 16);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  for (const auto& mo : both_models(m)) {
    MembraneOptions o{.delta_max = 0.002, .model = mo};
    const MembraneSolver solver(m, t, L, o);
    const int nc = static_cast<int>(solver.candidates().size());
    ASSERT_GT(nc, 20);
    const MembraneResult every = solver.evaluate(solver.candidates(), o);
    ASSERT_GT(every.max_deviation, 0.002) << model_name(mo);
    const MembraneResult r = solver.solve(o);
    EXPECT_FALSE(r.feasible);
    EXPECT_EQ(r.num_anchors(), nc);
    EXPECT_LT(r.stats.evaluations, nc / 4) << model_name(mo);
    EXPECT_NEAR(r.max_deviation, max_dev(m, r.positions), 1e-12);
    EXPECT_LE(r.max_deviation, every.max_deviation * (1 + 1e-9));  // the repair may only lower it
    for (double d : r.patch_max_deviation) EXPECT_LE(d, r.max_deviation * (1 + 1e-12));
  }
}

TEST(SolveMembrane, GroundAnchorsStayAtTheirTargets) {
  const TriMesh m = make_example("vault", 16);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  for (const auto& mo : both_models(m)) {
    MembraneOptions o;
    o.delta_max = 0.03;
    o.ground = GroundMode::Auto;
    o.model = mo;
    const MembraneResult r = solve_membrane(m, t, L, o);
    EXPECT_LT(r.residual, 1e-9) << model_name(mo);
    const std::vector<int> g = ground_vertices(m, t, o);
    int fixed = 0;
    for (const Anchor& a : r.anchors)
      if (a.kind == AnchorKind::Fixed) {
        ++fixed;
        EXPECT_EQ((a.position - m.vertex(a.vertex)).norm(), 0.0);
      }
    EXPECT_EQ(fixed, static_cast<int>(g.size()));
    if (r.feasible) {
      EXPECT_LE(max_dev(m, r.positions), 0.03);
    }
    // Anchor forces are the membrane's pull: they balance the membrane vertices (sum of all forces is zero).
    Vec3 total = Vec3::Zero();
    for (const Anchor& a : r.anchors) total += a.force;
    EXPECT_LT(total.norm(), 1e-9 * bbox_diagonal(m.V));
  }
}

TEST(MembraneSolver, ResolvingWithAnotherDeltaReusesTheReduction) {
  const TriMesh m = make_example("hypar", 12);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  const MembraneSolver solver(m, t, L);
  // All candidates anchored is a feasible subset whenever its own deviation is
  // below delta, so the search must then end feasible.
  const double all_dev = solver.evaluate(solver.candidates(), {}).max_deviation;
  int prev = 0, solved = 0;
  for (double delta : {0.08, 0.04, 0.02, 0.01, 0.005}) {
    const MembraneResult r = solver.solve({.delta_max = delta});
    if (delta >= all_dev) {
      ASSERT_TRUE(r.feasible) << delta;
    }
    if (!r.feasible) continue;
    ++solved;
    EXPECT_LE(max_dev(m, r.positions), delta);
    EXPECT_GE(r.num_anchors() + 2, prev) << delta;  // tighter bounds need (about) as many anchors or more
    prev = r.num_anchors();
  }
  EXPECT_GE(solved, 3);
  // evaluate(): an explicit subset reproduces its own least-squares solution.
  const MembraneResult all = solver.evaluate(solver.candidates(), {});
  EXPECT_LT(all.residual, 1e-9);
  EXPECT_EQ(all.num_anchors(), static_cast<int>(solver.candidates().size()));
}

// Symmetry: the candidates are closed under the mirror maps and both solvers
// decide each orbit at once, so the anchor set maps onto itself.
TEST(SolveMembrane, SymmetricAnchorsMapOntoThemselves) {
  const TriMesh raw = make_example("vault", 6);
  const SymmetricMesh sm = make_symmetric(raw, {{Vec3::UnitX(), 0.0}, {Vec3::UnitY(), 0.0}});
  const TriMesh& m = sm.mesh;
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  MembraneOptions o;
  o.delta_max = 0.03;
  o.anchor_spacing = 0.1;
  o.symmetry = std::make_shared<const SymmetryGroup>(sm.group);
  o.time_limit_s = 5;
  const MembraneSolver solver(m, t, L, o);
  for (const int c : solver.candidates())
    for (const auto& g : sm.group.elements)
      EXPECT_TRUE(std::binary_search(solver.candidates().begin(), solver.candidates().end(), g.vertex[c]));
  for (AnchorSolver s : {AnchorSolver::Fast, AnchorSolver::Exact}) {
    o.solver = s;
    const MembraneResult r = solver.solve(o);
    ASSERT_TRUE(r.feasible);
    if (s == AnchorSolver::Exact) {
      // Proven with the minimax certificates (minimax_bound.cpp) well within
      // the 5 s; a count of whole orbits.
      EXPECT_TRUE(r.stats.proven_optimal);
      EXPECT_EQ(r.stats.lower_bound, r.num_anchors());
    }
    std::vector<char> anchor(m.num_vertices(), 0);
    for (const Anchor& a : r.anchors) anchor[a.vertex] = 1;
    for (const Anchor& a : r.anchors)
      for (const auto& g : sm.group.elements) EXPECT_TRUE(anchor[g.vertex[a.vertex]]) << "anchor " << a.vertex;
    // A symmetric problem with symmetric anchors has a symmetric equilibrium.
    EXPECT_LT(sm.group.asymmetry(r.positions), 1e-8);
    EXPECT_LE(max_dev(m, r.positions), o.delta_max);
  }
}

// w_anchor acts (paper eq. 3): a smaller cost per anchor buys a membrane
// closer to the target with more anchors; a larger one never gives more
// anchors nor a smaller E_approx.
TEST(SolveMembrane, WAnchorTradesAnchorsForDeviation) {
  const TriMesh m = make_example("hypar", 12);
  const Topology t = build_topology(m);
  const Layout L = quadrant_layout(m, t);
  MembraneOptions o;
  o.delta_max = 0.04;
  o.anchor_spacing = 0.1;
  const MembraneSolver solver(m, t, L, o);
  int last_anchors = -1;
  double last_energy = -1;
  for (const double w : {1e-6, 1e-4, 1e-2, 10.0}) {
    o.w_anchor = w;
    const MembraneResult r = solver.solve(o);
    ASSERT_TRUE(r.feasible) << w;
    const double energy = r.objective - w * r.num_anchors();  // E_approx
    if (last_anchors >= 0) {
      EXPECT_LE(r.num_anchors(), last_anchors) << "w_anchor " << w;
      EXPECT_GE(energy, last_energy * (1 - 1e-9)) << "w_anchor " << w;
    }
    std::printf("w_anchor %-7g %2d anchors, E_approx %.3e\n", w, r.num_anchors(), energy);
    if (last_anchors < 0) last_anchors = r.num_anchors(), last_energy = energy;
    else last_anchors = r.num_anchors(), last_energy = energy;
  }
  // The extremes differ: the smallest cost adds anchors the default does not.
  o.w_anchor = 1e-6;
  const MembraneResult many = solver.solve(o);
  o.w_anchor = 10.0;
  const MembraneResult few = solver.solve(o);
  EXPECT_GT(many.num_anchors(), few.num_anchors());
  EXPECT_LT(many.objective - 1e-6 * many.num_anchors(), few.objective - 10.0 * few.num_anchors());
}
