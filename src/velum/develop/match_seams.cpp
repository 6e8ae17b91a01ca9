// Matched seams (match_seams.hpp).
#include "velum/develop/match_seams.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "velum/core/linear_solver.hpp"
#include "velum/develop/distortion.hpp"
#include "velum/develop/flatten.hpp"

namespace velum {

namespace {

// One side of a seam edge: the pattern and its two local vertices (a: the
// one with the smaller global id).
struct Side {
  int pattern = -1;
  int a = -1, b = -1;
};
using EdgeKey = std::pair<int, int>;  // global vertex ids, smaller first

bool has_map(const PatchMap& p) { return !p.faces.empty() && p.uv.rows() == static_cast<int>(p.vertices.size()); }

// The local edges of a pattern (i < j) and how many of its faces use each.
std::map<std::pair<int, int>, int> local_edges(const PatchMap& p) {
  std::map<std::pair<int, int>, int> count;
  for (int f = 0; f < p.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = p.F(f, k), j = p.F(f, (k + 1) % 3);
      count[{std::min(i, j), std::max(i, j)}] += 1;
    }
  return count;
}

double flat_length(const PatchMap& p, int a, int b) { return (p.uv.row(a) - p.uv.row(b)).norm(); }

// Distortion of a pattern's map against V; updates its figures.
void measure(PatchMap& p, const Eigen::MatrixX3d& V, const SeamMatchOptions& o) {
  Eigen::MatrixX3d P(p.vertices.size(), 3);
  for (size_t i = 0; i < p.vertices.size(); ++i) P.row(i) = V.row(p.vertices[i]);
  const DistortionResult d = distortion(P, p.F, p.uv);
  p.avg_d = d.avg_d;
  p.max_d = d.max_d;
  p.avg_d_area_weighted = d.avg_d_area_weighted;
  p.area_2d = signed_areas(p.uv, p.F).sum();
  p.within_limit = within_stretch_limit(d, o.max_avg_stretch, o.max_max_stretch);
}

// Least squares fit of pattern p's edge vectors: the seam edges (target
// lengths by local edge) at their target length, the others at their
// current vectors; vertex 0 stays. Returns the new uv.
Eigen::MatrixX2d fit(const PatchMap& p, const std::map<std::pair<int, int>, double>& target,
                     const SeamMatchOptions& o) {
  const int n = static_cast<int>(p.vertices.size());
  const auto edges = local_edges(p);
  // Unknowns: every vertex but 0.
  auto unknown = [](int v) { return v - 1; };
  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& [e, uses] : edges) {
    const double w = target.count(e) ? o.seam_weight : 1.0;
    for (int s = 0; s < 2; ++s) {
      const int i = s ? e.second : e.first, j = s ? e.first : e.second;
      if (i == 0) continue;
      trip.emplace_back(unknown(i), unknown(i), w);
      if (j != 0) trip.emplace_back(unknown(i), unknown(j), -w);
    }
  }
  Eigen::SparseMatrix<double> A(n - 1, n - 1);
  A.setFromTriplets(trip.begin(), trip.end());
  SpdSolver solver;
  solver.compute(A);
  Eigen::MatrixX2d uv = p.uv;
  for (int round = 0; round < o.rounds; ++round) {
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n - 1, 2);
    for (const auto& [e, uses] : edges) {
      const auto t = target.find(e);
      Eigen::RowVector2d d = p.uv.row(e.first) - p.uv.row(e.second);  // the reference: the map as it was
      double w = 1.0;
      if (t != target.end()) {
        const Eigen::RowVector2d now = uv.row(e.first) - uv.row(e.second);
        d = now.norm() > 0 ? Eigen::RowVector2d(now * (t->second / now.norm())) : d;
        w = o.seam_weight;
      }
      // w |x_first - x_second - d|^2: rows of the normal equations.
      if (e.first != 0) {
        rhs.row(unknown(e.first)) += w * d;
        if (e.second == 0) rhs.row(unknown(e.first)) += w * p.uv.row(0);
      }
      if (e.second != 0) {
        rhs.row(unknown(e.second)) -= w * d;
        if (e.first == 0) rhs.row(unknown(e.second)) += w * p.uv.row(0);
      }
    }
    const Eigen::MatrixXd x = solver.solve(rhs);
    for (int v = 1; v < n; ++v) uv.row(v) = x.row(unknown(v));
  }
  return uv;
}

}  // namespace

SeamMatchResult match_seams(const Eigen::MatrixX3d& V, std::vector<PatchMap>& patterns,
                            const SeamMatchOptions& options) {
  SeamMatchResult res;
  const int np = static_cast<int>(patterns.size());
  // The seam edges: boundary edges of exactly two patterns.
  std::map<EdgeKey, std::vector<Side>> sides;
  for (int p = 0; p < np; ++p) {
    const PatchMap& pm = patterns[p];
    if (!has_map(pm)) continue;
    for (const auto& [e, count] : local_edges(pm)) {
      if (count != 1) continue;
      int a = e.first, b = e.second;
      if (pm.vertices[a] > pm.vertices[b]) std::swap(a, b);
      sides[{pm.vertices[a], pm.vertices[b]}].push_back({p, a, b});
    }
  }
  std::vector<std::pair<EdgeKey, std::array<Side, 2>>> seam_edges;
  for (const auto& [key, s] : sides)
    if (s.size() == 2 && s[0].pattern != s[1].pattern) seam_edges.push_back({key, {s[0], s[1]}});

  // Per seam (pair of patterns): the edge and length mismatch of the current maps.
  auto mismatch = [&](bool after) {
    std::map<std::pair<int, int>, SeamMatch> by_pair;
    std::map<std::pair<int, int>, std::array<double, 2>> totals;
    for (const auto& [key, s] : seam_edges) {
      const PatchMap &a = patterns[s[0].pattern], &b = patterns[s[1].pattern];
      const double la = flat_length(a, s[0].a, s[0].b), lb = flat_length(b, s[1].a, s[1].b);
      const bool swap = a.id > b.id;
      const std::pair<int, int> pair = swap ? std::make_pair(b.id, a.id) : std::make_pair(a.id, b.id);
      SeamMatch& m = by_pair[pair];
      m.patch_a = pair.first;
      m.patch_b = pair.second;
      const double mean = 0.5 * (la + lb), rel = mean > 0 ? 100.0 * std::abs(la - lb) / mean : 0.0;
      double& worst = after ? m.edge_mismatch_after_pct : m.edge_mismatch_before_pct;
      worst = std::max(worst, rel);
      auto& t = totals[pair];
      t[swap ? 1 : 0] += la;
      t[swap ? 0 : 1] += lb;
      if (!after) {
        ++m.edges;
        m.length += mean;
      }
    }
    for (auto& [pair, m] : by_pair) {
      const auto& t = totals[pair];
      const double mean = 0.5 * (t[0] + t[1]);
      (after ? m.length_mismatch_after_pct : m.length_mismatch_before_pct) =
          mean > 0 ? 100.0 * std::abs(t[0] - t[1]) / mean : 0.0;
    }
    return by_pair;
  };
  std::map<std::pair<int, int>, SeamMatch> before = mismatch(false);

  std::vector<int> index_of_id;
  for (int p = 0; p < np; ++p) {
    if (patterns[p].id >= static_cast<int>(index_of_id.size())) index_of_id.resize(patterns[p].id + 1, -1);
    if (patterns[p].id >= 0) index_of_id[patterns[p].id] = p;
  }
  // The original a pattern is a mirrored copy of (itself when none).
  auto original = [&](int p) {
    const int m = patterns[p].mirror_of;
    const int o = m >= 0 && m < static_cast<int>(index_of_id.size()) ? index_of_id[m] : -1;
    return o >= 0 ? o : p;
  };
  // Each mirrored copy's rows are its original's rows (u negated when
  // mirrored): found by their exact coordinates, so the copies can follow.
  std::vector<std::vector<int>> copy_rows(np);
  for (int q = 0; q < np; ++q) {
    const int p = original(q);
    if (p == q || !has_map(patterns[q]) || !has_map(patterns[p]) || patterns[p].uv.rows() != patterns[q].uv.rows())
      continue;
    std::map<std::pair<double, double>, int> row_of;
    for (int j = 0; j < patterns[p].uv.rows(); ++j) row_of[{patterns[p].uv(j, 0), patterns[p].uv(j, 1)}] = j;
    const double sign = patterns[q].mirrored ? -1.0 : 1.0;
    std::vector<int> rows;
    for (int i = 0; i < patterns[q].uv.rows(); ++i) {
      const auto it = row_of.find({sign * patterns[q].uv(i, 0), patterns[q].uv(i, 1)});
      if (it == row_of.end()) break;
      rows.push_back(it->second);
    }
    if (static_cast<int>(rows.size()) == patterns[q].uv.rows()) copy_rows[q] = std::move(rows);
  }
  auto update_copies = [&] {
    for (int q = 0; q < np; ++q) {
      if (copy_rows[q].empty()) continue;
      const PatchMap& o = patterns[original(q)];
      const double sign = patterns[q].mirrored ? -1.0 : 1.0;
      for (int i = 0; i < patterns[q].uv.rows(); ++i)
        patterns[q].uv.row(i) << sign * o.uv(copy_rows[q][i], 0), o.uv(copy_rows[q][i], 1);
      measure(patterns[q], V, options);
    }
  };
  // A pattern is fitted when it is an original, or a copy that cannot follow one.
  auto fitted = [&](int p) { return has_map(patterns[p]) && (original(p) == p || copy_rows[p].empty()); };

  // Marks sit at equal fractions of each side's length (patterns.hpp), so two
  // cloths weld true when each seam has one length on both. Pass 1: each
  // side's target is the mean of the two lengths; every seam edge's target
  // its flat length scaled by target / its side's length (per pair of
  // patterns), which keeps how the length is spread along the seam and moves
  // the maps as little as that allows. Pass 2: the sides whose partner could
  // only go part of the way (stretch limits, flips) take the rest.
  auto pair_of = [](const std::array<Side, 2>& s) {
    return std::make_pair(std::min(s[0].pattern, s[1].pattern), std::max(s[0].pattern, s[1].pattern));
  };
  const std::vector<PatchMap> saved = patterns;
  std::vector<double> reach(np, 1.0);  // how far the last fit of each pattern could go (1 all the way, 0 not at all)
  for (int pass = 0; pass < 2; ++pass) {
    std::map<std::pair<int, int>, std::array<double, 2>> side_length;  // current lengths, by pair (smaller first)
    for (const auto& [key, s] : seam_edges) {
      auto& t = side_length[pair_of(s)];
      for (const Side& side : s)
        t[side.pattern == pair_of(s).first ? 0 : 1] += flat_length(patterns[side.pattern], side.a, side.b);
    }
    std::vector<std::map<std::pair<int, int>, double>> target(np);
    std::vector<char> refit(np, 0);
    for (const auto& [key, s] : seam_edges) {
      const auto& t = side_length[pair_of(s)];
      for (int k = 0; k < 2; ++k) {
        const Side& side = s[k];
        const int other = s[1 - k].pattern;
        const double own = t[side.pattern == pair_of(s).first ? 0 : 1];
        const double theirs = t[side.pattern == pair_of(s).first ? 1 : 0];
        const bool stuck = reach[original(other)] < 1.0, self_stuck = reach[original(side.pattern)] < 1.0;
        // Pass 2: all the way to a stuck partner, half way when both are stuck.
        const double goal = pass == 0 || (stuck && self_stuck) ? 0.5 * (own + theirs) : stuck ? theirs : own;
        if (pass == 1 && stuck) refit[side.pattern] = 1;
        target[side.pattern][{std::min(side.a, side.b), std::max(side.a, side.b)}] =
            flat_length(patterns[side.pattern], side.a, side.b) * (own > 0 ? goal / own : 1.0);
      }
    }
    std::vector<double> next = reach;
    for (int p = 0; p < np; ++p) {
      PatchMap& pm = patterns[p];
      if (!fitted(p) || target[p].empty() || pm.vertices.size() < 2 || (pass == 1 && !refit[p])) continue;
      const PatchMap before = pm;
      const Eigen::MatrixX2d full = fit(before, target[p], options);
      next[p] = 0;
      for (const double t : {1.0, 0.75, 0.5, 0.35, 0.25, 0.125}) {
        pm.uv = before.uv + t * (full - before.uv);
        measure(pm, V, options);
        if (count_flipped(pm.uv, pm.F) == 0 && (!saved[p].within_limit || pm.within_limit)) {
          next[p] = t;
          break;
        }
      }
      if (next[p] == 0) pm = before;
    }
    reach = next;
    update_copies();
  }
  std::vector<char> on_seam(np, 0);
  for (const auto& [key, s] : seam_edges) on_seam[s[0].pattern] = on_seam[s[1].pattern] = 1;
  for (int p = 0; p < np; ++p) {
    if (!has_map(patterns[p]) || !on_seam[p]) continue;
    if ((patterns[p].uv - saved[p].uv).norm() > 0) ++res.patterns_matched;
    else ++res.patterns_kept;
  }
  const std::map<std::pair<int, int>, SeamMatch> after = mismatch(true);
  for (auto& [pair, m] : before) {
    const SeamMatch& a = after.at(pair);
    m.edge_mismatch_after_pct = a.edge_mismatch_after_pct;
    m.length_mismatch_after_pct = a.length_mismatch_after_pct;
    res.worst_before_pct = std::max(res.worst_before_pct, m.length_mismatch_before_pct);
    res.worst_after_pct = std::max(res.worst_after_pct, m.length_mismatch_after_pct);
    res.seams.push_back(m);
  }
  return res;
}

}  // namespace velum
