// Anchor selection on the reduced problem (paper 4.1, eq. 5) — the fast path.
//
// Reduction (a Schur complement on the candidate set). Vertices split into
//   G  fixed (ground) anchors, positions t_G;
//   C  free candidates: each is either a selected anchor (free position) or a
//      membrane vertex;
//   N  all other vertices, always membrane.
// With K the symmetric membrane matrix (membrane_model.hpp) the equations of
// the N vertices, K_NN x_N + K_NC x_C + K_NG t_G = 0, give
//   x_N = B x_C + X0,   B = -K_NN^-1 K_NC (#N by #C),  X0 = -K_NN^-1 K_NG t_G,
// with K_NN factored once per layout and B obtained by one multi-RHS solve.
// Substituting into the rows of C gives the reduced equations
//   (S x_C + g)_c = 0 for every non-selected candidate c, where
//   S = K_CC + K_CN B = K_CC - K_CN K_NN^-1 K_NC   (Schur complement, SPD on
//       every proper subset of a component, a Kron-reduced Laplacian),
//   g = K_CG t_G + K_CN X0.
// The approximation energy (eq. 2) over N and C is a quadratic in x_C:
//   E(x_C) = |B x_C + X0 - T_N|^2 + |x_C - T_C|^2
//          = x_C^T Q x_C - 2 q^T x_C + const, Q = B^T B + I, q = B^T (T_N - X0) + T_C
// (ground anchors contribute zero). Each of the 3 coordinates is independent
// and shares Q and S.
//
// For a subset P of selected candidates (U = C \ P membrane) the equality-
// constrained least squares eliminates x_U = -S_UU^-1 (S_UP x_P + g_U), i.e.
// x_C = E x_P + e0, and minimizes over the free anchor positions x_P:
//   (E^T Q E) x_P = E^T (q - Q e0).
// One evaluation is a dense Cholesky of S_UU (|U| <= #C) and of E^T Q E
// (|P|), then x_N = B x_C + X0 for the deviations. delta_max enters only in
// the feasibility test, so re-solving with another delta reuses everything.
//
// Feasibility of a subset is judged on these least-squares positions (when
// they violate delta somewhere, other positions of the same anchors might
// not: the fast path is conservative; the LPs of exact_selection.cpp let the
// anchors move).
//
// Search: seed one anchor per component without ground; greedy add at the
// worst vertex (the worst non-anchor one when the worst is an anchor) until
// feasible; prune in reverse order of addition; swap
// rounds (move an anchor next to the worst vertex of its removal when that
// keeps feasibility and lowers E), each followed by a prune. Trial subsets are
// first checked on a watch set (candidates + vertices that have been violated
// before): a violation there is a violation, and only watch-feasible trials
// pay for the full #N by #C product.
#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/timing.hpp"
#include "velum/core/geometry.hpp"
#include "velum/membrane/reduced_problem.hpp"

namespace velum {

namespace detail {

namespace {

using Clock = std::chrono::steady_clock;


std::vector<int> vertex_components(const TriMesh& m, const Topology& topo) {
  std::vector<int> comp(m.num_vertices(), -1);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) comp[m.F(f, k)] = topo.face_component[f];
  int next = topo.num_components;
  for (auto& c : comp)
    if (c < 0) c = next++;  // isolated vertices: their own component
  return comp;
}

}  // namespace

Eigen::MatrixX3d solve_subset(const ReducedProblem& rp, const std::vector<char>& sel) {
  return solve_subset(rp, sel, rp.Q, rp.q);
}

Eigen::MatrixX3d solve_subset(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixXd& Qm,
                              const Eigen::MatrixX3d& qm) {
  const int nc = rp.num_c();
  std::vector<int> P, U;
  for (int c = 0; c < nc; ++c) (sel[c] ? P : U).push_back(c);
  Eigen::MatrixX3d x(nc, 3);
  if (U.empty()) {
    x = Eigen::LLT<Eigen::MatrixXd>(Qm).solve(Eigen::MatrixXd(qm));
    return x;
  }
  const int np = static_cast<int>(P.size()), nu = static_cast<int>(U.size());
  Eigen::LLT<Eigen::MatrixXd> suu(rp.S(U, U));
  if (suu.info() != Eigen::Success)
    throw SolverError("solve_subset: the reduced membrane block is singular (a component without anchor?)");
  Eigen::MatrixXd rhs(nu, np + 3);
  if (np > 0) rhs.leftCols(np) = rp.S(U, P);
  rhs.rightCols(3) = rp.g(U, Eigen::all);
  const Eigen::MatrixXd R = suu.solve(rhs);
  // x_C = E x_P + e0: E rows P identity, rows U -R_P; e0 rows U -R_g.
  Eigen::MatrixX3d e0 = Eigen::MatrixX3d::Zero(nc, 3);
  e0(U, Eigen::all) = -R.rightCols(3);
  if (np == 0) return e0;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nc, np);
  for (int k = 0; k < np; ++k) E(P[k], k) = 1.0;
  E(U, Eigen::all) = -R.leftCols(np);
  const Eigen::MatrixXd QE = Qm * E;
  const Eigen::MatrixXd A = E.transpose() * QE;
  const Eigen::MatrixXd b = E.transpose() * (qm - Qm * e0);
  Eigen::LLT<Eigen::MatrixXd> a(A);
  if (a.info() != Eigen::Success) throw SolverError("solve_subset: the anchor system is not positive definite");
  const Eigen::MatrixXd xp = a.solve(b);
  x = E * xp + e0;
  return x;
}

Eigen::VectorXd all_deviations(const ReducedProblem& rp, const Eigen::MatrixX3d& xC) {
  Eigen::VectorXd dev = Eigen::VectorXd::Zero(rp.nv);
  if (rp.num_n() > 0) {
    const Eigen::MatrixX3d XN = rp.B * xC + rp.X0;
    for (int i = 0; i < rp.num_n(); ++i) dev[rp.rest[i]] = (XN.row(i) - rp.TN.row(i)).norm();
  }
  for (int c = 0; c < rp.num_c(); ++c) dev[rp.cand[c]] = (xC.row(c) - rp.TC.row(c)).norm();
  return dev;
}

MembraneResult make_result(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixX3d& xC,
                           const MembraneOptions& options) {
  MembraneResult res;
  Eigen::MatrixX3d X = rp.T;  // ground stays at target
  if (rp.num_n() > 0) X(rp.rest, Eigen::all) = rp.B * xC + rp.X0;
  if (rp.num_c() > 0) X(rp.cand, Eigen::all) = xC;
  res.positions = (X * rp.diag).rowwise() + rp.origin;
  for (int v : rp.ground) res.positions.row(v) = rp.V_mesh.row(v);  // exactly, not through the scaling
  bool symmetric_set = options.symmetry && !options.symmetry->empty() && rp.orbit.size() == rp.cand.size();
  for (int c = 0; c < rp.num_c() && symmetric_set; ++c)
    for (const int o : rp.orbit[c]) symmetric_set = symmetric_set && sel[o] == sel[c];
  if (symmetric_set) {
    // A symmetric anchor set: the mean of a solution and its mirror images is
    // a solution too (the equations are linear and the same under the
    // group, the deviation balls convex), and it is exactly symmetric. The
    // exact solver's positions are any feasible point, the fast solver's
    // symmetric up to round-off.
    res.positions = options.symmetry->symmetrize(res.positions);
    for (int v : rp.ground) res.positions.row(v) = rp.V_mesh.row(v);
    X = (res.positions.rowwise() - rp.origin) / rp.diag;
  }

  // Deviations from the returned positions, as a caller would measure them.
  Eigen::VectorXd dev(rp.nv);
  for (int v = 0; v < rp.nv; ++v) dev[v] = (res.positions.row(v) - rp.V_mesh.row(v)).norm() / rp.diag;
  res.max_deviation = rp.nv > 0 ? dev.maxCoeff() : 0.0;
  res.mean_deviation = rp.nv > 0 ? dev.mean() : 0.0;
  res.patch_max_deviation.assign(rp.num_patches, 0.0);
  for (int f = 0; f < rp.F.rows(); ++f) {
    const int p = rp.face_patch.size() ? rp.face_patch[f] : -1;
    if (p < 0 || p >= rp.num_patches) continue;
    for (int k = 0; k < 3; ++k) res.patch_max_deviation[p] = std::max(res.patch_max_deviation[p], dev[rp.F(f, k)]);
  }

  std::vector<char> is_anchor(rp.nv, 0);
  for (int v : rp.ground) {
    is_anchor[v] = 1;
    res.anchors.push_back(
        {v, res.positions.row(v).transpose(), rp.on_fixed_loop[v] ? AnchorKind::Edge : AnchorKind::Fixed, Vec3::Zero()});
  }
  for (int c = 0; c < rp.num_c(); ++c)
    if (sel[c]) {
      const int v = rp.cand[c];
      is_anchor[v] = 1;
      res.anchors.push_back(
          {v, res.positions.row(v).transpose(), rp.is_mast[v] ? AnchorKind::Mast : AnchorKind::Free, Vec3::Zero()});
    }
  for (auto& a : res.anchors) a.force = membrane_force(rp.model, res.positions, a.vertex);
  res.residual = equilibrium_residual(rp.model, X, is_anchor, rp.mean_edge);
  res.objective = dev.squaredNorm() + options.w_anchor * static_cast<double>(res.num_anchors());
  res.feasible = res.max_deviation <= options.delta_max;
  res.num_candidates = rp.num_c();
  return res;
}

namespace {

/// Subset evaluations with a watch set, the caps and the statistics.
class Search {
public:
  Search(const ReducedProblem& rp, const MembraneOptions& opt)
      : rp_(rp), opt_(opt), t0_(Clock::now()), in_watch_(rp.num_n(), 0) {
    // A hair below delta so that the deviations recomputed from the returned
    // positions (in mesh units) stay within delta_max.
    delta_ = opt.delta_max * (1 - 1e-9);
  }

  struct Eval {
    Eigen::MatrixX3d xC;
    double max_dev = 0;
    int worst = -1;      ///< vertex id of the max deviation
    double energy = 0;   ///< sum of squared deviations (full evaluations only)
    bool full = false;
    Eigen::VectorXd dev;  ///< per-vertex deviations (full evaluations only)
    bool feasible() const { return max_dev <= delta; }
    double delta = 0;
  };

  bool out_of_budget() {
    if (stats.evaluations >= opt_.max_evaluations ||
        (opt_.time_limit_s > 0 && seconds_since(t0_) > opt_.time_limit_s)) {
      stats.hit_limit = true;
      return true;
    }
    return false;
  }

  /// Full evaluation: deviations on every vertex; violated vertices join the watch set.
  Eval full(const std::vector<char>& sel) { return finish_full(solve(sel)); }

  /// Deviations on the candidates and the watch set only (a lower bound of the max).
  Eval watched(const std::vector<char>& sel) { return finish_watched(solve(sel)); }

  /// Watch check, then the full check, then the repair of the positions.
  Eval check(const std::vector<char>& sel) {
    Eval ev = watched(sel);
    if (ev.max_dev > repair_limit()) return ev;
    ev = finish_full(std::move(ev));
    if (ev.feasible()) return ev;
    return repair(sel, std::move(ev));
  }

  /// Full evaluation followed by the repair when it is infeasible.
  Eval full_repaired(const std::vector<char>& sel) {
    Eval ev = full(sel);
    if (ev.feasible()) return ev;
    return repair(sel, std::move(ev));
  }

  double delta() const { return delta_; }
  MembraneStats stats;

private:
  double repair_limit() const {
    return opt_.repair_iterations > 0 ? std::max(1.0, opt_.repair_ratio) * delta_ : delta_;
  }

  Eval solve(const std::vector<char>& sel) {
    ++stats.evaluations;
    Eval ev;
    ev.delta = delta_;
    ev.xC = solve_subset(rp_, sel);
    return ev;
  }

  Eval finish_full(Eval ev) {
    ++stats.full_evaluations;
    ev.full = true;
    dev_ = all_deviations(rp_, ev.xC);
    ev.max_dev = rp_.nv > 0 ? dev_.maxCoeff() : 0.0;
    ev.worst = worst_of(dev_, ev.max_dev);
    ev.energy = dev_.squaredNorm();
    ev.dev = dev_;
    // Watch the violated N vertices (largest first, a few per evaluation;
    // rounded keys so that symmetric ties break by index, not round-off).
    std::vector<std::pair<double, int>> viol;
    for (int i = 0; i < rp_.num_n(); ++i)
      if (!in_watch_[i] && dev_[rp_.rest[i]] > delta_) viol.emplace_back(-std::round(dev_[rp_.rest[i]] * 1e10), i);
    const size_t keep = std::min<size_t>(viol.size(), 32);
    std::partial_sort(viol.begin(), viol.begin() + keep, viol.end());
    for (size_t k = 0; k < keep; ++k) {
      in_watch_[viol[k].second] = 1;
      watch_.push_back(viol[k].second);
    }
    return ev;
  }

  /// Smallest vertex id whose deviation is within round-off of the max.
  static int worst_of(const Eigen::VectorXd& dev, double max_dev) {
    for (int v = 0; v < dev.size(); ++v)
      if (dev[v] >= max_dev - 1e-12) return v;
    return -1;
  }

  Eval finish_watched(Eval ev) {
    ev.max_dev = -1;
    ev.full = false;
    std::vector<std::pair<int, double>> dv;  // (vertex, deviation)
    for (int c = 0; c < rp_.num_c(); ++c) dv.emplace_back(rp_.cand[c], (ev.xC.row(c) - rp_.TC.row(c)).norm());
    if (!watch_.empty()) {
      const Eigen::MatrixX3d XW = rp_.B(watch_, Eigen::all) * ev.xC + rp_.X0(watch_, Eigen::all);
      for (size_t k = 0; k < watch_.size(); ++k) dv.emplace_back(rp_.rest[watch_[k]], (XW.row(k) - rp_.TN.row(watch_[k])).norm());
    }
    for (const auto& [v, d] : dv) ev.max_dev = std::max(ev.max_dev, d);
    ev.worst = rp_.nv;
    for (const auto& [v, d] : dv)
      if (d >= ev.max_dev - 1e-12) ev.worst = std::min(ev.worst, v);
    return ev;
  }

  // Repair: the least-squares positions violate delta by a little; look for
  // other positions of the same anchors that meet it (eq. 5 lets anchors
  // move). Minimizing sum (1 + mu_i) |x_i - t_i|^2 over the same equilibrium
  // manifold with multipliers mu_i >= 0 on the violated vertices is the KKT
  // form of  min E s.t. |x_i - t_i| <= delta; the weights grow
  // multiplicatively, w_i <- w_i (d_i / (0.97 delta))^2, on the vertices
  // still violated (a Lawson-type update), the weighted energy matrices
  // being rank-k updates of Q and q. Iterations look at the candidates and
  // the watch set; a full check closes each outer round.
  Eval repair(const std::vector<char>& sel, Eval ls) {
    if (opt_.repair_iterations <= 0 || ls.max_dev > repair_limit() || !ls.full) return ls;
    const double target = 0.97 * delta_;
    std::vector<int> wv;           // weighted vertex ids
    std::vector<double> weight;    // their w_i = 1 + mu_i
    std::vector<int> slot(rp_.nv, -1);
    auto bump = [&](int v, double d) {
      const double f = (d / target) * (d / target);
      if (f <= 1) return;
      if (slot[v] < 0) {
        slot[v] = static_cast<int>(wv.size());
        wv.push_back(v);
        weight.push_back(1.0);
      }
      weight[slot[v]] *= f;
    };
    for (int v = 0; v < rp_.nv; ++v)
      if (dev_[v] > delta_) bump(v, dev_[v]);
    std::vector<int> n_index(rp_.nv, -1), c_index(rp_.nv, -1);
    for (int i = 0; i < rp_.num_n(); ++i) n_index[rp_.rest[i]] = i;
    for (int c = 0; c < rp_.num_c(); ++c) c_index[rp_.cand[c]] = c;
    for (int outer = 0; outer < 3; ++outer) {
      Eval ev;
      for (int it = 0; it < opt_.repair_iterations; ++it) {
        if (out_of_budget()) return ls;
        Eigen::MatrixXd Qw = rp_.Q;
        Eigen::MatrixX3d qw = rp_.q;
        std::vector<int> rows;
        std::vector<double> mu;
        for (size_t k = 0; k < wv.size(); ++k) {
          const double m = weight[k] - 1;
          if (c_index[wv[k]] >= 0) {
            Qw(c_index[wv[k]], c_index[wv[k]]) += m;
            qw.row(c_index[wv[k]]) += m * rp_.TC.row(c_index[wv[k]]);
          } else if (n_index[wv[k]] >= 0) {
            rows.push_back(n_index[wv[k]]);
            mu.push_back(m);
          }
        }
        if (!rows.empty()) {
          const Eigen::Map<const Eigen::VectorXd> m(mu.data(), static_cast<Eigen::Index>(mu.size()));
          const Eigen::MatrixXd Br = rp_.B(rows, Eigen::all);
          const Eigen::MatrixXd sBr = m.cwiseSqrt().asDiagonal() * Br;
          Qw.selfadjointView<Eigen::Lower>().rankUpdate(sBr.transpose());
          Qw = Qw.selfadjointView<Eigen::Lower>();
          qw += Br.transpose() * (m.asDiagonal() * (rp_.TN(rows, Eigen::all) - rp_.X0(rows, Eigen::all)));
        }
        ++stats.evaluations;
        ev = Eval{};
        ev.delta = delta_;
        ev.xC = solve_subset(rp_, sel, Qw, qw);
        ev = finish_watched(std::move(ev));
        if (ev.max_dev <= delta_) break;
        // Bump the violated watched vertices and candidates.
        for (int c = 0; c < rp_.num_c(); ++c) bump(rp_.cand[c], (ev.xC.row(c) - rp_.TC.row(c)).norm());
        if (!watch_.empty()) {
          const Eigen::MatrixX3d XW = rp_.B(watch_, Eigen::all) * ev.xC + rp_.X0(watch_, Eigen::all);
          for (size_t k = 0; k < watch_.size(); ++k) bump(rp_.rest[watch_[k]], (XW.row(k) - rp_.TN.row(watch_[k])).norm());
        }
      }
      if (ev.max_dev > delta_) return ls;
      ev = finish_full(std::move(ev));
      if (ev.feasible()) {
        ++stats.repairs;
        return ev;
      }
      for (int v = 0; v < rp_.nv; ++v)
        if (dev_[v] > delta_) bump(v, dev_[v]);
    }
    return ls;
  }

  const ReducedProblem& rp_;
  const MembraneOptions& opt_;
  Clock::time_point t0_;
  double delta_ = 0;
  std::vector<char> in_watch_;
  std::vector<int> watch_;
  Eigen::VectorXd dev_;  ///< deviations of the last full evaluation
};

}  // namespace

MembraneResult select_fast(const ReducedProblem& rp, const MembraneOptions& opt) {
  const auto t0 = Clock::now();
  const int nc = rp.num_c();
  Search search(rp, opt);
  std::vector<char> sel(nc, 0);
  std::vector<int> order;  // selected candidates in order of addition

  std::vector<int> comp_count(*std::max_element(rp.component.begin(), rp.component.end()) + 1, 0);
  // Every move acts on an orbit (a candidate and its mirror images; just the
  // candidate without symmetry), so the selection stays symmetric.
  auto set_orbit = [&](int c, char value) {
    for (const int o : rp.orbit_of(c)) sel[o] = value;
  };
  auto add = [&](int c) {
    for (const int o : rp.orbit_of(c)) {
      if (sel[o]) continue;
      sel[o] = 1;
      order.push_back(o);
      ++comp_count[rp.component[rp.cand[o]]];
    }
  };
  auto remove = [&](int c) {
    for (const int o : rp.orbit_of(c)) {
      if (!sel[o]) continue;
      sel[o] = 0;
      order.erase(std::find(order.begin(), order.end(), o));
      --comp_count[rp.component[rp.cand[o]]];
    }
  };
  std::vector<char> required(nc, 0);
  // Removing c's orbit must leave an anchor in each component it touches (else it collapses).
  auto removable = [&](int c) {
    std::vector<int> count = comp_count;
    for (const int o : rp.orbit_of(c)) {
      if (required[o]) return false;
      --count[rp.component[rp.cand[o]]];
    }
    for (const int o : rp.orbit_of(c)) {
      const int k = rp.component[rp.cand[o]];
      if (!rp.comp_has_ground[k] && count[k] < 1) return false;
    }
    return true;
  };
  // Up to k unselected candidates nearest (in the target) to vertex w, same component.
  auto nearest = [&](int w, int k, int exclude) {
    std::vector<std::pair<double, int>> d;
    for (int c = 0; c < nc; ++c)
      if (!sel[c] && c != exclude && rp.component[rp.cand[c]] == rp.component[w])
        // Rounded so that ties (symmetric meshes) break by index, not by round-off.
        d.emplace_back(std::round((rp.TC.row(c) - rp.T.row(w)).squaredNorm() * 1e10), c);
    const size_t keep = std::min<size_t>(d.size(), std::max(1, k));
    std::partial_sort(d.begin(), d.begin() + keep, d.end());
    std::vector<int> out;
    for (size_t i = 0; i < keep; ++i) out.push_back(d[i].second);
    return out;
  };

  // Seeds: a component without ground would collapse to a point (the
  // centroid of its targets); its worst vertex is the farthest from the
  // centroid, and the seed is the candidate nearest to it.
  for (size_t k = 0; k < rp.comp_has_ground.size(); ++k) {
    if (rp.comp_has_ground[k]) continue;
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    int count = 0;
    bool has_cand = false;
    for (int v = 0; v < rp.nv; ++v)
      if (rp.component[v] == static_cast<int>(k)) {
        centroid += rp.T.row(v);
        ++count;
      }
    for (int c = 0; c < nc && !has_cand; ++c) has_cand = rp.component[rp.cand[c]] == static_cast<int>(k);
    if (!has_cand || count == 0) continue;
    centroid /= count;
    int far = -1;
    double best = -1;
    for (int v = 0; v < rp.nv; ++v)
      if (rp.component[v] == static_cast<int>(k)) {
        const double d = (rp.T.row(v) - centroid).squaredNorm();
        if (d > best + 1e-12) {  // ties: smallest index
          best = d;
          far = v;
        }
      }
    add(nearest(far, 1, -1).front());
  }

  // Greedy addition where the worst violation is.
  std::vector<int> cand_index(rp.nv, -1);
  for (int c = 0; c < nc; ++c) cand_index[rp.cand[c]] = c;
  for (const int v : opt.required_anchors)
    if (v >= 0 && v < rp.nv && cand_index[v] >= 0) {
      for (const int o : rp.orbit_of(cand_index[v])) required[o] = 1;
      if (!sel[cand_index[v]]) add(cand_index[v]);
    }
  for (const int v : opt.initial_anchors)
    if (v >= 0 && v < rp.nv && cand_index[v] >= 0 && !sel[cand_index[v]]) add(cand_index[v]);
  // Where to add: the worst vertex, unless it is a selected anchor (pulled
  // off its target by the least-squares placement; its unselected
  // neighbours would help little and the greedy would crawl along the side
  // one candidate at a time, which happens with stiff edge cables): then the
  // worst of the other vertices when that one violates delta.
  auto add_target = [&](const Search::Eval& ev) {
    const int w = ev.worst;
    if (w < 0 || cand_index[w] < 0 || !sel[cand_index[w]]) return w;
    Eigen::VectorXd dev = ev.full ? ev.dev : all_deviations(rp, ev.xC);
    for (int c = 0; c < nc; ++c)
      if (sel[c]) dev[rp.cand[c]] = -1;
    const double m = rp.nv > 0 ? dev.maxCoeff() : -1.0;
    if (!(m > search.delta())) return w;
    for (int v = 0; v < rp.nv; ++v)
      if (dev[v] >= m - 1e-12) return v;  // ties: smallest index
    return w;
  };

  auto finish = [&](const std::vector<char>& chosen, const Search::Eval& ev) {
    MembraneResult res = make_result(rp, chosen, ev.xC, opt);
    res.stats = search.stats;
    res.stats.setup_time_s = rp.setup_time_s;
    res.stats.time_s = seconds_since(t0);
    return res;
  };
  // When even every candidate as an anchor cannot hold the membrane within
  // delta, the greedy would end there after adding them one at a time (a
  // full evaluation each): say so at once, with that best case's deviations.
  if (std::find(sel.begin(), sel.end(), 0) != sel.end()) {
    const std::vector<char> every(nc, 1);
    const Search::Eval all = search.full_repaired(every);
    if (!all.feasible()) return finish(every, all);
  }

  Search::Eval cur = search.full_repaired(sel);
  while (!cur.feasible() && !search.out_of_budget()) {
    const std::vector<int> near =
        nearest(add_target(cur), opt.greedy == GreedyRule::Nearest ? 1 : opt.greedy_trials, -1);
    if (near.empty()) break;  // every candidate of that component is an anchor
    int pick = near.front();
    if (near.size() > 1) {
      double best = std::numeric_limits<double>::infinity();
      for (int c : near) {
        set_orbit(c, 1);
        const Search::Eval ev = search.watched(sel);
        set_orbit(c, 0);
        if (ev.max_dev < best - 1e-12) {
          best = ev.max_dev;
          pick = c;
        }
      }
    }
    add(pick);
    ++search.stats.iterations;
    cur = search.full_repaired(sel);
  }

  if (cur.feasible()) {
    // Prune in reverse order of addition.
    auto prune = [&]() {
      bool any = false;
      const std::vector<int> snapshot = order;
      for (auto it = snapshot.rbegin(); it != snapshot.rend(); ++it) {
        if (!sel[*it] || !removable(*it) || search.out_of_budget()) continue;
        set_orbit(*it, 0);
        const Search::Eval ev = search.check(sel);
        set_orbit(*it, 1);
        if (ev.full && ev.feasible()) {
          remove(*it);
          cur = ev;
          any = true;
          ++search.stats.iterations;
        }
      }
      return any;
    };
    prune();
    // Swaps: move an anchor towards the worst vertex of its removal when that
    // stays feasible and lowers the squared error; prune after each round.
    for (int round = 0; round < opt.swap_rounds && !search.out_of_budget(); ++round) {
      bool changed = false;
      const std::vector<int> snapshot = order;
      for (int a : snapshot) {
        if (!sel[a] || required[a] || search.out_of_budget()) continue;
        set_orbit(a, 0);
        const Search::Eval gone = search.full_repaired(sel);
        if (gone.feasible() && removable(a)) {
          set_orbit(a, 1);
          remove(a);
          cur = gone;
          changed = true;
          ++search.stats.iterations;
          continue;
        }
        int best_c = -1;
        Search::Eval best_ev;
        for (int c : nearest(gone.worst, opt.greedy_trials, a)) {
          if (search.out_of_budget()) break;
          set_orbit(c, 1);
          Search::Eval ev = search.check(sel);
          set_orbit(c, 0);
          const double bar = best_c < 0 ? cur.energy : best_ev.energy;
          if (ev.full && ev.feasible() && ev.energy < bar * (1 - 1e-9)) {
            best_c = c;
            best_ev = std::move(ev);
          }
        }
        set_orbit(a, 1);
        if (best_c >= 0) {
          // Replace a's orbit by best_c's.
          remove(a);
          add(best_c);
          cur = best_ev;
          changed = true;
          ++search.stats.iterations;
        }
      }
      if (prune()) changed = true;
      if (!changed) break;
    }
    // The paper's objective E_approx + w_anchor |A| (eq. 3): add an anchor
    // (orbit) near the worst vertex while one lowers the squared deviation
    // sum by more than w_anchor per anchor it adds. With the default
    // w_anchor = 10 (diagonal units) an anchor outweighs any E_approx, so this
    // adds none; a small w_anchor buys a closer membrane with more anchors.
    if (!cur.full) cur = search.full(sel);
    // No anchor can lower the sum by more than the sum itself: skip the
    // search when w_anchor exceeds it (always, at the default).
    while (cur.feasible() && cur.full && opt.w_anchor < cur.energy && !search.out_of_budget()) {
      double best_gain = 0;
      int best_c = -1;
      Search::Eval best_ev;
      for (const int c : nearest(cur.worst, opt.greedy_trials, -1)) {
        if (search.out_of_budget()) break;
        int added = 0;
        for (const int o : rp.orbit_of(c)) added += !sel[o];
        set_orbit(c, 1);
        Search::Eval ev = search.full_repaired(sel);
        set_orbit(c, 0);
        const double gain = cur.energy - ev.energy - opt.w_anchor * added;
        if (ev.feasible() && gain > best_gain) {
          best_gain = gain;
          best_c = c;
          best_ev = std::move(ev);
        }
      }
      if (best_c < 0) break;
      add(best_c);
      cur = std::move(best_ev);
      ++search.stats.iterations;
    }
  }

  // Final positions of the chosen set (cur matches sel).
  return finish(sel, cur);
}

}  // namespace detail

// --- MembraneSolver

struct MembraneSolver::Impl {
  detail::ReducedProblem rp;
};

namespace {

void build_reduced(detail::ReducedProblem& rp, const TriMesh& target, const Topology& topo, const Layout& layout,
                   std::vector<int> candidates, const MembraneOptions& options) {
  const auto t0 = detail::Clock::now();
  const int nv = target.num_vertices();
  if (layout.face_patch.size() != 0 && layout.face_patch.size() != target.num_faces())
    throw InvalidInputError("MembraneSolver: layout has " + std::to_string(layout.face_patch.size()) +
                            " face patches for " + std::to_string(target.num_faces()) + " faces");
  if (topo.num_vertices != nv || topo.num_faces != target.num_faces())
    throw InvalidInputError("MembraneSolver: topology does not match the mesh");
  rp.nv = nv;
  rp.V_mesh = target.V;
  rp.diag = bbox_diagonal(target.V);
  if (!(rp.diag > 0)) rp.diag = 1.0;
  rp.origin = nv > 0 ? Eigen::RowVector3d(target.V.colwise().minCoeff()) : Eigen::RowVector3d::Zero();
  rp.T = (target.V.rowwise() - rp.origin) / rp.diag;
  rp.F = target.F;
  rp.face_patch = layout.face_patch;
  rp.num_patches = layout.num_patches();
  for (int f = 0; f < layout.face_patch.size(); ++f) rp.num_patches = std::max(rp.num_patches, layout.face_patch[f] + 1);
  rp.model = build_membrane_model(target, topo, options.model);
  rp.mean_edge = mean_edge_length(TriMesh{rp.T, target.F}, topo);

  rp.ground = ground_vertices(target, topo, options);
  rp.on_fixed_loop.assign(nv, 0);
  for (int v : fixed_loop_vertices(topo, options.model)) rp.on_fixed_loop[v] = 1;
  rp.is_mast.assign(nv, 0);
  for (int v : options.masts) {
    if (v < 0 || v >= nv) throw InvalidInputError("MembraneSolver: mast candidate " + std::to_string(v) + " is out of range");
    rp.is_mast[v] = 1;
    candidates.push_back(v);
  }
  std::vector<char> role(nv, 0);  // 1 ground, 2 candidate
  for (int v : rp.ground) role[v] = 1;
  for (int v = 0; v < nv; ++v)
    if (rp.on_fixed_loop[v] && !role[v]) {
      role[v] = 1;
      rp.ground.insert(std::upper_bound(rp.ground.begin(), rp.ground.end(), v), v);
    }
  const bool symmetric = options.symmetry && !options.symmetry->empty();
  if (symmetric) {
    for (const auto& g : options.symmetry->elements)
      if (static_cast<int>(g.vertex.size()) != nv)
        throw InvalidInputError("MembraneSolver: the symmetry maps have " + std::to_string(g.vertex.size()) +
                                " vertices, the mesh " + std::to_string(nv));
    for (int v : rp.ground)
      for (const int w : options.symmetry->vertex_orbit(v))
        if (!role[w])
          throw InvalidInputError("MembraneSolver: held vertex " + std::to_string(v) + " has a mirror image " +
                                  std::to_string(w) + " that is not held (ground or rigid edge)");
    const size_t given = candidates.size();
    for (size_t i = 0; i < given; ++i) {
      const int v = candidates[i];
      if (v < 0 || v >= nv) continue;  // reported below
      for (const auto& g : options.symmetry->elements) candidates.push_back(g.vertex[v]);
    }
    for (int v = 0; v < nv; ++v)  // the mirror image of a mast is a mast
      if (rp.is_mast[v])
        for (const int w : options.symmetry->vertex_orbit(v)) rp.is_mast[w] = 1;
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (int v : candidates) {
    if (v < 0 || v >= nv) throw InvalidInputError("MembraneSolver: candidate " + std::to_string(v) + " is out of range");
    if (!role[v]) {
      role[v] = 2;
      rp.cand.push_back(v);
    }
  }
  // Isolated vertices have no membrane equation: they count as ground (stay at target).
  for (int v = 0; v < nv; ++v)
    if (!role[v] && topo.neighbors(v).empty()) {
      role[v] = 1;
      rp.ground.insert(std::upper_bound(rp.ground.begin(), rp.ground.end(), v), v);
    }
  for (int v = 0; v < nv; ++v)
    if (!role[v]) rp.rest.push_back(v);
  rp.orbit.resize(rp.num_c());
  for (int c = 0; c < rp.num_c(); ++c) rp.orbit[c] = {c};
  if (symmetric) {
    std::vector<int> index(nv, -1);
    for (int c = 0; c < rp.num_c(); ++c) index[rp.cand[c]] = c;
    for (int c = 0; c < rp.num_c(); ++c)
      for (const int w : options.symmetry->vertex_orbit(rp.cand[c]))
        if (w != rp.cand[c] && index[w] >= 0) rp.orbit[c].push_back(index[w]);
  }

  rp.component = detail::vertex_components(target, topo);
  const int ncomp = nv > 0 ? *std::max_element(rp.component.begin(), rp.component.end()) + 1 : 0;
  rp.comp_has_ground.assign(ncomp, 0);
  std::vector<char> comp_has_any(ncomp, 0);
  for (int v = 0; v < nv; ++v)
    if (role[v]) {
      comp_has_any[rp.component[v]] = 1;
      if (role[v] == 1) rp.comp_has_ground[rp.component[v]] = 1;
    }
  for (int v = 0; v < nv; ++v)
    if (!comp_has_any[rp.component[v]])
      throw InvalidInputError("MembraneSolver: the mesh component of vertex " + std::to_string(v) +
                              " has no anchor candidate and no ground vertex");

  const int nc = rp.num_c(), nn = rp.num_n();
  std::vector<int> idx(nv, -1);
  for (int i = 0; i < nn; ++i) idx[rp.rest[i]] = i;
  std::vector<int> cidx(nv, -1);
  for (int c = 0; c < nc; ++c) cidx[rp.cand[c]] = c;

  rp.TC = rp.T(rp.cand, Eigen::all);
  rp.TN = rp.T(rp.rest, Eigen::all);
  Eigen::MatrixX3d TG = rp.T(rp.ground, Eigen::all);
  std::vector<int> gidx(nv, -1);
  for (size_t k = 0; k < rp.ground.size(); ++k) gidx[rp.ground[k]] = static_cast<int>(k);

  // Blocks of K: K_NN sparse; K_NC, K_NG t_G, K_CC, K_CN, K_CG t_G.
  std::vector<Eigen::Triplet<double>> nn_trip;
  Eigen::MatrixXd KNC = Eigen::MatrixXd::Zero(nn, nc);
  Eigen::MatrixX3d KNG_tG = Eigen::MatrixX3d::Zero(nn, 3);
  Eigen::MatrixXd KCC = Eigen::MatrixXd::Zero(nc, nc);
  Eigen::SparseMatrix<double> KCN(nc, nn);
  std::vector<Eigen::Triplet<double>> cn_trip;
  Eigen::MatrixX3d KCG_tG = Eigen::MatrixX3d::Zero(nc, 3);
  for (int col = 0; col < nv; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(rp.model.K, col); it; ++it) {
      const int row = static_cast<int>(it.row());
      const double w = it.value();
      if (idx[row] >= 0) {
        if (idx[col] >= 0) nn_trip.emplace_back(idx[row], idx[col], w);
        else if (cidx[col] >= 0) KNC(idx[row], cidx[col]) = w;
        else if (gidx[col] >= 0) KNG_tG.row(idx[row]) += w * TG.row(gidx[col]);
      } else if (cidx[row] >= 0) {
        if (idx[col] >= 0) cn_trip.emplace_back(cidx[row], idx[col], w);
        else if (cidx[col] >= 0) KCC(cidx[row], cidx[col]) = w;
        else if (gidx[col] >= 0) KCG_tG.row(cidx[row]) += w * TG.row(gidx[col]);
      }
    }
  KCN.setFromTriplets(cn_trip.begin(), cn_trip.end());
  if (nn > 0) {
    Eigen::SparseMatrix<double> KNN(nn, nn);
    KNN.setFromTriplets(nn_trip.begin(), nn_trip.end());
    SpdSolver solver(options.backend);
    solver.compute(KNN);
    Eigen::MatrixXd rhs(nn, nc + 3);
    rhs.leftCols(nc) = -KNC;
    rhs.rightCols(3) = -KNG_tG;
    const Eigen::MatrixXd sol = solver.solve(rhs);
    rp.B = sol.leftCols(nc);
    rp.X0 = sol.rightCols(3);
  } else {
    rp.B.resize(0, nc);
    rp.X0.resize(0, 3);
  }
  rp.S = KCC + KCN * rp.B;
  rp.S = 0.5 * (rp.S + rp.S.transpose()).eval();  // symmetric up to round-off; make it exact
  rp.g = KCG_tG + KCN * rp.X0;
  rp.Q = Eigen::MatrixXd::Identity(nc, nc);
  if (nn > 0) rp.Q.selfadjointView<Eigen::Lower>().rankUpdate(rp.B.transpose());
  rp.Q = rp.Q.selfadjointView<Eigen::Lower>();
  rp.q = rp.TC;
  if (nn > 0) rp.q += rp.B.transpose() * (rp.TN - rp.X0);
  rp.setup_time_s = seconds_since(t0);
}

void check_options(const MembraneOptions& o) {
  if (!(o.delta_max > 0)) throw InvalidInputError("MembraneSolver::solve: delta_max " + std::to_string(o.delta_max) + " must be positive");
  if (!(o.w_anchor >= 0)) throw InvalidInputError("MembraneSolver::solve: w_anchor " + std::to_string(o.w_anchor) + " must be non-negative");
  if (o.greedy_trials < 1) throw InvalidInputError("MembraneSolver::solve: greedy_trials must be at least 1");
}

}  // namespace

MembraneSolver::MembraneSolver(const TriMesh& target, const Topology& topo, const Layout& layout,
                               const MembraneOptions& options)
    : MembraneSolver(target, topo, layout, anchor_candidates(target, topo, layout, options), options) {}

MembraneSolver::MembraneSolver(const TriMesh& target, const Topology& topo, const Layout& layout,
                               std::vector<int> candidates, const MembraneOptions& options)
    : impl_(std::make_unique<Impl>()) {
  build_reduced(impl_->rp, target, topo, layout, std::move(candidates), options);
}

MembraneSolver::~MembraneSolver() = default;
MembraneSolver::MembraneSolver(MembraneSolver&&) noexcept = default;
MembraneSolver& MembraneSolver::operator=(MembraneSolver&&) noexcept = default;

MembraneResult MembraneSolver::solve(const MembraneOptions& options) const {
  check_options(options);
  const auto& rp = impl_->rp;
  if (options.solver == AnchorSolver::Exact) return detail::select_exact(rp, options, {.seconds = options.time_limit_s});
  if (options.bound_checks > 0)
    return detail::select_exact(rp, options, {.seconds = options.time_limit_s, .checks = options.bound_checks});
  return detail::select_fast(rp, options);
}

MembraneResult MembraneSolver::evaluate(const std::vector<int>& free_anchors, const MembraneOptions& options) const {
  const auto& rp = impl_->rp;
  std::vector<char> sel(rp.num_c(), 0);
  for (int v : free_anchors) {
    const auto it = std::lower_bound(rp.cand.begin(), rp.cand.end(), v);
    if (it == rp.cand.end() || *it != v)
      throw InvalidInputError("MembraneSolver::evaluate: vertex " + std::to_string(v) + " is not a free candidate");
    sel[it - rp.cand.begin()] = 1;
  }
  const auto t0 = detail::Clock::now();
  MembraneResult res = detail::make_result(rp, sel, detail::solve_subset(rp, sel), options);
  res.stats.evaluations = res.stats.full_evaluations = 1;
  res.stats.setup_time_s = rp.setup_time_s;
  res.stats.time_s = seconds_since(t0);
  return res;
}

MembraneStats MembraneSolver::bound(const MembraneResult& answer, const MembraneOptions& options) const {
  check_options(options);
  const auto& rp = impl_->rp;
  const detail::AnchorBound b =
      detail::bound_anchors(rp, options, answer.feasible ? detail::selection_of(rp, answer) : std::vector<char>{},
                            {.seconds = options.time_limit_s, .checks = std::max(1, options.bound_checks)});
  MembraneResult res = answer;
  detail::set_bound(res, rp, b);
  return res.stats;
}

const std::vector<int>& MembraneSolver::candidates() const { return impl_->rp.cand; }
const std::vector<int>& MembraneSolver::ground() const { return impl_->rp.ground; }
double MembraneSolver::setup_time_s() const { return impl_->rp.setup_time_s; }

MembraneResult solve_membrane(const TriMesh& target, const Topology& topo, const Layout& layout,
                              const MembraneOptions& options) {
  return MembraneSolver(target, topo, layout, options).solve(options);
}

}  // namespace velum
