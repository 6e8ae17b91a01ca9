// Supports (paper 6.1, eq. 6): poles, ropes, ground anchors and their outputs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <array>
#include <cstdio>
#include <limits>
#include <numbers>

#include <algorithm>
#include <cmath>
#include <random>
#include <memory>
#include <set>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/membrane/membrane_model.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/support/support_files.hpp"
#include "velum/mesh/symmetry.hpp"
#include "velum/support/supports.hpp"

using namespace velum;

namespace {

/// A membrane in equilibrium and its anchors (forces from the equilibrium).
struct Scene {
  TriMesh membrane;
  std::vector<Anchor> anchors;
};

/// Equilibrium of `target` with the given free and fixed anchor vertices; the
/// membrane is the equilibrium surface, forces as Anchor::force.
Scene make_scene(const TriMesh& target, const std::vector<int>& free_v, const std::vector<int>& fixed_v) {
  const Topology topo = build_topology(target);
  std::vector<int> all = fixed_v;
  all.insert(all.end(), free_v.begin(), free_v.end());
  std::vector<char> fixed(all.size(), 0);
  std::fill(fixed.begin(), fixed.begin() + fixed_v.size(), 1);
  const EquilibriumResult eq = equilibrium(target, topo, all, fixed);
  Scene s;
  s.membrane = target;
  s.membrane.V = eq.positions;
  for (size_t k = 0; k < all.size(); ++k) {
    Anchor a;
    a.vertex = all[k];
    a.position = eq.positions.row(all[k]).transpose();
    a.kind = fixed[k] ? AnchorKind::Fixed : AnchorKind::Free;
    a.force = eq.anchor_forces[k];
    s.anchors.push_back(a);
  }
  return s;
}

/// The cone tent (around = 40 at resolution 12, C4-symmetric): rim on the
/// ground (fixed), every other vertex of the high inner ring a free anchor.
Scene cone_scene() {
  const TriMesh m = make_example("cone", 12);
  const Topology t = build_topology(m);
  EXPECT_EQ(t.boundary_loops.size(), 2u);
  std::vector<int> rim, ring;
  for (const auto& loop : t.boundary_loops) {
    const bool high = m.V(loop[0], 2) > 1.0;
    std::vector<int> sorted = loop;
    std::sort(sorted.begin(), sorted.end());
    for (size_t k = 0; k < sorted.size(); ++k) {
      if (!high) rim.push_back(sorted[k]);
      else if (k % 2 == 0) ring.push_back(sorted[k]);
    }
  }
  return make_scene(m, ring, rim);
}

/// The dome (spherical cap, rim on the ground and fixed) with 7 interior
/// anchors: the apex and six vertices at mid radius, about 2 apart. The
/// membrane pulls them down; only ropes from opposite poles can lift them.
Scene dome_scene() {
  const TriMesh m = make_example("dome", 8);
  const Topology t = build_topology(m);
  std::vector<int> free_v;
  std::vector<Vec3> picked;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (t.boundary_vertex[v]) continue;
    const Vec3 p = m.vertex(v);
    const double r = p.head<2>().norm();
    if (r > 0.1 && (r < 1.8 || r > 2.6)) continue;
    bool far = true;
    for (const Vec3& q : picked) far = far && (q - p).norm() > 1.9;
    if (far) {
      picked.push_back(p);
      free_v.push_back(v);
    }
  }
  EXPECT_GE(free_v.size(), 5u);
  return make_scene(m, free_v, t.boundary_loops.at(0));
}

void expect_consistent(const SupportResult& r, const TriMesh& membrane, const SupportOptions& o,
                       const std::string& what) {
  SCOPED_TRACE(what);
  const DistanceQuery q(membrane);
  const Vec3 lo = membrane.V.colwise().minCoeff(), hi = membrane.V.colwise().maxCoeff();
  const double trim = o.trim * (hi - lo).norm();
  for (const auto& rope : r.ropes) {
    EXPECT_GT(rope.tension, 0);
    EXPECT_TRUE(rope.interval.contains(rope.height));
    EXPECT_GT(rope.height, 0);
    EXPECT_LE(rope.height, r.max_height + 1e-12);
    // the same interval from a fresh clearance computation
    const SupportPole& p = r.poles.at(rope.pole);
    const auto ivs = rope_height_intervals(q, rope.start, p.foot.head<2>(), r.ground_z, r.max_height,
                                           o.height_samples, trim);
    // (its top cut at the pole's clear height)
    bool found = false;
    for (const auto& iv : ivs)
      found = found || (std::abs(iv.low - rope.interval.low) < 1e-12 && rope.interval.high <= iv.high + 1e-12);
    EXPECT_TRUE(found);
    if (!p.centre) {
      EXPECT_LE(rope.interval.high, p.clear_height + 1e-12);
    }
    // the rope clears the membrane (trimmed at the anchor only)
    const Vec3 d = (rope.end - rope.start).normalized();
    EXPECT_FALSE(q.segment_intersects(rope.start + trim * d, rope.end));
    EXPECT_NEAR((rope.end - p.foot).head<2>().norm(), 0, 1e-12);
    EXPECT_NEAR(rope.end.z() - r.ground_z, rope.height, 1e-9);
    EXPECT_LE(rope.height, p.height + 1e-12);
  }
  // No boundary pole pierces the membrane: its vertical segment from the
  // ground to its top, away from its own vertex, is clear.
  for (const auto& p : r.poles) {
    if (p.centre || p.height <= 0) continue;
    EXPECT_LE(p.height, p.clear_height + 1e-12);
    const Vec3 own = membrane.vertex(p.vertex), top = p.foot + Vec3(0, 0, p.height);
    const double below = own.z() - trim, above = own.z() + trim;
    if (below > p.foot.z()) {
      EXPECT_FALSE(q.segment_intersects(p.foot, Vec3(p.foot.x(), p.foot.y(), std::min(below, top.z()))))
          << "pole at vertex " << p.vertex;
    }
    if (top.z() > above) {
      EXPECT_FALSE(q.segment_intersects(Vec3(p.foot.x(), p.foot.y(), above), top)) << "pole at vertex " << p.vertex;
    }
  }
  int rope_anchors = 0, ground = 0, pillars = 0;
  for (size_t i = 0; i < r.anchors.size(); ++i) {
    const AnchorSupport& a = r.anchors[i];
    EXPECT_GE(a.residual_ratio + 1e-12, a.best_residual_ratio);
    if (a.kind == SupportKind::Rope) {
      ++rope_anchors;
      EXPECT_LE(a.residual_ratio, o.residual + 1e-9);
      EXPECT_LE(static_cast<int>(a.ropes.size()), o.max_ropes);
      Vec3 sum = Vec3::Zero();
      for (int k : a.ropes) {
        EXPECT_EQ(r.ropes[k].anchor, static_cast<int>(i));
        sum += r.ropes[k].tension * r.ropes[k].direction;
      }
      EXPECT_LT((sum + a.force - a.residual).norm(), 1e-9 * (1 + a.force.norm()));
    } else {
      (a.kind == SupportKind::Pillar ? pillars : ground)++;
      EXPECT_TRUE(a.ropes.empty());
      EXPECT_LT((a.ground_force + a.force).norm(), 1e-12 * (1 + a.force.norm()));
    }
  }
  EXPECT_EQ(rope_anchors, r.num_rope_anchors);
  EXPECT_EQ(ground, r.num_ground);
  EXPECT_EQ(pillars, r.num_pillars);
}

/// Anchors that the ropes left above the threshold (those held by the ground from the start excluded).
std::set<int> unbalanced(const SupportResult& r, double thr) {
  std::set<int> s;
  for (size_t i = 0; i < r.anchors.size(); ++i)
    if (!r.anchors[i].on_ground && r.anchors[i].residual_ratio > thr) s.insert(static_cast<int>(i));
  return s;
}
/// Anchors marked ground-fixed (Ground or Pillar) by the support stage.
std::set<int> ground_fixed(const SupportResult& r) {
  std::set<int> s;
  for (size_t i = 0; i < r.anchors.size(); ++i)
    if (!r.anchors[i].on_ground && r.anchors[i].kind != SupportKind::Rope) s.insert(static_cast<int>(i));
  return s;
}

std::vector<int> pole_vertices(const SupportResult& r) {
  std::vector<int> v;
  for (const auto& p : r.poles) v.push_back(p.vertex);
  return v;
}

}  // namespace

TEST(Nnls3, MatchesBruteForceOverSubsets) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 7;
    Eigen::Matrix3Xd A(3, n);
    for (int j = 0; j < n; ++j) A.col(j) = Vec3(N(rng), N(rng), N(rng));
    const Vec3 b(N(rng), N(rng), N(rng));
    Eigen::VectorXd x;
    const double r = nnls3(A, b, x);
    ASSERT_EQ(x.size(), n);
    EXPECT_GE(x.minCoeff(), 0);
    EXPECT_NEAR(r, (A * x - b).norm(), 1e-12);
    // brute force: every subset, unconstrained least squares, keep the non-negative ones
    double best = b.norm();
    for (int mask = 1; mask < (1 << n); ++mask) {
      std::vector<int> idx;
      for (int j = 0; j < n; ++j)
        if (mask >> j & 1) idx.push_back(j);
      if (idx.size() > 3) continue;
      Eigen::Matrix3Xd S(3, idx.size());
      for (size_t k = 0; k < idx.size(); ++k) S.col(k) = A.col(idx[k]);
      const Eigen::VectorXd t = S.colPivHouseholderQr().solve(b);
      if (t.minCoeff() >= 0) best = std::min(best, (S * t - b).norm());
    }
    EXPECT_NEAR(r, best, 1e-9) << "trial " << trial;
  }
}

TEST(RopeIntervals, SortedDisjointAndClear) {
  const Scene s = cone_scene();
  const DistanceQuery q(s.membrane);
  int nonempty = 0, blocked = 0;
  for (const auto& a : s.anchors) {
    if (a.kind != AnchorKind::Free) continue;
    for (const Vec2& foot : {Vec2(0, 0), Vec2(5, 0), Vec2(-5, 0), Vec2(0, 4.99)}) {
      const auto ivs = rope_height_intervals(q, a.position, foot, 0.0, 4.0, 40, 1e-3);
      nonempty += !ivs.empty();
      for (size_t k = 0; k < ivs.size(); ++k) {
        EXPECT_LE(ivs[k].low, ivs[k].high);
        EXPECT_GT(ivs[k].low, 0);
        EXPECT_LE(ivs[k].high, 4.0 + 1e-12);
        if (k > 0) {
          EXPECT_GT(ivs[k].low, ivs[k - 1].high);
        }
        for (double h : {ivs[k].low, ivs[k].high}) {
          const Vec3 end(foot.x(), foot.y(), h);
          const Vec3 d = (end - a.position).normalized();
          EXPECT_FALSE(q.segment_intersects(a.position + 1e-3 * d, end));
        }
      }
      // a rope to a rim pole at ground level runs under the high ring's membrane: blocked
      const Vec3 low_end(foot.x(), foot.y(), 0.1);
      if (foot.norm() > 4) blocked += q.segment_intersects(a.position + 1e-3 * (low_end - a.position).normalized(), low_end);
    }
  }
  EXPECT_GT(nonempty, 0);
  EXPECT_GT(blocked, 0);
}

TEST(Supports, ConeRingOnACentrePoleOnly) {
  // The ring's hoop pulls its anchors slightly inward, so their reaction points
  // up and a little outward: a centre pole (all ropes pull inward) leaves at
  // least the radial part of the force unbalanced.
  const Scene s = cone_scene();
  SupportOptions o;
  o.centre_pole = true;
  o.max_poles = 0;
  o.max_height = 6.0;
  std::vector<double> radial_ratio(s.anchors.size(), 0);
  for (size_t i = 0; i < s.anchors.size(); ++i) {
    const Vec3 f = s.anchors[i].force;
    const Vec2 radial = s.anchors[i].position.head<2>().normalized();
    radial_ratio[i] = std::abs(f.head<2>().dot(radial)) / f.norm();
    if (s.anchors[i].kind == AnchorKind::Free) {
      EXPECT_LT(f.z(), -0.9 * f.norm());
      EXPECT_LT(f.head<2>().dot(radial), 0);
    }
  }
  for (const double thr : {0.1, 0.5}) {
    o.residual = thr;
    const SupportResult r = design_supports(s.membrane, s.anchors, o);
    expect_consistent(r, s.membrane, o, "threshold " + std::to_string(thr));
    ASSERT_EQ(r.poles.size(), 1u);
    EXPECT_TRUE(r.poles[0].centre);
    EXPECT_NEAR(r.poles[0].foot.head<2>().norm(), 0, 1e-9);  // centroid of a symmetric ring
    EXPECT_NEAR(r.ground_z, 0, 1e-12);
    int free_anchors = 0;
    int pillars = 0;
    for (size_t i = 0; i < s.anchors.size(); ++i) {
      const AnchorSupport& a = r.anchors[i];
      pillars += a.kind == SupportKind::Pillar;
      if (s.anchors[i].kind == AnchorKind::Fixed) {
        EXPECT_EQ(a.kind, SupportKind::Ground);
        EXPECT_TRUE(a.on_ground);
        continue;
      }
      ++free_anchors;
      EXPECT_GE(a.best_residual_ratio, radial_ratio[i] - 1e-9);
      // every rope pulls inward, the steepest (to the top, z = 6) comes closest to the reaction
      const Vec3 g = -a.force.normalized();
      const Vec3 d_top = (Vec3(0, 0, 6) - a.position).normalized();
      EXPECT_NEAR(a.best_residual_ratio, g.cross(d_top).norm(), 1e-9);
      if (a.best_residual_ratio > thr) {
        EXPECT_EQ(a.kind, SupportKind::Pillar);  // the reaction is within 30 degrees of +z
      } else {
        EXPECT_EQ(a.kind, SupportKind::Rope);
        ASSERT_EQ(a.ropes.size(), 1u);  // a second rope on the same pole cannot do better
        EXPECT_NEAR(r.ropes[a.ropes[0]].height, 6.0, 1e-12);
      }
    }
    EXPECT_EQ(free_anchors, 20);
    EXPECT_EQ(pillars, thr < 0.2 ? 20 : 0);
    EXPECT_EQ(r.poles[0].num_ropes, static_cast<int>(r.ropes.size()));
  }
}

TEST(Supports, SymmetricTentGivesSymmetricRopes) {
  const Scene s = cone_scene();
  // four rim poles at 0, 90, 180, 270 degrees
  std::vector<int> poles;
  const Topology t = build_topology(s.membrane);
  for (const Vec2& dir : {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)}) {
    int best = -1;
    double bd = 1e9;
    for (int v = 0; v < s.membrane.num_vertices(); ++v) {
      if (!t.boundary_vertex[v]) continue;
      const double d = (s.membrane.V.row(v).head<2>().transpose() - 5 * dir).norm();
      if (d < bd) bd = d, best = v;
    }
    ASSERT_LT(bd, 1e-6);
    poles.push_back(best);
  }
  for (const bool centre : {false, true}) {
    SupportOptions o;
    o.poles = poles;
    o.max_poles = 4;
    o.centre_pole = centre;
    o.max_height = 6.0;
    const SupportResult r = design_supports(s.membrane, s.anchors, o);
    expect_consistent(r, s.membrane, o, centre ? "4 poles + centre" : "4 poles");
    ASSERT_EQ(r.poles.size(), centre ? 5u : 4u);
    // rotating by 90 degrees maps every anchor to an anchor with the same ropes (up to mirror ties)
    auto rot = [](const Vec3& p) { return Vec3(-p.y(), p.x(), p.z()); };
    int checked = 0;
    for (size_t i = 0; i < s.anchors.size(); ++i) {
      if (s.anchors[i].kind != AnchorKind::Free) continue;
      int j = -1;
      for (size_t k = 0; k < s.anchors.size(); ++k)
        if ((s.anchors[k].position - rot(s.anchors[i].position)).norm() < 1e-6) j = static_cast<int>(k);
      ASSERT_GE(j, 0);
      const AnchorSupport &a = r.anchors[i], &b = r.anchors[j];
      EXPECT_EQ(a.kind, b.kind);
      EXPECT_NEAR(a.force.norm(), b.force.norm(), 1e-9 * a.force.norm());
      EXPECT_NEAR(a.residual_ratio, b.residual_ratio, 1e-6);
      ASSERT_EQ(a.ropes.size(), b.ropes.size());
      auto signature = [&](const AnchorSupport& x) {
        std::vector<std::array<double, 3>> sig;  // tension, height, |angle| between rope and anchor azimuth
        for (int k : x.ropes) {
          const SupportRope& rp = r.ropes[k];
          const Vec2 radial = x.position.head<2>().normalized();
          Vec2 horiz = rp.direction.head<2>();
          const double ang = horiz.norm() < 1e-9 ? 0.0 : std::abs(std::atan2(radial.x() * horiz.y() - radial.y() * horiz.x(), radial.dot(horiz)));
          sig.push_back({rp.tension, rp.height, ang});
        }
        std::sort(sig.begin(), sig.end());
        return sig;
      };
      const auto sa = signature(a), sb = signature(b);
      for (size_t k = 0; k < sa.size(); ++k) {
        EXPECT_NEAR(sa[k][0], sb[k][0], 1e-6 * (1 + sa[k][0]));
        EXPECT_NEAR(sa[k][1], sb[k][1], 1e-9);
        EXPECT_NEAR(sa[k][2], sb[k][2], 1e-6);
      }
      ++checked;
    }
    EXPECT_EQ(checked, 20);
    // the four rim poles carry the same number of ropes
    std::vector<int> counts;
    for (const auto& p : r.poles)
      if (!p.centre) counts.push_back(p.num_ropes);
    EXPECT_EQ(*std::min_element(counts.begin(), counts.end()), *std::max_element(counts.begin(), counts.end()));
  }
}

TEST(Supports, LargerLambdaNeverGivesMoreRopes) {
  for (const bool dome : {false, true}) {
    const Scene s = dome ? dome_scene() : cone_scene();
    SupportOptions o;
    o.centre_pole = !dome;
    o.max_height = dome ? 0 : 6.0;
    o.residual = 0.3;
    size_t prev = std::numeric_limits<size_t>::max();
    std::vector<int> prev_poles;
    std::set<int> prev_ground;
    std::vector<size_t> counts;
    for (double lambda : {0.0, 0.05, 0.2, 0.5, 2.0, 20.0}) {
      o.lambda = lambda;
      const SupportResult r = design_supports(s.membrane, s.anchors, o);
      expect_consistent(r, s.membrane, o, "lambda " + std::to_string(lambda));
      EXPECT_LE(r.ropes.size(), prev) << "lambda " << lambda;
      // the greedy poles and the ground-fixed anchors depend on the threshold
      // only (larger lambdas may leave some poles unused: dropped)
      const std::vector<int> pv = pole_vertices(r);
      if (lambda == 0) {
        prev_poles = pv;
      } else {
        for (int v : pv) EXPECT_NE(std::find(prev_poles.begin(), prev_poles.end(), v), prev_poles.end());
        EXPECT_EQ(ground_fixed(r), prev_ground);
      }
      prev = r.ropes.size();
      prev_ground = ground_fixed(r);
      counts.push_back(r.ropes.size());
    }
    EXPECT_GT(counts.front(), counts.back()) << (dome ? "dome" : "cone") << ": lambda changes nothing";
  }
}

TEST(Supports, MorePolesNeverGiveALargerResidual) {
  const Scene s = dome_scene();
  SupportOptions o;
  o.lambda = 0;
  double prev_best = std::numeric_limits<double>::infinity(), prev_total = prev_best;
  std::set<int> prev_ground;
  bool first = true;
  int fewer = 0;
  for (int P = 0; P <= 5; ++P) {
    o.max_poles = P;
    const SupportResult r = design_supports(s.membrane, s.anchors, o);
    expect_consistent(r, s.membrane, o, "P = " + std::to_string(P));
    EXPECT_LE(static_cast<int>(r.poles.size()), P);
    EXPECT_LE(r.total_best_residual, prev_best + 1e-9);
    double total = r.total_residual;  // rope anchors, lambda = 0: least residual within the threshold
    for (const auto& a : r.anchors) if (a.kind != SupportKind::Rope) total += a.force.norm() * a.best_residual_ratio;
    EXPECT_LE(total, prev_total + 1e-9);
    const std::set<int> gf = ground_fixed(r);
    if (!first) {
      EXPECT_TRUE(std::includes(prev_ground.begin(), prev_ground.end(), gf.begin(), gf.end()));
      fewer += gf.size() < prev_ground.size();
    }
    first = false;
    prev_best = r.total_best_residual;
    prev_total = total;
    prev_ground = gf;
  }
  EXPECT_GT(fewer, 0) << "poles never helped";
}

TEST(Supports, UnbalancedAnchorsAreExactlyTheGroundFixedOnes) {
  for (const double thr : {0.02, 0.1, 0.4}) {
    const Scene s = dome_scene();
    SupportOptions o;
    o.residual = thr;
    o.max_poles = 2;
    const SupportResult r = design_supports(s.membrane, s.anchors, o);
    expect_consistent(r, s.membrane, o, "threshold " + std::to_string(thr));
    EXPECT_EQ(unbalanced(r, thr), ground_fixed(r));
    for (size_t i = 0; i < s.anchors.size(); ++i)
      if (s.anchors[i].kind == AnchorKind::Fixed) {
        EXPECT_EQ(r.anchors[i].kind, SupportKind::Ground);
      }
  }
}

TEST(Supports, DomeApexWithoutAPoleAboveIsAPillar) {
  const TriMesh m = make_example("dome", 8);
  const Topology t = build_topology(m);
  int apex = 0;
  for (int v = 1; v < m.num_vertices(); ++v)
    if (m.V(v, 2) > m.V(apex, 2)) apex = v;
  ASSERT_FALSE(t.boundary_vertex[apex]);
  std::vector<int> rim = t.boundary_loops.at(0);
  const Scene s = make_scene(m, {apex}, rim);
  const int ia = static_cast<int>(rim.size());  // the apex comes after the fixed rim
  const double z = s.anchors[ia].position.z();
  // the membrane pulls the apex (nearly) straight down
  const Vec3 f = s.anchors[ia].force;
  EXPECT_LT(f.z(), -0.95 * f.norm());

  SupportOptions o;
  o.max_height = 0.9 * z;  // every attachment point is below the apex
  const SupportResult low = design_supports(s.membrane, s.anchors, o);
  expect_consistent(low, s.membrane, o, "low cap");
  EXPECT_EQ(low.anchors[ia].kind, SupportKind::Pillar);
  EXPECT_GT(low.anchors[ia].residual_ratio, o.residual);
  EXPECT_EQ(low.num_pillars, 1);
  EXPECT_TRUE(low.ropes.empty());

  o.max_height = 0;  // default 1.5 x the height: ropes from opposite poles can lift it
  const SupportResult high = design_supports(s.membrane, s.anchors, o);
  expect_consistent(high, s.membrane, o, "default cap");
  EXPECT_EQ(high.anchors[ia].kind, SupportKind::Rope);
  EXPECT_GE(high.anchors[ia].ropes.size(), 2u);
  EXPECT_NEAR(high.max_height, 1.5 * z, 1e-9);
}

TEST(Supports, FewerRopesPerAnchorNeverBalanceBetter) {
  const Scene s = dome_scene();
  SupportOptions o;
  const SupportResult first = design_supports(s.membrane, s.anchors, o);
  o.poles = pole_vertices(first);  // the same poles for every run below
  o.max_poles = static_cast<int>(o.poles.size());
  ASSERT_GE(o.max_poles, 2);
  std::vector<double> prev;
  for (int k : {3, 2, 1}) {
    o.max_ropes = k;
    for (const ForceScale sc : {ForceScale::MeanForce, ForceScale::PerAnchor}) {
      o.scale = sc;
      const SupportResult r = design_supports(s.membrane, s.anchors, o);
      expect_consistent(r, s.membrane, o, "max_ropes " + std::to_string(k));
      std::vector<double> best;
      for (const auto& a : r.anchors) best.push_back(a.best_residual_ratio);
      if (!prev.empty()) {
        for (size_t i = 0; i < best.size(); ++i) EXPECT_GE(best[i], prev[i] - 1e-9) << "max_ropes " << k;
      }
      if (sc == ForceScale::MeanForce) prev = best;
    }
  }
  EXPECT_GT(prev[s.anchors.size() - 1], 0.5);  // one rope cannot lift an anchor from the side
}

TEST(Supports, DeterministicAndThreadIndependent) {
  const Scene s = dome_scene();
  SupportOptions o;
  o.threads = 1;
  const SupportResult a = design_supports(s.membrane, s.anchors, o);
  o.threads = 3;
  const SupportResult b = design_supports(s.membrane, s.anchors, o);
  EXPECT_EQ(ropes_csv(a), ropes_csv(b));
  EXPECT_EQ(poles_csv(a), poles_csv(b));
  EXPECT_GT(a.ropes.size(), 0u);
}

TEST(Supports, PrestressScalesTensionsOnly) {
  const Scene s = dome_scene();
  SupportOptions o;
  const SupportResult a = design_supports(s.membrane, s.anchors, o);
  o.prestress = 2.5;
  const SupportResult b = design_supports(s.membrane, s.anchors, o);
  ASSERT_EQ(a.ropes.size(), b.ropes.size());
  for (size_t k = 0; k < a.ropes.size(); ++k) {
    EXPECT_NEAR(b.ropes[k].tension, 2.5 * a.ropes[k].tension, 1e-9 * b.ropes[k].tension);
    EXPECT_EQ(a.ropes[k].pole, b.ropes[k].pole);
  }
  for (size_t i = 0; i < a.anchors.size(); ++i)
    EXPECT_LT((b.anchors[i].force - 2.5 * s.anchors[i].force).norm(), 1e-12 * (1 + b.anchors[i].force.norm()));
}

TEST(Supports, OutputsListEveryPoleAndRope) {
  const Scene s = cone_scene();
  SupportOptions o;
  o.centre_pole = true;
  o.max_height = 6.0;
  const SupportResult r = design_supports(s.membrane, s.anchors, o);
  auto lines = [](const std::string& t, const std::string& prefix) {
    int n = 0;
    size_t pos = 0;
    while (pos < t.size()) {
      const size_t e = t.find('\n', pos);
      if (t.compare(pos, prefix.size(), prefix) == 0) ++n;
      pos = e == std::string::npos ? t.size() : e + 1;
    }
    return n;
  };
  EXPECT_EQ(lines(ropes_csv(r), "") - 1, static_cast<int>(r.ropes.size()));
  EXPECT_EQ(lines(poles_csv(r), "") - 1, static_cast<int>(r.poles.size()));
  const std::string obj = ropes_obj(r);
  EXPECT_EQ(lines(obj, "l "), static_cast<int>(r.poles.size() + r.ropes.size()));
  EXPECT_EQ(lines(obj, "v "), 2 * static_cast<int>(r.poles.size() + r.ropes.size()));
  const nlohmann::json j = supports_json(r, o);
  EXPECT_EQ(j["ropes"].size(), r.ropes.size());
  EXPECT_EQ(j["anchors"].size(), s.anchors.size());
  EXPECT_EQ(j["totals"]["ropes"].get<int>(), static_cast<int>(r.ropes.size()));
  EXPECT_EQ(j["anchors"][0]["kind"], "ground");
}

TEST(Supports, RejectsBadInput) {
  const Scene s = dome_scene();
  SupportOptions o;
  o.lambda = -1;
  EXPECT_THROW(design_supports(s.membrane, s.anchors, o), InvalidInputError);
  o = {};
  o.poles = {s.anchors.back().vertex};  // an interior vertex
  EXPECT_THROW(design_supports(s.membrane, s.anchors, o), InvalidInputError);
  o = {};
  std::vector<Anchor> bad = s.anchors;
  bad[0].vertex = -3;
  EXPECT_THROW(design_supports(s.membrane, bad, o), InvalidInputError);
}

// A horseshoe vault (a 240 degree arc, springing lines on the ground): the
// arc overhangs its springing lines, so a pole there would pierce it at
// about the radius above the ground. pole_clear_height finds that height,
// and no pole of the support design goes higher.
TEST(Supports, BoundaryPolesStopBelowAnOverhang) {
  const double R = 1.0, half = 120.0 * std::numbers::pi / 180.0;
  const TriMesh m = map_vertices(make_grid(48, 16, 2 * half, 3.0), [&](const Vec3& p) {
    return Vec3(R * std::sin(p.x()), p.y(), R * (std::cos(p.x()) - std::cos(half)));
  });
  const Topology t = build_topology(m);
  std::vector<int> springing, crown;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Vec3 p = m.vertex(v);
    if (std::abs(p.z()) < 1e-9) springing.push_back(v);
    else if (t.boundary_vertex[v] && std::abs(p.x()) < 1e-9) crown.push_back(v);  // crown ends on the arcs
    else if (!t.boundary_vertex[v] && std::abs(p.x()) < 1e-9 && std::abs(p.y()) < 1.0) crown.push_back(v);
  }
  ASSERT_GT(springing.size(), 10u);
  const DistanceQuery q(m);
  const double diag = bbox_diagonal(m.V), trim = 1e-3 * diag;
  // Above a springing vertex (x = R sin 120) the arc passes again at 60 degrees: z = R (cos 60 - cos 120) = R.
  int tested = 0;
  for (int v : springing) {
    if (t.boundary_vertex[v] && std::abs(m.V(v, 1)) > 1.49) continue;  // the corners: the end arcs meet there
    const Vec3 at = m.vertex(v);
    const double h = pole_clear_height(q, at.head<2>(), 0.0, 5.0, &at, trim);
    EXPECT_NEAR(h, R, 0.01) << "vertex " << v;
    ++tested;
  }
  EXPECT_GT(tested, 10);
  // Without the overhang (far from the vault) the cap holds.
  EXPECT_EQ(pole_clear_height(q, Vec2(5.0, 0.0), 0.0, 5.0, nullptr, trim), 5.0);
  // Supports: crown anchors, springing lines fixed, poles on the boundary.
  const Scene s = make_scene(m, crown, springing);
  SupportOptions o;
  o.max_poles = 4;
  o.max_height = 3.0;
  const SupportResult r = design_supports(s.membrane, s.anchors, o);
  expect_consistent(r, s.membrane, o, "horseshoe");
  int springing_poles = 0;
  for (const auto& p : r.poles)
    if (!p.centre && std::abs(s.membrane.V(p.vertex, 2)) < 1e-9) {
      ++springing_poles;
      EXPECT_LT(p.clear_height, 1.01 * R);
    }
  std::printf("horseshoe: %zu poles (%d on the springing lines), %zu ropes\n", r.poles.size(), springing_poles,
              r.ropes.size());
}

TEST(Supports, RealTentMesh) {
  const Surface surf = load_surface(std::string(VELUM_DATA_DIR) + "/tent.ply");
  const TriMesh& m = surf.mesh;
  const Topology t = build_topology(m);
  MembraneOptions mo;
  mo.ground = GroundMode::Auto;
  mo.ground_tolerance = 0.01;
  const std::vector<int> ground = ground_vertices(m, t, mo);
  std::set<int> gs(ground.begin(), ground.end());
  std::vector<int> free_v;
  for (const auto& loop : t.boundary_loops)
    for (size_t k = 0; k < loop.size(); k += 12)
      if (!gs.count(loop[k])) free_v.push_back(loop[k]);
  ASSERT_GT(free_v.size(), 5u);
  const Scene s = make_scene(m, free_v, ground);
  SupportOptions o;
  o.centre_pole = true;
  const SupportResult r = design_supports(s.membrane, s.anchors, o);
  expect_consistent(r, s.membrane, o, "tent.ply");
  EXPECT_EQ(unbalanced(r, o.residual), ground_fixed(r));
  EXPECT_GT(r.num_rope_anchors, 0);
  EXPECT_LE(static_cast<int>(r.poles.size()), o.max_poles + 1);
  std::printf("tent.ply: %d V, %zu anchors (%zu free), %zu poles, %zu ropes, rope/ground/pillar %d/%d/%d, "
              "max ratio %.3f, %ld clearance tests, %.2f s\n",
              m.num_vertices(), s.anchors.size(), free_v.size(), r.poles.size(), r.ropes.size(), r.num_rope_anchors,
              r.num_ground, r.num_pillars, r.max_residual_ratio, r.clearance_tests, r.time_s);
}

// Symmetry: on an exactly symmetric dome with a symmetric anchor set, the
// poles come in orbits and every rope has its mirror rope (same tension),
// also for the anchors on a mirror plane, which share their ropes' tension
// with the mirror ropes.
TEST(Supports, MirrorSymmetricPolesAndRopes) {
  const SymmetricMesh sm = make_symmetric(make_example("dome", 8), {{Vec3::UnitX(), 0.0}, {Vec3::UnitY(), 0.0}});
  const TriMesh& m = sm.mesh;
  const Topology t = build_topology(m);
  // Anchors: the rim (fixed) and a symmetric ring of free vertices at mid radius, plus the apex.
  std::vector<int> rim, inner;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double r = m.V.row(v).head<2>().norm();
    if (t.boundary_vertex[v]) rim.push_back(v);
    else if (r < 1e-9 || std::abs(r - 2.5) < 0.3) inner.push_back(v);
  }
  std::vector<int> free_v;
  for (const int v : inner)  // close under the group (the ring band is symmetric already; keep it exact)
    for (const int w : sm.group.vertex_orbit(v))
      if (std::find(free_v.begin(), free_v.end(), w) == free_v.end()) free_v.push_back(w);
  ASSERT_GE(free_v.size(), 5u);
  const Scene s = make_scene(m, free_v, rim);
  SupportOptions o;
  o.max_poles = 4;
  o.max_height = 6.0;
  o.symmetry = std::make_shared<const SymmetryGroup>(sm.group);
  const SupportResult r = design_supports(s.membrane, s.anchors, o);
  ASSERT_FALSE(r.poles.empty());
  ASSERT_FALSE(r.ropes.empty());
  // Poles: the set maps onto itself.
  for (const auto& g : sm.group.elements)
    for (const auto& p : r.poles) {
      bool found = false;
      for (const auto& q : r.poles) found = found || (g.apply(p.foot) - q.foot).norm() < 1e-9;
      EXPECT_TRUE(found) << "pole at vertex " << p.vertex;
    }
  // Ropes: each has a mirror rope with the same tension.
  for (const auto& g : sm.group.elements)
    for (const auto& a : r.ropes) {
      bool found = false;
      for (const auto& b : r.ropes)
        found = found || ((g.apply(a.start) - b.start).norm() < 1e-6 && (g.apply(a.end) - b.end).norm() < 1e-6 &&
                          std::abs(a.tension - b.tension) <= 1e-6 * (1 + a.tension));
      EXPECT_TRUE(found) << "rope of anchor " << a.anchor << " to pole " << a.pole;
    }
  // The rope forces still give each rope anchor's reported residual.
  int rope_anchors = 0;
  for (size_t i = 0; i < r.anchors.size(); ++i) {
    if (r.anchors[i].kind != SupportKind::Rope) continue;
    ++rope_anchors;
    Vec3 sum = Vec3::Zero();
    for (const int k : r.anchors[i].ropes) sum += r.ropes[k].tension * r.ropes[k].direction;
    EXPECT_LT((sum + r.anchors[i].force - r.anchors[i].residual).norm(), 1e-9 * (1 + r.anchors[i].force.norm()));
  }
  EXPECT_GT(rope_anchors, 0);
}
