// The fast anchor search on the reduced problem (reduced_problem.cpp).
//
// Feasibility of a subset is judged on these least-squares positions, or
// on positions repaired from them, up to the descent (below), which lets
// the anchors move as far as eq. 5 allows.
//
// Search: seed one anchor per component without ground; greedy add at the
// worst vertex (the worst non-anchor one when the worst is an anchor) until
// feasible; prune in reverse order of addition; swap
// rounds (move an anchor next to the worst vertex of its removal when that
// keeps feasibility and lowers E), each followed by a prune; then the
// descent, where the anchors may move: each anchor left out when minimax
// positions of the others (minimax_bound.hpp) still hold delta, and two
// neighbouring anchors merged into one candidate between them when that
// holds, or holds with one smaller orbit more (mend), three neighbouring
// anchors replaced by two (after a mend or a few single moves when needed),
// and runs of anchors along a boundary loop respaced evenly with one fewer;
// a set without an anchor in an earlier certificate's support fails
// untested; the anchors then at the positions closest to their targets
// within delta. Trial subsets are first checked on a watch set (candidates
// + vertices that have been violated before): a violation there is a
// violation, and only watch-feasible trials pay for the full #N by #C
// product.
#include "velum/membrane/fast_selection.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "velum/core/timing.hpp"
#include "velum/membrane/minimax_bound.hpp"

namespace velum::detail {

namespace {


/// Subset evaluations with a watch set, the caps and the statistics.
class Search {
public:
  Search(const ReducedProblem& rp, const MembraneOptions& opt)
      : rp_(rp), opt_(opt), t0_(Clock::now()), in_watch_(rp.num_n(), 0), watch_b_(0, rp.num_c()) {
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
    progress_every_.report(opt_.progress, "membrane", t0_, opt_.time_limit_s,
                           [&] { return "fast anchor search: " + std::to_string(stats.evaluations) + " sets tested"; });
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

  /// Full evaluation of given positions (e.g. minimax_bound's).
  Eval at(Eigen::MatrixX3d xC) {
    Eval ev;
    ev.delta = delta_;
    ev.xC = std::move(xC);
    return finish_full(std::move(ev));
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
    copy_watched_rows();
    return ev;
  }

  // The rows of B of the watch set, kept contiguous (capacity doubling):
  // B(watch_, all) * xC copied B's rows for every product, and on large
  // instances (barrel vault, 1469 candidates) that copy and its page faults
  // took most of the search's time. The same product, the same figures.
  void copy_watched_rows() {
    const int n = static_cast<int>(watch_.size());
    if (n > watch_b_.rows()) {
      Eigen::MatrixXd grown(std::min(rp_.num_n(), std::max(2 * n, 64)), rp_.num_c());
      grown.topRows(watched_rows_) = watch_b_.topRows(watched_rows_);
      watch_b_ = std::move(grown);
    }
    for (; watched_rows_ < n; ++watched_rows_) watch_b_.row(watched_rows_) = rp_.B.row(watch_[watched_rows_]);
  }

  /// Positions of the watched membrane vertices (in watch_ order) at candidate positions xC.
  Eigen::MatrixX3d watched_positions(const Eigen::MatrixX3d& xC) const {
    return times_columns(watch_b_.topRows(watched_rows_), xC) + rp_.X0(watch_, Eigen::all);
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
      const Eigen::MatrixX3d XW = watched_positions(ev.xC);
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
  // still violated (a Lawson-type update), the weighted normal equations
  // being rank-k updates of the subset's (SubsetSystem: the membrane block is
  // factored once per repair, or not at all when the last repair's system
  // holds sel's anchors: system_of). Iterations look at the candidates and
  // the watch set; a full check closes each outer round.
  Eval repair(const std::vector<char>& sel, Eval ls) {
    if (opt_.repair_iterations <= 0 || ls.max_dev > repair_limit() || !ls.full) return ls;
    return reweighted(sel, std::move(ls), opt_.repair_iterations);
  }

public:
  /// The positions of the set closest to the targets (least squares) that
  /// meet delta, as far as the repair's reweighting finds them in
  /// `iterations` steps per round, whatever the least squares' deviation.
  Eval closest_within(const std::vector<char>& sel, int iterations) {
    Eval ls = full(sel);
    if (ls.feasible() || iterations <= 0) return ls;
    return reweighted(sel, std::move(ls), iterations);
  }

private:
  Eval reweighted(const std::vector<char>& sel, Eval ls, int iterations) {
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
    SubsetConstraints smaller;
    const SubsetSystem& sys = system_of(sel, smaller);  // the same anchors throughout
    for (int outer = 0; outer < 3; ++outer) {
      Eval ev;
      for (int it = 0; it < iterations; ++it) {
        if (out_of_budget()) return ls;
        EnergyWeights ew;
        for (size_t k = 0; k < wv.size(); ++k) {
          const double m = weight[k] - 1;
          if (c_index[wv[k]] >= 0) {
            ew.cand.push_back(c_index[wv[k]]);
            ew.cand_m.push_back(m);
          } else if (n_index[wv[k]] >= 0) {
            ew.rest.push_back(n_index[wv[k]]);
            ew.rest_m.push_back(m);
          }
        }
        ++stats.evaluations;
        ev = Eval{};
        ev.delta = delta_;
        ev.xC = solve_weighted(rp_, sys, ew, &smaller);
        ev = finish_watched(std::move(ev));
        if (ev.max_dev <= delta_) break;
        // Bump the violated watched vertices and candidates.
        for (int c = 0; c < rp_.num_c(); ++c) bump(rp_.cand[c], (ev.xC.row(c) - rp_.TC.row(c)).norm());
        if (!watch_.empty()) {
          const Eigen::MatrixX3d XW = watched_positions(ev.xC);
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

  // The primal system of sel for the repair: the last one built when sel's
  // anchors are all among its set's and at most kMostDropped fewer, the
  // equations of the dropped ones as constraints (the pruning: after a
  // removal that held, each trial drops one anchor more of that set); else
  // a new one. A new one at every repair cost a factorization of S_UU and
  // the products with Q (aquadom, 549 candidates, 90 anchors: 4.6 ms a
  // repair, 24 s of a design's 79 s of anchor search).
  const SubsetSystem& system_of(const std::vector<char>& sel, SubsetConstraints& smaller) {
    smaller = {};
    std::vector<int> dropped;
    bool within = static_cast<int>(system_sel_.size()) == rp_.num_c();
    for (int c = 0; c < rp_.num_c() && within; ++c) {
      if (sel[c] && !system_sel_[c]) within = false;
      if (!sel[c] && system_sel_[c]) dropped.push_back(c);
    }
    if (within && static_cast<int>(dropped.size()) <= kMostDropped) {
      if (!dropped.empty()) smaller = subset_constraints(rp_, system_, dropped);
      return system_;
    }
    system_ = subset_system(rp_, sel);
    system_sel_ = sel;
    return system_;
  }

  static constexpr int kMostDropped = 32;  ///< constraints at most on a system (system_of)

  const ReducedProblem& rp_;
  const MembraneOptions& opt_;
  Clock::time_point t0_;
  SubsetSystem system_;           ///< the last primal system built (system_of)
  std::vector<char> system_sel_;  ///< its selection
  Every progress_every_{2.0};  ///< opt_.progress every 2 s
  double delta_ = 0;
  std::vector<char> in_watch_;
  std::vector<int> watch_;
  Eigen::MatrixXd watch_b_;  ///< rows of B of watch_ (the first watched_rows_ rows)
  int watched_rows_ = 0;
  Eigen::VectorXd dev_;  ///< deviations of the last full evaluation
};

// The greedy's state: the selection (per candidate), the order of addition,
// the anchors per component and the required anchors. Every move acts on an
// orbit (a candidate and its mirror images; just the candidate without
// symmetry), so the selection stays symmetric.
class Greedy {
public:
  Greedy(const ReducedProblem& rp, const MembraneOptions& opt)
      : rp_(rp),
        opt_(opt),
        t0_(Clock::now()),
        nc_(rp.num_c()),
        search_(rp, opt),
        sel_(nc_, 0),
        comp_count_(*std::max_element(rp.component.begin(), rp.component.end()) + 1, 0),
        required_(nc_, 0),
        cand_index_(rp.nv, -1),
        work_cap_(opt.descent_work) {
    for (int c = 0; c < nc_; ++c) cand_index_[rp.cand[c]] = c;
  }

  MembraneResult run() {
    seed_components();
    add_given_anchors();
    // When even every candidate as an anchor cannot hold the membrane within
    // delta (at least squares, repaired, nor at minimax positions), the
    // greedy would end there after adding them one at a time (a full
    // evaluation each): say so at once, with that best case's deviations.
    if (std::find(sel_.begin(), sel_.end(), 0) != sel_.end()) {
      const std::vector<char> every(nc_, 1);
      const Search::Eval all = search_.full_repaired(every);
      if (!all.feasible() && !start_from_every(all)) return finish(every, all);
    }
    if (!cur_.full) cur_ = search_.full_repaired(sel_);
    grow();
    if (cur_.feasible()) {
      prune();
      swap_rounds();
      descend();
      merge_pairs();
      merge_triples();
      respace();
      settle();
      buy_anchors();
    }
    return finish(sel_, cur_);  // cur_ matches sel_
  }

private:
  void set_orbit(int c, char value) { set_orbit(sel_, c, value); }
  // c and its mirror images set to value in a per-candidate flag vector.
  void set_orbit(std::vector<char>& flags, int c, char value) const {
    for (const int o : rp_.orbit_of(c)) flags[o] = value;
  }
  void add(int c) {
    for (const int o : rp_.orbit_of(c)) {
      if (sel_[o]) continue;
      sel_[o] = 1;
      order_.push_back(o);
      ++comp_count_[rp_.component[rp_.cand[o]]];
    }
  }
  void remove(int c) {
    for (const int o : rp_.orbit_of(c)) {
      if (!sel_[o]) continue;
      sel_[o] = 0;
      order_.erase(std::find(order_.begin(), order_.end(), o));
      --comp_count_[rp_.component[rp_.cand[o]]];
    }
  }
  // Removing c's orbit must leave an anchor in each component it touches (else it collapses).
  bool removable(int c) const {
    std::vector<int> count = comp_count_;
    for (const int o : rp_.orbit_of(c)) {
      if (required_[o]) return false;
      --count[rp_.component[rp_.cand[o]]];
    }
    for (const int o : rp_.orbit_of(c)) {
      const int k = rp_.component[rp_.cand[o]];
      if (!rp_.comp_has_ground[k] && count[k] < 1) return false;
    }
    return true;
  }
  // Up to k unselected candidates nearest (in the target) to vertex w, same component.
  std::vector<int> nearest(int w, int k, int exclude) const {
    return nearest_to(rp_.T.row(w), rp_.component[w], k, exclude);
  }
  // Up to k unselected candidates of component comp nearest to point p.
  std::vector<int> nearest_to(const Eigen::RowVector3d& p, int comp, int k, int exclude) const {
    return nearest_where(p, comp, k, false, [&](int c) { return !sel_[c] && c != exclude; });
  }
  // Up to k candidates c of component comp with keep(c), nearest to point p
  // first (one per orbit when one_per_orbit).
  template <class Keep>
  std::vector<int> nearest_where(const Eigen::RowVector3d& p, int comp, int k, bool one_per_orbit, Keep keep) const {
    std::vector<std::pair<double, int>> d;
    for (int c = 0; c < nc_; ++c)
      if (rp_.component[rp_.cand[c]] == comp && keep(c))
        // Rounded so that ties (symmetric meshes) break by index, not by round-off.
        d.emplace_back(std::round((rp_.TC.row(c) - p).squaredNorm() * 1e10), c);
    std::sort(d.begin(), d.end());
    std::vector<char> seen(one_per_orbit ? nc_ : 0, 0);
    std::vector<int> out;
    for (const auto& [dist, c] : d) {
      if (static_cast<int>(out.size()) >= std::max(1, k)) break;
      if (one_per_orbit) {
        if (seen[c]) continue;
        set_orbit(seen, c, 1);
      }
      out.push_back(c);
    }
    return out;
  }

  // Seeds: a component without ground would collapse to a point (the
  // centroid of its targets); its worst vertex is the farthest from the
  // centroid, and the seed is the candidate nearest to it.
  void seed_components() {
    for (size_t k = 0; k < rp_.comp_has_ground.size(); ++k) {
      if (rp_.comp_has_ground[k]) continue;
      Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
      int count = 0;
      bool has_cand = false;
      for (int v = 0; v < rp_.nv; ++v)
        if (rp_.component[v] == static_cast<int>(k)) {
          centroid += rp_.T.row(v);
          ++count;
        }
      for (int c = 0; c < nc_ && !has_cand; ++c) has_cand = rp_.component[rp_.cand[c]] == static_cast<int>(k);
      if (!has_cand || count == 0) continue;
      centroid /= count;
      int far = -1;
      double best = -1;
      for (int v = 0; v < rp_.nv; ++v)
        if (rp_.component[v] == static_cast<int>(k)) {
          const double d = (rp_.T.row(v) - centroid).squaredNorm();
          if (d > best + 1e-12) {  // ties: smallest index
            best = d;
            far = v;
          }
        }
      add(nearest(far, 1, -1).front());
    }
  }

  // The required anchors (never removed) and the warm start's.
  void add_given_anchors() {
    for (const int v : opt_.required_anchors)
      if (v >= 0 && v < rp_.nv && cand_index_[v] >= 0) {
        set_orbit(required_, cand_index_[v], 1);
        if (!sel_[cand_index_[v]]) add(cand_index_[v]);
      }
    for (const int v : opt_.initial_anchors)
      if (v >= 0 && v < rp_.nv && cand_index_[v] >= 0 && !sel_[cand_index_[v]]) add(cand_index_[v]);
  }

  // Where to add: the worst vertex, unless it is a selected anchor (pulled
  // off its target by the least-squares placement; its unselected
  // neighbours would help little and the greedy would crawl along the side
  // one candidate at a time, which happens with stiff edge cables): then the
  // worst of the other vertices when that one violates delta.
  int add_target(const Search::Eval& ev) const {
    const int w = ev.worst;
    if (w < 0 || cand_index_[w] < 0 || !sel_[cand_index_[w]]) return w;
    Eigen::VectorXd dev = ev.full ? ev.dev : all_deviations(rp_, ev.xC);
    for (int c = 0; c < nc_; ++c)
      if (sel_[c]) dev[rp_.cand[c]] = -1;
    const double m = rp_.nv > 0 ? dev.maxCoeff() : -1.0;
    if (!(m > search_.delta())) return w;
    for (int v = 0; v < rp_.nv; ++v)
      if (dev[v] >= m - 1e-12) return v;  // ties: smallest index
    return w;
  }

  // Greedy addition where the worst violation is, until feasible: of the
  // greedy_trials candidates nearest to it, the one that lowers the worst
  // deviation most (the nearest with GreedyRule::Nearest).
  void grow() {
    while (!cur_.feasible() && !search_.out_of_budget()) {
      const std::vector<int> near =
          nearest(add_target(cur_), opt_.greedy == GreedyRule::Nearest ? 1 : opt_.greedy_trials, -1);
      if (near.empty()) break;  // every candidate of that component is an anchor
      int pick = near.front();
      if (near.size() > 1) {
        double best = std::numeric_limits<double>::infinity();
        for (int c : near) {
          set_orbit(c, 1);
          const Search::Eval ev = search_.watched(sel_);
          set_orbit(c, 0);
          if (ev.max_dev < best - 1e-12) {
            best = ev.max_dev;
            pick = c;
          }
        }
      }
      add(pick);
      ++search_.stats.iterations;
      cur_ = search_.full_repaired(sel_);
    }
  }

  // Removes anchors in reverse order of addition while feasible.
  bool prune() {
    bool any = false;
    const std::vector<int> snapshot = order_;
    for (auto it = snapshot.rbegin(); it != snapshot.rend(); ++it) {
      if (!sel_[*it] || !removable(*it) || search_.out_of_budget()) continue;
      set_orbit(*it, 0);
      const Search::Eval ev = search_.check(sel_);
      set_orbit(*it, 1);
      if (ev.full && ev.feasible()) {
        remove(*it);
        cur_ = ev;
        any = true;
        ++search_.stats.iterations;
      }
    }
    return any;
  }

  // Swaps: move an anchor towards the worst vertex of its removal when that
  // stays feasible and lowers the squared error; prune after each round.
  void swap_rounds() {
    for (int round = 0; round < opt_.swap_rounds && !search_.out_of_budget(); ++round) {
      bool changed = false;
      const std::vector<int> snapshot = order_;
      for (int a : snapshot) {
        if (!sel_[a] || required_[a] || search_.out_of_budget()) continue;
        set_orbit(a, 0);
        const Search::Eval gone = search_.full_repaired(sel_);
        if (gone.feasible() && removable(a)) {
          set_orbit(a, 1);
          remove(a);
          cur_ = gone;
          changed = true;
          ++search_.stats.iterations;
          continue;
        }
        int best_c = -1;
        Search::Eval best_ev;
        for (int c : nearest(gone.worst, opt_.greedy_trials, a)) {
          if (search_.out_of_budget()) break;
          set_orbit(c, 1);
          Search::Eval ev = search_.check(sel_);
          set_orbit(c, 0);
          const double bar = best_c < 0 ? cur_.energy : best_ev.energy;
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
          cur_ = best_ev;
          changed = true;
          ++search_.stats.iterations;
        }
      }
      if (prune()) changed = true;
      if (!changed) break;
    }
  }

  // Minimax test of a set: do some positions of its anchors hold every
  // vertex within delta (minimax_bound)? Keeps them in minimax_x_, and
  // Lawson's weights in weights_ for the next test. False when the
  // descent's work budget ends first. A set that fails leaves the test in
  // *why (when given; untouched when the budget ended).
  bool holds(const std::vector<char>& sel, MinimaxBound* why = nullptr) {
    if (out_of_work()) return false;
    // A set with no anchor in the support of an earlier certificate fails
    // too (*why: that test).
    for (const MinimaxBound& cut : cuts_)
      if (std::none_of(cut.support.begin(), cut.support.end(), [&](int c) { return sel[c] != 0; })) {
        if (why) *why = cut;
        return false;
      }
    const MinimaxBound mb = probe(sel);
    if (mb.verdict != MinimaxBound::Verdict::Feasible) {
      if (mb.verdict == MinimaxBound::Verdict::Infeasible) cuts_.push_back(mb);
      if (why) *why = mb;
      return false;
    }
    minimax_x_ = mb.x;
    weights_ = mb.weights;
    return true;
  }

  bool out_of_work() const { return descent_work_ >= work_cap_; }

  // A move of the descent taken (sel_ changed): the positions of its last
  // holds() test are the current ones.
  void take_minimax() {
    cur_ = search_.at(minimax_x_);
    ++search_.stats.iterations;
    at_minimax_ = true;
  }

  // Lawson's start for the first minimax test from evaluation ev.
  void start_weights(const Search::Eval& ev) { weights_ = lawson_start(rp_, ev.dev, search_.delta()); }

  // Every candidate an anchor fails at least squares (evaluation all): when
  // it is within three times delta, minimax positions may hold, and the search
  // goes on from there (every candidate selected). False when they do not.
  bool start_from_every(const Search::Eval& all) {
    if (opt_.descent_iterations <= 0 || !all.full || all.max_dev > 3 * search_.delta()) return false;
    const std::vector<char> every(nc_, 1);
    start_weights(all);
    if (!holds(every)) return false;
    for (int c = 0; c < nc_; ++c)
      if (!sel_[c]) add(c);
    cur_ = search_.at(minimax_x_);
    at_minimax_ = true;
    return true;
  }

  // Descent: each anchor orbit, the one of least reaction (S x_C + g, the
  // force it takes) first, left out when other positions of the remaining
  // anchors still hold every vertex within delta (eq. 5 lets anchors move;
  // prune's least squares cannot see those); settle() then moves the anchors
  // to the positions closest to their targets.
  void descend() {
    if (opt_.descent_iterations <= 0) return;
    if (!cur_.full) cur_ = search_.full(sel_);
    if (weights_.size() == 0) start_weights(cur_);
    std::vector<char> tried(nc_, 0);
    Eigen::VectorXd reaction = (rp_.S * cur_.xC + rp_.g).rowwise().norm();
    while (!search_.out_of_budget() && !out_of_work()) {
      int next = -1;
      double least = std::numeric_limits<double>::infinity();
      for (int c = 0; c < nc_; ++c) {
        // Rounded so that ties (symmetric meshes) break by index, not by round-off.
        const double key = std::round(reaction[c] * 1e10);
        if (sel_[c] && !tried[c] && key < least) {
          least = key;
          next = c;
        }
      }
      if (next < 0) break;
      set_orbit(tried, next, 1);
      if (!removable(next)) continue;
      set_orbit(next, 0);
      const bool ok = holds(sel_);
      set_orbit(next, 1);
      if (!ok) continue;
      remove(next);
      take_minimax();
      reaction = (rp_.S * cur_.xC + rp_.g).rowwise().norm();
    }
  }

  // Merges: each anchor orbit a and one of the two nearest other anchor
  // orbits b of its component replaced by one of the three free candidates
  // nearest their midpoint, m, when that lowers the count and minimax
  // positions still hold delta -- or do with one more, smaller orbit
  // (mend). The descent only removes; the merges moved wave 18 -> 16,
  // station 16 -> 13, hypar (cable edges, 1%) 12 -> 10.
  void merge_pairs() {
    if (opt_.descent_iterations <= 0) return;
    std::vector<char> tried(nc_, 0);
    for (;;) {
      if (search_.out_of_budget() || out_of_work()) break;
      int a = -1;
      for (int c = 0; c < nc_ && a < 0; ++c)
        if (sel_[c] && !tried[c] && !required_[c]) a = c;
      if (a < 0) break;
      set_orbit(tried, a, 1);
      const int comp = rp_.component[rp_.cand[a]];
      bool merged = false;
      for (const int b : nearest_anchors(a, comp, 2)) {
        const Eigen::RowVector3d mid = 0.5 * (rp_.TC.row(a) + rp_.TC.row(b));
        // (one per orbit: two images of one candidate give the same set)
        for (const int m : nearest_where(mid, comp, 3, true, [&](int c) { return !sel_[c]; }))
          if ((merged = merge(a, b, m, comp, tried))) break;
        if (merged) break;
      }
    }
  }

  // Triples: three neighbouring anchor orbits (a and two of its three
  // nearest) replaced by two, each a third of the way from an end to the
  // middle one, when that lowers the count and holds -- after mend(), or
  // after moves of single orbits (move_until_holds). A merge joins two
  // anchors where a row of three wants two further apart: wave (cable
  // edges, 2%) 17 -> 16, tent (free edges, 5%) 29 -> 28.
  void merge_triples() {
    if (opt_.descent_iterations <= 0) return;
    // Most triples fail, a move's probes cost a minimax test each: at most
    // half of the descent's work (the rest stays for the respacing).
    work_cap_ = std::min(opt_.descent_work, descent_work_ + 0.5 * opt_.descent_work);
    std::set<std::vector<char>> tested;
    for (bool changed = true; changed;) {
      changed = false;
      for (int a = 0; a < nc_ && !changed; ++a) {
        if (!sel_[a] || required_[a] || rp_.orbit_of(a).front() != a) continue;
        if (search_.out_of_budget() || out_of_work()) break;  // (changed is false: the rounds end)
        const int comp = rp_.component[rp_.cand[a]];
        const std::vector<int> near = nearest_anchors(a, comp, 3);
        for (size_t i = 0; i < near.size() && !changed; ++i)
          for (size_t j = i + 1; j < near.size() && !changed; ++j)
            changed = merge_triple({a, near[i], near[j]}, comp, tested);
      }
    }
    work_cap_ = opt_.descent_work;
  }

  // The triple t of merge_triples(); true when applied. tested: the trial
  // sets seen.
  bool merge_triple(const std::array<int, 3>& t, int comp, std::set<std::vector<char>>& tested) {
    // The middle one: the least sum of distances to the other two.
    auto dist = [&](int x, int y) { return (rp_.TC.row(x) - rp_.TC.row(y)).norm(); };
    int mid = 0;
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const double d = dist(t[k], t[(k + 1) % 3]) + dist(t[k], t[(k + 2) % 3]);
      if (d < least - 1e-12) {
        least = d;
        mid = k;
      }
    }
    const Eigen::RowVector3d m = rp_.TC.row(t[mid]);
    const long before = std::count(sel_.begin(), sel_.end(), 1);
    std::vector<char> trial = sel_;
    for (const int x : t) set_orbit(trial, x, 0);
    for (const int end : {t[(mid + 1) % 3], t[(mid + 2) % 3]}) {
      const Eigen::RowVector3d p = (2 * rp_.TC.row(end) + m) / 3;
      const std::vector<int> q = nearest_where(p, comp, 1, true, [&](int c) { return !trial[c]; });
      if (q.empty()) return false;
      set_orbit(trial, q.front(), 1);
    }
    if (std::count(trial.begin(), trial.end(), 1) >= before || !tested.insert(trial).second) return false;
    MinimaxBound why;
    if (!holds(trial, &why) && mend(trial, why, before, comp) < 0 && !move_until_holds(trial, comp, before))
      return false;
    take(trial);
    return true;
  }

  // Moves of single orbits of a failing trial (fewer than `before`
  // anchors) to one of the 4 free candidates nearest to them, the first that
  // lowers the best worst deviation found (minimax_bound's upper), at most
  // 4 moves; true when trial then holds (trial is the set that holds).
  bool move_until_holds(std::vector<char>& trial, int comp, long before) {
    constexpr int kMoves = 4, kNear = 4;
    MinimaxBound cur = probe(trial);
    for (int move = 0; move < kMoves && cur.verdict != MinimaxBound::Verdict::Feasible; ++move) {
      bool improved = false;
      for (int o = 0; o < nc_ && !improved; ++o) {
        if (!trial[o] || required_[o] || rp_.orbit_of(o).front() != o || rp_.component[rp_.cand[o]] != comp) continue;
        for (const int q : nearest_where(rp_.TC.row(o), comp, kNear, true, [&](int c) { return !trial[c]; })) {
          if (search_.out_of_budget() || out_of_work()) return false;
          std::vector<char> next = trial;
          set_orbit(next, o, 0);
          set_orbit(next, q, 1);
          if (std::count(next.begin(), next.end(), 1) >= before) continue;
          MinimaxBound mb = probe(next);
          if (mb.verdict == MinimaxBound::Verdict::Feasible || mb.upper < cur.upper * (1 - 1e-6)) {
            trial = std::move(next);
            cur = std::move(mb);
            improved = true;
            break;
          }
        }
      }
      if (!improved) return false;
    }
    if (cur.verdict != MinimaxBound::Verdict::Feasible) return false;
    minimax_x_ = cur.x;
    weights_ = cur.weights;
    return true;
  }

  // The minimax test of holds() without its cuts (a failing set's upper
  // ranks the moves of move_until_holds); keeps nothing.
  MinimaxBound probe(const std::vector<char>& sel) {
    ++search_.stats.evaluations;
    MinimaxBound mb = minimax_bound(rp_, sel, search_.delta() * (1 - 1e-5), opt_.descent_iterations, weights_,
                                    work_cap_ - descent_work_);
    descent_work_ += mb.work;
    return mb;
  }

  // sel_ becomes trial, which holds at minimax_x_.
  void take(const std::vector<char>& trial) {
    for (int c = 0; c < nc_; ++c)
      if (!trial[c] && sel_[c]) remove(c);
    for (int c = 0; c < nc_; ++c)
      if (trial[c] && !sel_[c]) add(c);
    take_minimax();
  }

  // Orbits a and b replaced by m (and perhaps one more, see mend()) when
  // that lowers the count and holds; marks the new anchors tried.
  bool merge(int a, int b, int m, int comp, std::vector<char>& tried) {
    std::vector<char> trial = sel_;
    set_orbit(trial, a, 0);
    set_orbit(trial, b, 0);
    set_orbit(trial, m, 1);
    const long before = std::count(sel_.begin(), sel_.end(), 1);
    if (std::count(trial.begin(), trial.end(), 1) >= before) return false;
    int extra = -1;
    MinimaxBound why;
    if (!holds(trial, &why) && (extra = mend(trial, why, before, comp)) < 0) return false;
    take(trial);
    for (const int c : {m, extra})
      if (c >= 0) set_orbit(tried, c, 1);
    return true;
  }

  // Respacing along the boundary loops: a run of j consecutive anchors of a
  // loop (j = 2 .. kMaxRun, removable candidates) replaced by j - 1
  // candidates of the loop at even arc-length steps between the anchors
  // before and after the run, when that lowers the count and minimax
  // positions hold. A merge joins two anchors and leaves their neighbours
  // where they are; a free edge's sag wants them evenly spaced (sail4, free
  // edges, 3%: 8 anchors between the corners of each edge where 7 evenly
  // spaced hold).
  void respace() {
    if (opt_.descent_iterations <= 0) return;
    constexpr int kMaxRun = 10;
    std::vector<char> pinned(rp_.nv, 0);  // ground: held wherever the run goes
    for (const int v : rp_.ground) pinned[v] = 1;
    std::set<std::vector<char>> tested;
    for (const std::vector<int>& loop : rp_.boundary_loops) {
      const int n = static_cast<int>(loop.size());
      if (n < 3) continue;
      std::vector<double> arc(n + 1, 0.0);  // arc length from loop[0]
      for (int i = 0; i < n; ++i) arc[i + 1] = arc[i] + (rp_.T.row(loop[(i + 1) % n]) - rp_.T.row(loop[i])).norm();
      const double length = arc[n];
      auto forward = [&](int from, int to) {  // arc length from loop[from] on to loop[to]
        const double d = arc[to] - arc[from];
        return d > 0 ? d : d + length;
      };
      for (bool changed = true; changed;) {
        changed = false;
        std::vector<int> pins;  // loop positions of the anchors, in order
        for (int i = 0; i < n; ++i) {
          const int c = cand_index_[loop[i]];
          if (pinned[loop[i]] || (c >= 0 && sel_[c])) pins.push_back(i);
        }
        const int k = static_cast<int>(pins.size());
        for (int j = 2; j <= std::min(kMaxRun, k - 1) && !changed; ++j)
          for (int s = 0; s < k && !changed; ++s) {
            if (search_.out_of_budget() || out_of_work()) return;
            changed = respace_run(loop, pins, s, j, forward, tested);
          }
      }
    }
  }

  // The run pins[s + 1 .. s + j] (cyclic) of respace(): its anchors replaced
  // by j - 1 loop candidates at even steps from loop[pins[s]] to
  // loop[pins[s + j + 1]], each the free one nearest in arc length; true
  // when that lowers the count and holds (applied). tested: the trial
  // sets seen (a run and its mirror images give one set).
  template <class Forward>
  bool respace_run(const std::vector<int>& loop, const std::vector<int>& pins, int s, int j, Forward forward,
                   std::set<std::vector<char>>& tested) {
    const int k = static_cast<int>(pins.size()), n = static_cast<int>(loop.size());
    const int p = pins[s], q = pins[(s + j + 1) % k];
    std::vector<char> trial = sel_;
    for (int t = 1; t <= j; ++t) {
      const int c = cand_index_[loop[pins[(s + t) % k]]];
      if (c < 0 || required_[c]) return false;
      set_orbit(trial, c, 0);
    }
    const double span = forward(p, q);  // p == q (the run is every other anchor): the whole loop
    for (int t = 1; t < j; ++t) {
      const double want = span * t / j;
      int best = -1;
      double gap = std::numeric_limits<double>::infinity();
      for (int i = (p + 1) % n; i != q; i = (i + 1) % n) {
        const int c = cand_index_[loop[i]];
        if (c < 0 || trial[c]) continue;
        const double d = std::abs(forward(p, i) - want);
        if (d < gap - 1e-12) {
          gap = d;
          best = c;
        }
      }
      if (best < 0) return false;
      set_orbit(trial, best, 1);
    }
    if (std::count(trial.begin(), trial.end(), 1) >= std::count(sel_.begin(), sel_.end(), 1)) return false;
    if (!tested.insert(trial).second || !holds(trial)) return false;
    take(trial);
    return true;
  }

  // Up to k anchors of component comp nearest to anchor a (removable ones,
  // one per orbit, not a's).
  std::vector<int> nearest_anchors(int a, int comp, int k) const {
    const std::vector<int>& own = rp_.orbit_of(a);
    return nearest_where(rp_.TC.row(a), comp, k, true, [&](int c) {
      return sel_[c] && !required_[c] && std::find(own.begin(), own.end(), c) == own.end();
    });
  }

  // A merge that failed (trial; why: its test): one more orbit that
  // still leaves fewer than `before` anchors. Tried, up to 6, the smallest
  // orbits first: the certificate's support when it proved the trial
  // infeasible (the largest loads first), then the candidates nearest the
  // vertex farthest out at the best positions found. Returns the one with
  // which the trial holds (trial keeps it), else -1. (hypar, cable edges,
  // 1%: two orbits of 4 on the edges become one near their midpoints and 2
  // on the seam, 12 -> 10, the optimum.)
  int mend(std::vector<char>& trial, const MinimaxBound& why, long before, int comp) {
    if (why.x.rows() == 0) return -1;
    const long count = std::count(trial.begin(), trial.end(), 1);
    Eigen::Index far = 0;
    all_deviations(rp_, why.x).maxCoeff(&far);
    std::vector<std::tuple<int, double, int>> options;  // (anchors it adds, rank, candidate)
    std::vector<char> offered(nc_, 0);
    auto offer = [&](int c, double rank) {
      if (trial[c] || offered[c] || rp_.component[rp_.cand[c]] != comp) return;
      set_orbit(offered, c, 1);  // its images give the same set
      int added = 0;
      for (const int o : rp_.orbit_of(c)) added += !trial[o];
      if (count + added < before) options.emplace_back(added, rank, c);
    };
    const std::vector<double>& load = why.support_load;
    const double top = load.empty() ? 0 : *std::max_element(load.begin(), load.end());
    // Ranks rounded so that ties (symmetric meshes) break by index, not by round-off.
    for (size_t k = 0; k < why.support.size(); ++k)
      offer(why.support[k], top > 0 ? -std::round(load[k] / top * 1e6) : 0.0);
    for (const int c : nearest(static_cast<int>(far), 3 * opt_.greedy_trials, -1))
      offer(c, 1e6 + std::round((rp_.TC.row(c) - rp_.T.row(far)).norm() * 1e6));
    std::sort(options.begin(), options.end());
    for (size_t k = 0; k < options.size() && k < 6; ++k) {
      const int c = std::get<2>(options[k]);
      set_orbit(trial, c, 1);
      if (holds(trial)) return c;
      set_orbit(trial, c, 0);
    }
    return -1;
  }

  // Minimax positions spread the deviation: many vertices end near delta.
  // The positions closest to the targets within delta leave only those that
  // must be there (and more room to the developability loop).
  void settle() {
    if (!at_minimax_) return;
    Search::Eval closest = search_.closest_within(sel_, 3 * opt_.repair_iterations);
    if (closest.feasible()) cur_ = std::move(closest);
  }

  // The paper's objective E_approx + w_anchor |A| (eq. 3): add an anchor
  // (orbit) near the worst vertex while one lowers the squared deviation
  // sum by more than w_anchor per anchor it adds. With the default
  // w_anchor = 10 (diagonal units) an anchor outweighs any E_approx, so this
  // adds none; a small w_anchor buys a closer membrane with more anchors.
  void buy_anchors() {
    if (!cur_.full) cur_ = search_.full(sel_);
    // No anchor can lower the sum by more than the sum itself: skip the
    // search when w_anchor exceeds it (always, at the default).
    while (cur_.feasible() && cur_.full && opt_.w_anchor < cur_.energy && !search_.out_of_budget()) {
      double best_gain = 0;
      int best_c = -1;
      Search::Eval best_ev;
      for (const int c : nearest(cur_.worst, opt_.greedy_trials, -1)) {
        if (search_.out_of_budget()) break;
        int added = 0;
        for (const int o : rp_.orbit_of(c)) added += !sel_[o];
        set_orbit(c, 1);
        Search::Eval ev = search_.full_repaired(sel_);
        set_orbit(c, 0);
        const double gain = cur_.energy - ev.energy - opt_.w_anchor * added;
        if (ev.feasible() && gain > best_gain) {
          best_gain = gain;
          best_c = c;
          best_ev = std::move(ev);
        }
      }
      if (best_c < 0) break;
      add(best_c);
      cur_ = std::move(best_ev);
      ++search_.stats.iterations;
    }
  }

  MembraneResult finish(const std::vector<char>& chosen, const Search::Eval& ev) const {
    MembraneResult res = make_result(rp_, chosen, ev.xC, opt_);
    res.stats = search_.stats;
    res.stats.setup_time_s = rp_.setup_time_s;
    res.stats.time_s = seconds_since(t0_);
    return res;
  }

  const ReducedProblem& rp_;
  const MembraneOptions& opt_;
  Clock::time_point t0_;
  int nc_ = 0;
  Search search_;
  std::vector<char> sel_;         ///< per candidate: selected as an anchor
  std::vector<int> order_;        ///< selected candidates in order of addition
  std::vector<int> comp_count_;   ///< selected anchors per component
  std::vector<char> required_;    ///< per candidate: may not be removed
  std::vector<int> cand_index_;   ///< per vertex: its candidate index, or -1
  Search::Eval cur_;              ///< the evaluation of sel_
  Eigen::MatrixX3d minimax_x_;    ///< positions of the last set holds() accepted
  Eigen::VectorXd weights_;       ///< and Lawson's weights there (the next test's start)
  std::vector<MinimaxBound> cuts_;  ///< the tests holds() proved infeasible
  double descent_work_ = 0;       ///< multiply-adds of holds() so far
  double work_cap_ = 0;           ///< where the descent's moves stop (opt_.descent_work, less in merge_triples)
  bool at_minimax_ = false;       ///< cur_ holds minimax positions
};

}  // namespace

MembraneResult select_fast(const ReducedProblem& rp, const MembraneOptions& opt) { return Greedy(rp, opt).run(); }

}  // namespace velum::detail
