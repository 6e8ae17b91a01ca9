// Exact anchor selection and the lower bound on the anchor count (paper 4.1,
// eq. 5), by logic-based Benders decomposition on the reduced problem
// (reduced_problem.cpp has the reduction). Open solvers only: Clp for the
// subproblem LPs, CBC for the master.
//
// Feasibility is monotone: if positions within delta exist for an anchor set
// A, they exist for every superset (the extra anchors stay where they are).
// So the problem is "the smallest set that is not infeasible", and every
// infeasible set yields a cut that any feasible set must satisfy.
//
// Subproblem (AnchorLP): is there x_C with the reduced equations
// (S x_C + g)_c = 0 at every candidate c not in A (paper eq. 1; the anchors'
// positions are free, eq. 5) and |x_i - t_i| <= r at every vertex?
//   1. The minimax bracket (minimax_bound.cpp): the fast path's least-
//      squares positions of A, then Lawson's reweighted least squares on
//      the rows in play (every candidate and the vertices near the worst
//      least-squares deviation; the others join when they come beyond r), for a
//      witness (within r at every vertex: feasible, no LP needed), and from
//      each of its iterates a dual certificate whose bound is computed in
//      plain arithmetic, so that a proof does not rest on a solver; the
//      certificate's multipliers of least weight are dropped while the proof
//      holds, which gives small cuts at once. It decides most sets in
//      milliseconds (dome, cable edges, 2%: 2 900 of 3 700 sets feasible,
//      720 infeasible, the rest left to the LPs below). A set it leaves
//      undecided while a cut is shrunk is not given to the LPs: its member
//      stays in the cut.
//   2. Outer LP over x_C (a membrane vertex i used by a row gets its own
//      columns y_i and the 3 dense rows y_i = B_i x_C + X0_i, so that its
//      polytope rows stay sparse; measured 5x faster than dense rows): each
//      equation row gets elastic slacks p, m >= 0 of cost 1; every ball is
//      relaxed to the polytope of the 13 directions of the cube (axes, face
//      and body diagonals) plus the target's normal, |n . (x_i - t_i)| <= r,
//      rows added only where the LP point leaves them (lazily, the worst 40
//      vertices per round). The polytope contains the ball, so:
//      optimum > 0 proves A infeasible. The proof is not the solver's word:
//      the weak-duality bound of the LP's multipliers is computed here
//      (safe_dual_bound) and must be positive too, else the verdict is
//      Unknown. LP duality gives the certificate:
//      equation rows with a zero dual can be dropped without lowering the
//      optimum, so the non-anchors with a non-zero dual are infeasible as
//      non-anchors whatever the others do, and every feasible set has an
//      anchor among them: the cut sum_{c in support} b_c >= 1.
//   3. Inner LP: the same rows at r / 1.12809 (the polytope's inradius over
//      circumradius), inside the ball: a feasible point is a witness.
//   4. Between the two: tangent planes n . (x_i - t_i) <= r at the balls the
//      outer point leaves (Kelley), a few rounds, then Unknown.
// The rows are valid for every anchor set and stay in the LP.
// A cut is shrunk towards an irreducible one: the 4, 8, 16, ... support
// members nearest the worst vertex alone as non-anchors while that stays
// infeasible, then a deletion filter in halving chunks from the farthest
// member on (only step 1 there: a chunk goes when the rest stays
// provably infeasible). Small cuts ("one anchor among these five
// candidates near the sag") are what make the master's bound tight.
// An Unknown verdict on a master's solution excludes that set without a
// proof: the search then claims only the bound it had before that (the
// master's optimum over proven cuts).
//
// Master: min sum_o |o| b_o over the orbits o (a candidate and its mirror
// images decided together; single candidates without symmetry), b binary,
// subject to every cut, with CBC and the incumbent as cutoff. Its optimum is
// a lower bound on the anchor count of every feasible set (every cut is
// valid), and it never falls (cuts are only added): the last optimum is a
// row of the next master, and a cover of that weight that a few swaps of
// the last solution reach is an optimum without CBC. Its solution is
// tested: feasible means optimal (bound = count);
// infeasible gives the next cuts: the cut's orbits are anchored too and the
// set tested again, so that one master solution yields up to kMoreCuts
// disjoint cuts. Before the loop, a descent from the incumbent (the fast
// solver's answer): each of its anchors (orbits) left out in turn; a set
// that still holds (its anchors moved off their least-squares positions)
// is the new incumbent, one that fails seeds a cut. At each new bound the
// fast search is also started from the master's (infeasible) solution,
// which meets every cut so far; a smaller set it finds that passes the
// test here is the new incumbent (wave, cable edges, 2%: 17 -> 16 anchors
// within 60 s; tent, free edges, 5%: 29 -> 28).
//
// Tolerances: r = delta (1 - 1e-5) for the rows and columns, an LP optimum
// above 1e-6 r max_c S_cc counts as positive. A proof therefore holds for
// delta up to a relative 1e-5, about the LP's own feasibility tolerance.
// Each LP is solved from scratch on a fresh unscaled copy (with presolve):
// warm dual re-solves were slower on these dense, degenerate LPs, and the
// kept LP re-solved, or scaled, gave wrong optima (solve_polytope).
#include <CbcModel.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>

#include <Eigen/Cholesky>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/membrane/exact_selection.hpp"
#include "velum/membrane/fast_selection.hpp"
#include "velum/membrane/minimax_bound.hpp"
#include "velum/membrane/solver_polls.hpp"

namespace velum::detail {

namespace {

/// A lower bound on the optimum of the LP min c^T z, L <= A z <= U,
/// l <= z <= u held by `lp`, from its row multipliers by weak duality:
///   c^T z = d^T z + y^T A z >= sum_j min(d_j l_j, d_j u_j) + sum_i min(y_i L_i, y_i U_i),
/// d = c - A^T y, computed here so that a proof does not rest on the
/// solver's word. y: the solver's duals, those below 1e-9 set to zero, those
/// of the first `slack_rows` rows (each with its own elastic pair +-1 of
/// cost 1) clamped to [-1, 1], those against an infinite row bound zeroed;
/// returned in y. -inf when a column with an infinite bound is left with a
/// reduced cost of the wrong sign.
double safe_dual_bound(const OsiClpSolverInterface& lp, int slack_rows, std::vector<double>& y) {
  const int m = lp.getNumRows(), n = lp.getNumCols();
  const double *rl = lp.getRowLower(), *ru = lp.getRowUpper();
  const double *cl = lp.getColLower(), *cu = lp.getColUpper(), *c = lp.getObjCoefficients();
  const double inf = lp.getInfinity();
  y.assign(lp.getRowPrice(), lp.getRowPrice() + m);
  double bound = 0;
  for (int i = 0; i < m; ++i) {
    if (std::abs(y[i]) < 1e-9) y[i] = 0;
    if (i < slack_rows) y[i] = std::clamp(y[i], -1.0, 1.0);
    if ((y[i] > 0 && rl[i] <= -inf) || (y[i] < 0 && ru[i] >= inf)) y[i] = 0;
    if (y[i] != 0) bound += y[i] * (y[i] > 0 ? rl[i] : ru[i]);
  }
  std::vector<double> aty(n, 0.0);
  lp.getMatrixByCol()->transposeTimes(y.data(), aty.data());
  for (int j = 0; j < n; ++j) {
    const double d = c[j] - aty[j];
    if (d > 0) {
      if (cl[j] <= -inf) return -inf;
      bound += d * cl[j];
    } else if (d < 0) {
      if (cu[j] >= inf) return -inf;
      bound += d * cu[j];
    }
  }
  return bound;
}

/// Feasibility of anchor sets with free anchor positions (see the top).
class AnchorLP {
public:
  enum class Verdict { Feasible, Infeasible, Unknown };
  struct Check {
    Verdict verdict = Verdict::Unknown;
    Eigen::MatrixX3d x;        ///< #C by 3 candidate positions (Feasible)
    std::vector<int> support;  ///< candidates of the certificate (Infeasible), sorted
    int worst = -1;            ///< vertex of the largest deviation at Lawson's first iterate (Infeasible)
  };

  AnchorLP(const ReducedProblem& rp, double radius) : rp_(rp), r_(radius) {
    const int nc = rp.num_c();
    const int ncols = 9 * nc;  // x, p, m
    CoinPackedMatrix A(false, 0, 0);
    A.setDimensions(0, ncols);
    std::vector<double> collb(ncols, 0.0), colub(ncols, inf()), obj(ncols, 0.0), rowlb, rowub;
    double s_max = 0;
    for (int c = 0; c < nc; ++c) {
      s_max = std::max(s_max, std::abs(rp.S(c, c)));
      for (int k = 0; k < 3; ++k) {
        collb[x_col(c, k)] = rp.TC(c, k) - r_;
        colub[x_col(c, k)] = rp.TC(c, k) + r_;
        obj[p_col(c, k)] = obj[m_col(c, k)] = 1;
      }
    }
    std::vector<int> ind;
    std::vector<double> val;
    for (int c = 0; c < nc; ++c)
      for (int k = 0; k < 3; ++k) {
        ind.clear();
        val.clear();
        for (int j = 0; j < nc; ++j)
          if (std::abs(rp.S(c, j)) > 1e-14) {
            ind.push_back(x_col(j, k));
            val.push_back(rp.S(c, j));
          }
        ind.push_back(p_col(c, k));
        val.push_back(1.0);
        ind.push_back(m_col(c, k));
        val.push_back(-1.0);
        A.appendRow(static_cast<int>(ind.size()), ind.data(), val.data());
        rowlb.push_back(-rp.g(c, k));
        rowub.push_back(-rp.g(c, k));
      }
    lp_.messageHandler()->setLogLevel(0);
    lp_.loadProblem(A, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
    eps_ = 1e-6 * r_ * std::max(s_max, 1e-12);
    normals_ = vertex_normals(TriMesh{rp.T, rp.F});
    has_.assign(rp.nv, 0);
    n_of_.assign(rp.nv, -1);
    for (int i = 0; i < rp.num_n(); ++i) n_of_[rp.rest[i]] = i;
    c_of_.assign(rp.nv, -1);
    for (int c = 0; c < nc; ++c) c_of_[rp.cand[c]] = c;
    y_col_.assign(rp.num_n(), -1);
  }

  /// Is the anchor set sel (per candidate, nonzero = anchor) feasible?
  /// decide = false: only prove infeasibility, as the shrinking of cuts
  /// needs (Unknown unless a proof or a witness comes without a dense LP).
  Check check(const std::vector<char>& sel, bool decide = true) {
    ++checks;
    const int nc = rp_.num_c();
    Check out;
    // A witness or a proof without an LP, mostly: the least squares of the
    // fast path, then reweighted, and the dual certificates of its iterates
    // (minimax_bound.cpp).
    if (std::find(sel.begin(), sel.end(), 1) != sel.end() || !rp_.ground.empty()) {
      std::optional<MinimaxBound> mb;
      try {
        // Lawson's rows in play from the least squares (lawson_start): far
        // fewer than every vertex, so that a set with many anchors is
        // decided in a fraction of the time (vault, cable edges, 5%: proven
        // in 8.7 s instead of 38 s). A cut being shrunk (!decide) wants a
        // proof only: its test gives up once the certificate's bound rises
        // too slowly to prove within kShrinkIterations (proof_only), and a
        // member left undecided stays in the cut (minimax_bound.cpp has
        // the measurements behind the rule).
        const Eigen::VectorXd start = lawson_start(rp_, all_deviations(rp_, solve_subset(rp_, sel)), r_);
        mb = minimax_bound(rp_, sel, r_, decide ? 300 : kShrinkIterations, start,
                           std::numeric_limits<double>::infinity(), /*proof_only=*/!decide);
      } catch (const SolverError&) {
        // a component without anchor: no witness, no certificate
      }
      if (mb) {
        out.worst = mb->worst;
        if (mb->verdict == MinimaxBound::Verdict::Feasible) {
          out.verdict = Verdict::Feasible;
          out.x = std::move(mb->x);
          return out;
        }
        if (mb->verdict == MinimaxBound::Verdict::Infeasible) {
          out.verdict = Verdict::Infeasible;
          out.support = std::move(mb->support);
          return out;
        }
        // Undecided, and only a proof wanted (the shrinking of a cut): the
        // dense LP costs seconds here, so the member stays in the cut.
        if (!decide) return out;
      }
    }
    for (int c = 0; c < nc; ++c)
      for (int k = 0; k < 3; ++k) {
        const double b = -rp_.g(c, k);
        lp_.setRowBounds(3 * c + k, sel[c] ? -inf() : b, sel[c] ? inf() : b);
      }
    // Outer: a polytope around each ball (radius r). Infeasible = proof.
    set_radius(r_);
    Verdict v = solve_polytope(sel, out);
    if (v != Verdict::Feasible || !decide) {
      out.verdict = v == Verdict::Infeasible ? v : Verdict::Unknown;
      return out;
    }
    // Inner: the same polytope shrunk into the ball. Feasible = witness.
    set_radius(r_ / kCircumradius);
    v = solve_polytope(sel, out);
    set_radius(r_);
    if (v == Verdict::Feasible) {
      out.verdict = v;
      out.x = lp_point();
      return out;
    }
    // In between: tangent planes of the balls the outer point leaves.
    out.support.clear();
    for (int round = 0; round < kPlaneRounds; ++round) {
      v = solve_polytope(sel, out);
      if (v != Verdict::Feasible) break;
      if (add_planes() == 0) {
        out.verdict = Verdict::Feasible;
        out.x = lp_point();
        return out;
      }
    }
    out.verdict = v == Verdict::Infeasible ? Verdict::Infeasible : Verdict::Unknown;
    return out;
  }

  /// No LP is started after this time, and none runs past it (Unknown).
  void set_deadline(Clock::time_point t) { deadline_ = t; }
  /// Called during each LP solve (it may throw, which ends the solve and
  /// leaves check by that exception): a long solve still lets the search
  /// report its progress and stop at a Ctrl-C.
  void set_poll(const std::function<void()>* poll) { poll_ = poll; }

  int checks = 0;  ///< sets tested

private:
  static constexpr int kShrinkIterations = 100;  ///< Lawson's iterations at most for a cut's member (see check)
  static constexpr int kMaxRounds = 30;
  static constexpr int kPlaneRounds = 30;
  /// Circumradius over inradius of the polytope of the 13 directions.
  static constexpr double kCircumradius = 1.1280928107595818;
  static constexpr int kVerticesPerRound = 40;
  static constexpr int kDirections = 14;  ///< 13 of the cube, then the vertex normal
  /// Direction f at vertex v (zero for a normal that is missing; the
  /// candidates' axes are their column bounds).
  Eigen::RowVector3d direction(int v, int f) const {
    if (f == 13)
      return normals_.row(v).squaredNorm() > 0.5 ? Eigen::RowVector3d(normals_.row(v)) : Eigen::RowVector3d::Zero();
    const Eigen::RowVector3d& n = directions()[f];
    if (c_of_[v] >= 0 && (n.array() != 0).count() == 1) return Eigen::RowVector3d::Zero();
    return n;
  }
  struct BoundRow {
    int row;
    double center;  ///< the row's value at the target
  };

  static double inf() { return COIN_DBL_MAX; }
  static int x_col(int c, int k) { return 3 * c + k; }
  int p_col(int c, int k) const { return 3 * rp_.num_c() + 3 * c + k; }
  int m_col(int c, int k) const { return 6 * rp_.num_c() + 3 * c + k; }

  /// The 13 directions of the cube's axes, face and body diagonals (one of each +- pair).
  static const std::vector<Eigen::RowVector3d>& directions() {
    static const std::vector<Eigen::RowVector3d> dirs = [] {
      std::vector<Eigen::RowVector3d> d;
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const double first = a != 0 ? a : (b != 0 ? b : c);
            if (first > 0) d.push_back(Eigen::RowVector3d(a, b, c).normalized());
          }
      return d;
    }();
    return dirs;
  }

  /// Box and polytope rows at radius rho (the planes stay at r).
  void set_radius(double rho) {
    rho_ = rho;
    for (int c = 0; c < rp_.num_c(); ++c)
      for (int k = 0; k < 3; ++k) lp_.setColBounds(x_col(c, k), rp_.TC(c, k) - rho, rp_.TC(c, k) + rho);
    for (const int i : with_y_)
      for (int k = 0; k < 3; ++k) lp_.setColBounds(y_col_[i] + k, rp_.TN(i, k) - rho, rp_.TN(i, k) + rho);
    for (const BoundRow& b : bound_rows_) lp_.setRowBounds(b.row, b.center - rho, b.center + rho);
  }

  /// Deviations d_v = x_v - t_v of every vertex at the candidate positions x (ground: 0).
  Eigen::MatrixX3d deviations(const Eigen::MatrixX3d& x) const {
    Eigen::MatrixX3d D = Eigen::MatrixX3d::Zero(rp_.nv, 3);
    if (rp_.num_n() > 0) D(rp_.rest, Eigen::all) = membrane_positions(rp_, x) - rp_.TN;
    D(rp_.cand, Eigen::all) = x - rp_.TC;
    return D;
  }

  /// Adds the row n . d_v in [center - lo, center + hi] (in terms of x).
  void add_row(int v, const Eigen::RowVector3d& n, bool rebound, double lo, double hi) {
    CoinPackedVector row;
    double center;
    if (c_of_[v] >= 0) {
      const int c = c_of_[v];
      for (int k = 0; k < 3; ++k)
        if (n[k] != 0) row.insert(x_col(c, k), n[k]);
      center = n.dot(rp_.TC.row(c));
    } else {
      // On the vertex's own columns y_i (sparse), defined once by y_i = B_i x + X0_i.
      const int i = n_of_[v];
      const int y = ensure_y(i);
      for (int k = 0; k < 3; ++k)
        if (n[k] != 0) row.insert(y + k, n[k]);
      center = n.dot(rp_.TN.row(i));
    }
    if (rebound) bound_rows_.push_back({lp_.getNumRows() + static_cast<int>(pending_.size()), center});
    pending_.push_back(std::move(row));
    pending_lb_.push_back(lo >= inf() ? -inf() : center - lo);
    pending_ub_.push_back(center + hi);
  }

  /// The first of the 3 columns y_i of membrane vertex i (added with their
  /// box |y - t| <= rho and the 3 dense rows y_i = B_i x + X0_i on first use).
  int ensure_y(int i) {
    if (y_col_[i] >= 0) return y_col_[i];
    const int first = lp_.getNumCols();
    const CoinPackedVector empty;
    for (int k = 0; k < 3; ++k) lp_.addCol(empty, rp_.TN(i, k) - rho_, rp_.TN(i, k) + rho_, 0.0);
    y_col_[i] = first;
    with_y_.push_back(i);
    for (int k = 0; k < 3; ++k) {
      CoinPackedVector row;
      for (int c = 0; c < rp_.num_c(); ++c) {
        const double b = rp_.B(i, c);
        if (std::abs(b) >= 1e-13) row.insert(x_col(c, k), b);
      }
      row.insert(first + k, -1.0);
      pending_.push_back(std::move(row));
      pending_lb_.push_back(-rp_.X0(i, k));
      pending_ub_.push_back(-rp_.X0(i, k));
    }
    return first;
  }

  /// Adds the pending rows in one call (one by one is quadratic in Clp).
  void flush_rows() {
    if (pending_.empty()) return;
    std::vector<const CoinPackedVectorBase*> ptr;
    for (const auto& r : pending_) ptr.push_back(&r);
    lp_.addRows(static_cast<int>(ptr.size()), ptr.data(), pending_lb_.data(), pending_ub_.data());
    pending_.clear();
    pending_lb_.clear();
    pending_ub_.clear();
  }

  /// Solves with the polytopes at the current radius, adding the polytope
  /// of each vertex the LP point leaves it. Feasible: the point is in every
  /// polytope; Infeasible: out has the certificate.
  Verdict solve_polytope(const std::vector<char>& sel, Check& out) {
    const int nc = rp_.num_c();
    for (int round = 0; round < kMaxRounds; ++round) {
      // Each solve on a fresh unscaled copy of the LP, from scratch: the
      // kept LP, re-solved after its bounds and rows changed, reported
      // optima up to 0.05 where the same LP loaded anew has optimum 0
      // (measured on the hypar with edge cables: 25 of the 40 positive optima
      // its duals did not back in one search), and scaled solves stopped at
      // wrong optima.
      if (Clock::now() > deadline_) return Verdict::Unknown;
      solve_fresh(std::max(0.01, std::chrono::duration<double>(deadline_ - Clock::now()).count()));
      // The rows that hold for every set (the membrane vertices' y rows, the
      // polytopes) conflict: no set is feasible.
      if (fresh_.isProvenPrimalInfeasible()) {
        out.support.clear();
        return Verdict::Infeasible;
      }
      if (!fresh_.isProvenOptimal()) return Verdict::Unknown;
      if (fresh_.getObjValue() > eps_) {
        // The proof is the weak-duality bound of the multipliers, not the
        // solver's optimum.
        std::vector<double> y;
        if (!(safe_dual_bound(fresh_, 3 * nc, y) > eps_)) return Verdict::Unknown;
        out.support.clear();
        for (int c = 0; c < nc; ++c)
          if (!sel[c] && (y[3 * c] != 0 || y[3 * c + 1] != 0 || y[3 * c + 2] != 0)) out.support.push_back(c);
        return Verdict::Infeasible;
      }
      const Eigen::MatrixX3d D = deviations(lp_point());
      const double limit = rho_ * (1 + 1e-7);
      // The directions (13 + the normal) the point violates, at the worst
      // vertices first (each membrane vertex also costs 3 dense y rows).
      std::vector<std::pair<double, int>> worst;
      for (int v = 0; v < rp_.nv; ++v) {
        if (c_of_[v] < 0 && n_of_[v] < 0) continue;
        double m = 0;
        for (int f = 0; f < kDirections; ++f)
          if (!(has_[v] & (1u << f))) m = std::max(m, std::abs(direction(v, f).dot(D.row(v))));
        if (m > limit) worst.emplace_back(-m, v);
      }
      const size_t keep = std::min<size_t>(worst.size(), kVerticesPerRound);
      std::partial_sort(worst.begin(), worst.begin() + keep, worst.end());
      int added = 0;
      for (size_t q = 0; q < keep; ++q) {
        const int v = worst[q].second;
        for (int f = 0; f < kDirections; ++f) {
          const Eigen::RowVector3d n = direction(v, f);
          if ((has_[v] & (1u << f)) || !(std::abs(n.dot(D.row(v))) > limit)) continue;
          if (f < 13 && (directions()[f].array() != 0).count() == 1) {
            ensure_y(n_of_[v]);  // the axes of a membrane vertex: the bounds of its y columns
            for (int a = 0; a < 13; ++a)
              if ((directions()[a].array() != 0).count() == 1) has_[v] |= 1u << a;
            continue;
          }
          has_[v] |= 1u << f;
          add_row(v, n, true, rho_, rho_);
        }
        ++added;
      }
      flush_rows();
      if (added == 0) return Verdict::Feasible;
    }
    return Verdict::Unknown;
  }

  /// Solves a fresh unscaled copy of lp_.
  void solve_fresh(double seconds) {
    fresh_ = OsiClpSolverInterface();
    fresh_.messageHandler()->setLogLevel(0);
    fresh_.loadProblem(*lp_.getMatrixByRow(), lp_.getColLower(), lp_.getColUpper(), lp_.getObjCoefficients(),
                       lp_.getRowLower(), lp_.getRowUpper());
    fresh_.getModelPtr()->scaling(0);
    fresh_.getModelPtr()->setMaximumSeconds(seconds);
    keep_our_signal_handlers(fresh_);
    initial_solve_polled(fresh_, poll_);
  }

  Eigen::MatrixX3d lp_point() const {
    const double* sol = fresh_.getColSolution();
    Eigen::MatrixX3d x(rp_.num_c(), 3);
    for (int c = 0; c < rp_.num_c(); ++c)
      for (int k = 0; k < 3; ++k) x(c, k) = sol[x_col(c, k)];
    return x;
  }

  /// Tangent planes n . d_v <= r at the balls the LP point leaves; their number.
  int add_planes() {
    const Eigen::MatrixX3d D = deviations(lp_point());
    int added = 0;
    for (int v = 0; v < rp_.nv; ++v) {
      const double len = D.row(v).norm();
      // r (1 + 9e-6) is still below delta: a point within it is a witness.
      if (!(len > r_ * (1 + 9e-6))) continue;
      add_row(v, D.row(v) / len, false, inf(), r_);
      ++added;
    }
    flush_rows();
    return added;
  }

  const ReducedProblem& rp_;
  double r_, rho_ = 0, eps_ = 0;
  Eigen::MatrixX3d normals_;
  std::vector<int> n_of_, c_of_;
  std::vector<int> y_col_;     ///< per membrane vertex, its first y column (-1: none yet)
  std::vector<int> with_y_;    ///< membrane vertices with y columns
  std::vector<unsigned> has_;  ///< per vertex, the directions in the LP (bits)
  std::vector<BoundRow> bound_rows_;
  std::vector<CoinPackedVector> pending_;
  std::vector<double> pending_lb_, pending_ub_;
  OsiClpSolverInterface lp_;     ///< the LP, its rows added lazily (never solved itself)
  OsiClpSolverInterface fresh_;  ///< the last solve: a fresh copy of lp_
  Clock::time_point deadline_ = Clock::time_point::max();
  const std::function<void()>* poll_ = nullptr;  ///< (set_poll; null: none)
};

/// Candidate positions with the anchors' positions taken from x and the
/// membrane candidates re-solved exactly (exact equilibrium).
Eigen::MatrixX3d project(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixX3d& x) {
  std::vector<int> P, U;
  for (int c = 0; c < rp.num_c(); ++c) (sel[c] ? P : U).push_back(c);
  Eigen::MatrixX3d out = x;
  if (U.empty()) return out;
  Eigen::MatrixX3d rhs = -rp.g(U, Eigen::all);
  if (!P.empty()) rhs -= rp.S(U, P) * x(P, Eigen::all);
  Eigen::LLT<Eigen::MatrixXd> suu(rp.S(U, U));
  if (suu.info() != Eigen::Success) return out;
  const Eigen::MatrixXd xu = suu.solve(Eigen::MatrixXd(rhs));
  out(U, Eigen::all) = xu;
  return out;
}

/// The orbits as the master's variables.
struct Orbits {
  std::vector<std::vector<int>> members;  ///< per orbit, its candidates
  std::vector<int> of;                    ///< per candidate, its orbit
  std::vector<char> required;             ///< per orbit
  explicit Orbits(const ReducedProblem& rp, const std::vector<int>& required_vertices) {
    const int nc = rp.num_c();
    of.assign(nc, -1);
    for (int c = 0; c < nc; ++c) {
      if (of[c] >= 0) continue;
      const int o = static_cast<int>(members.size());
      members.emplace_back();
      for (const int m : rp.orbit_of(c)) {
        of[m] = o;
        members.back().push_back(m);
      }
      std::sort(members.back().begin(), members.back().end());
    }
    required.assign(members.size(), 0);
    for (const int v : required_vertices) {
      const auto it = std::lower_bound(rp.cand.begin(), rp.cand.end(), v);
      if (it != rp.cand.end() && *it == v) required[of[it - rp.cand.begin()]] = 1;
    }
  }
  int size() const { return static_cast<int>(members.size()); }
  int weight(int o) const { return static_cast<int>(members[o].size()); }
  /// Anchors of a set of orbits (the required ones included).
  int weight(const std::vector<char>& chosen) const {
    int w = 0;
    for (int o = 0; o < size(); ++o)
      if (chosen[o] || required[o]) w += weight(o);
    return w;
  }
  /// The orbits that touch a set of candidates, sorted.
  std::vector<int> touching(const std::vector<int>& cands) const {
    std::vector<int> out;
    for (const int c : cands) out.push_back(of[c]);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  /// Candidate selection of a set of orbits.
  std::vector<char> selection(const std::vector<char>& chosen, int nc) const {
    std::vector<char> sel(nc, 0);
    for (int o = 0; o < size(); ++o)
      if (chosen[o] || required[o])
        for (const int c : members[o]) sel[c] = 1;
    return sel;
  }
};

struct MasterSolution {
  enum class Status { Optimal, NoneBelowCutoff, Limit } status = Status::Limit;
  std::vector<char> chosen;  ///< per orbit
  double value = 0;          ///< objective (Optimal)
  double bound = 0;          ///< CBC's best bound
};

/// min sum_o weight(o) b_o subject to the cuts, solutions below cutoff only.
/// at_least: a known lower bound on that minimum (the last master's: cuts
/// are only added), given to CBC as the row sum_o weight(o) b_o >= at_least
/// so that a solution there ends the search at once. poll (when set) is
/// called at every node of the branch and bound, as the LPs' poll.
MasterSolution solve_master(const Orbits& orbits, const std::vector<std::vector<int>>& cuts, double cutoff,
                            double seconds, double at_least, const std::function<void()>* poll) {
  const int n = orbits.size();
  CoinPackedMatrix A(false, 0, 0);
  A.setDimensions(0, n);
  std::vector<double> ones;
  for (const auto& cut : cuts) {
    ones.assign(cut.size(), 1.0);
    A.appendRow(static_cast<int>(cut.size()), cut.data(), ones.data());
  }
  std::vector<double> collb(n, 0.0), colub(n, 1.0), obj(n), rowlb(cuts.size(), 1.0), rowub(cuts.size(), COIN_DBL_MAX);
  for (int o = 0; o < n; ++o) {
    obj[o] = orbits.weight(o);
    if (orbits.required[o]) collb[o] = 1;
  }
  if (at_least > 0) {
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    A.appendRow(n, all.data(), obj.data());
    rowlb.push_back(at_least);
    rowub.push_back(COIN_DBL_MAX);
  }
  OsiClpSolverInterface si;
  si.messageHandler()->setLogLevel(0);
  si.loadProblem(A, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
  for (int o = 0; o < n; ++o) si.setInteger(o);
  keep_our_signal_handlers(si);  // (CbcModel solves clones of si)
  CbcModel model(si);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  model.setUseElapsedTime(true);
  model.setMaximumSeconds(std::max(0.01, seconds));
  model.setCutoff(cutoff);
  // No strong branching: on these small covers (dome, free edges, 5%: 35
  // orbits, 400 cuts) it took a third of the master's time.
  model.setNumberStrong(0);
  model.setNumberBeforeTrust(0);
  branch_and_bound_polled(model, poll);
  MasterSolution out;
  out.bound = model.getBestPossibleObjValue();
  const double* sol = model.bestSolution();
  if (model.isProvenOptimal() && sol) {
    out.status = MasterSolution::Status::Optimal;
    out.value = model.getObjValue();
    out.chosen.assign(n, 0);
    for (int o = 0; o < n; ++o) out.chosen[o] = sol[o] > 0.5;
  } else if (model.isProvenOptimal() || model.isProvenInfeasible()) {
    out.status = MasterSolution::Status::NoneBelowCutoff;
  }
  return out;
}

}  // namespace

namespace {

// The logic-based Benders search of bound_anchors: a master over orbit sets
// (CBC) proposes the fewest anchors the cuts allow, the LP checks them, and
// an infeasible set adds its shrunk support as a cut.
struct BendersSearch {
  BendersSearch(const ReducedProblem& rp, const MembraneOptions& opt, const std::vector<char>& incumbent,
                const BoundLimits& limits)
      : rp(rp),
        limits(limits),
        t0(Clock::now()),
        nc(rp.num_c()),
        orbits(rp, opt.required_anchors),
        lp(rp, opt.delta_max * (1 - 1e-5)),
        incumbent(incumbent),
        opt(opt) {
    if (limits.seconds > 0)
      lp.set_deadline(t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limits.seconds)));
    // A dense LP on a few hundred candidates takes seconds to tens of
    // seconds (velum design --exact on wave: 17 s between two reports).
    lp.set_poll(poll());
    if (!incumbent.empty()) best = static_cast<int>(std::count(incumbent.begin(), incumbent.end(), 1));
  }

  // Not copied: the LP's poll holds this search's address.
  BendersSearch(const BendersSearch&) = delete;
  BendersSearch& operator=(const BendersSearch&) = delete;

  AnchorBound run() {
    seed_cuts();
    master_loop();
    if (!valid) out.lower_bound = proven_bound;  // what the proven cuts alone gave
    out.lower_bound = std::min(out.lower_bound, best);
    out.proven_infeasible = valid && !out.hit_limit && out.lower_bound > nc;
    out.cuts = static_cast<int>(cuts.size());
    out.checks = lp.checks;
    out.time_s = seconds_since(t0);
    return out;
  }

  /// Cuts taken from one failing set (each with the cuts before it anchored).
  static constexpr int kMoreCuts = 20;

  /// opt.progress every 2 s (it may throw: the command line's Ctrl-C).
  void report_progress() const {
    progress_every.report(opt.progress, "membrane", t0, limits.seconds, [&] {
      const int ground = rp.num_point_ground();
      const std::string best_text = best <= nc ? std::to_string(ground + best) + " anchors" : "no set yet";
      return "exact anchor search: " + best_text + ", bound " + std::to_string(ground + out.lower_bound) + ", " +
             std::to_string(cuts.size()) + " cuts";
    });
  }

  bool out_of_budget() const {
    report_progress();
    return (limits.seconds > 0 && seconds_since(t0) > limits.seconds) ||
           (limits.checks > 0 && lp.checks >= limits.checks);
  }

  std::vector<char> orbit_choice(const std::vector<char>& sel) const {
    std::vector<char> chosen(orbits.size(), 0);
    for (int c = 0; c < nc; ++c)
      if (sel[c]) chosen[orbits.of[c]] = 1;
    return chosen;
  }

  // Distance of an orbit (its nearest member) to a vertex, in the target.
  double distance(int o, int v) const {
    double d = std::numeric_limits<double>::infinity();
    for (const int c : orbits.members[o]) d = std::min(d, (rp.TC.row(c) - rp.T.row(v)).squaredNorm());
    return d;
  }

  AnchorLP::Check infeasible_without(const std::vector<int>& support) {
    std::vector<char> chosen(orbits.size(), 1);
    for (const int s : support) chosen[s] = 0;
    return lp.check(orbits.selection(chosen, nc), false);
  }

  // Orders orbits by their distance to vertex worst (nearest or farthest first; none for worst < 0).
  void by_distance(std::vector<int>& list, int worst, bool nearest_first) const {
    if (worst < 0) return;
    std::vector<std::pair<double, int>> key;
    for (const int o : list) key.emplace_back(std::round(distance(o, worst) * 1e10) * (nearest_first ? 1 : -1), o);
    std::sort(key.begin(), key.end());
    for (size_t q = 0; q < list.size(); ++q) list[q] = key[q].second;
  }

  // The nearest 4, 8, 16, ... orbits to the worst vertex alone as
  // non-anchors: the first infeasible prefix's support.
  std::vector<int> shrink_near(std::vector<int> support, int worst) {
  if (worst >= 0 && support.size() > 8) {
    std::vector<int> near = support;
    by_distance(near, worst, true);
    for (size_t k = 4; k < near.size() && !out_of_budget(); k *= 2) {
      std::vector<int> prefix(near.begin(), near.begin() + k);
      std::sort(prefix.begin(), prefix.end());
      const AnchorLP::Check chk = infeasible_without(prefix);
      if (chk.verdict == AnchorLP::Verdict::Infeasible) {
        support = orbits.touching(chk.support);
        break;
      }
    }
  }
    return support;
  }

  // Deletion filter in chunks, farthest first: a chunk whose members may
  // all become anchors with the set still infeasible leaves at once; a
  // chunk that makes it feasible is halved, down to single members.
  std::vector<int> deletion_filter(std::vector<int> support, int worst) {
  std::vector<int> order = support;
  by_distance(order, worst, false);
  size_t chunk = std::max<size_t>(1, order.size() / 2);
  size_t q = 0;
  while (q < order.size() && !out_of_budget()) {
    std::vector<int> drop;
    for (size_t k = q; k < order.size() && drop.size() < chunk; ++k)
      if (std::binary_search(support.begin(), support.end(), order[k])) drop.push_back(order[k]);
    if (drop.empty()) break;
    std::vector<int> rest;
    for (const int s : support)
      if (std::find(drop.begin(), drop.end(), s) == drop.end()) rest.push_back(s);
    const AnchorLP::Check chk = infeasible_without(rest);
    if (chk.verdict == AnchorLP::Verdict::Infeasible) {
      support = orbits.touching(chk.support);  // without the chunk
    } else if (chunk > 1) {
      chunk = std::max<size_t>(1, chunk / 2);
      continue;
    }
    // Past the chunk (kept when it was a single member that is needed).
    size_t passed = 0;
    while (q < order.size() && passed < drop.size()) {
      if (std::find(drop.begin(), drop.end(), order[q]) != drop.end()) ++passed;
      ++q;
    }
  }
    return support;
  }

  // Shrinks an infeasible support (orbits) to an irreducible one. The sag
  // that makes a set infeasible is local: first the nearest orbits to the
  // worst vertex, then the deletion filter from the farthest member on.
  std::vector<int> shrink(const std::vector<int>& support, int worst) {
    return deletion_filter(shrink_near(support, worst), worst);
  }

  void add_cut(std::vector<int> cut) {
    if (std::find(cuts.begin(), cuts.end(), cut) == cuts.end()) cuts.push_back(std::move(cut));
  }

  // Tests a set of orbits; an infeasible one adds its (shrunk) cut. True when feasible.
  // seed: a cut when it is proven, nothing otherwise.
  bool test(const std::vector<char>& chosen, Eigen::MatrixX3d* x, bool seed = false) {
    const std::vector<char> sel = orbits.selection(chosen, nc);
    AnchorLP::Check chk = lp.check(sel);
    if (chk.verdict == AnchorLP::Verdict::Feasible) {
      if (x) *x = std::move(chk.x);
      return true;
    }
    if (chk.verdict == AnchorLP::Verdict::Infeasible) {
      // More cuts from the same set: with the cut's orbits anchored too, a
      // set that still fails has a cut disjoint from it.
      std::vector<int> cut = shrink(orbits.touching(chk.support), chk.worst);
      std::vector<char> more = chosen;
      for (int k = 1;; ++k) {
        add_cut(cut);
        if (cut.empty() || k >= kMoreCuts || out_of_budget()) break;
        for (const int o : cut) more[o] = 1;
        const AnchorLP::Check next = lp.check(orbits.selection(more, nc), false);
        if (next.verdict != AnchorLP::Verdict::Infeasible) break;
        cut = shrink(orbits.touching(next.support), next.worst);
      }
    } else if (!seed && !out_of_budget()) {
      // Undecided: exclude this set and its subsets (not a proof).
      if (valid) proven_bound = out.lower_bound;
      valid = false;
      std::vector<int> cut;
      for (int o = 0; o < orbits.size(); ++o)
        if (!chosen[o] && !orbits.required[o]) cut.push_back(o);
      add_cut(std::move(cut));
    }
    return false;
  }

  // A feasible set of orbits (x: its candidate positions): the incumbent.
  void found(const std::vector<char>& chosen, const Eigen::MatrixX3d& x) {
    out.selection = orbits.selection(chosen, nc);
    out.positions = project(rp, out.selection, x);
    best = static_cast<int>(std::count(out.selection.begin(), out.selection.end(), 1));
  }

  // The incumbent and seed cuts: a descent from the fast answer (or from
  // every candidate when there is none).
  void seed_cuts() {
    std::vector<char> inc;
    if (incumbent.empty()) {
      // No fast answer: every candidate an anchor, at minimax positions. A
      // proof that this fails is one that every set fails (an empty cut).
      std::vector<char> all(orbits.size(), 1);
      Eigen::MatrixX3d x;
      if (!test(all, &x, true)) return;
      found(all, x);
      inc = std::move(all);
    } else {
      inc = orbit_choice(incumbent);
    }
    // Descent: each orbit of the incumbent left out in turn; a set that
    // still holds becomes the incumbent (its anchors may move, so the fast
    // path's set often has anchors to spare), one that fails gives a cut.
    for (int o = 0; o < orbits.size() && !out_of_budget(); ++o) {
      if (!inc[o] || orbits.required[o]) continue;
      std::vector<char> without = inc;
      without[o] = 0;
      Eigen::MatrixX3d x;
      if (test(without, &x, true)) {
        found(without, x);
        inc = std::move(without);
      }
    }
  }

  // A master's solution without CBC: the last one with orbits swapped, one
  // at a time, for one of a cut it misses (none it covers missed after
  // it), until it covers every cut within weight bound, a proven lower
  // bound on the master's optimum (so that it is an optimum). False when
  // no such swap is left after at most kMaxSwaps.
  bool swap_cover(const std::vector<char>& from, int bound, std::vector<char>& chosen) const {
    constexpr int kMaxSwaps = 8;
    if (from.empty()) return false;
    chosen = from;
    auto in = [&](int o) { return chosen[o] || orbits.required[o]; };
    auto covered = [&](const std::vector<int>& cut) { return std::any_of(cut.begin(), cut.end(), in); };
    int w = orbits.weight(chosen);
    for (int swap = 0; swap <= kMaxSwaps; ++swap) {
      const auto missed = std::find_if_not(cuts.begin(), cuts.end(), covered);
      if (missed == cuts.end()) return w <= bound;
      if (swap == kMaxSwaps) return false;
      bool swapped = false;
      for (size_t q = 0; q < missed->size() && !swapped; ++q) {
        const int x = (*missed)[q];
        for (int y = 0; y < orbits.size() && !swapped; ++y) {
          if (!chosen[y] || orbits.required[y] || w - orbits.weight(y) + orbits.weight(x) > bound) continue;
          chosen[y] = 0;
          chosen[x] = 1;
          // the cuts y covered must stay covered
          swapped = std::all_of(cuts.begin(), cuts.end(), [&](const std::vector<int>& cut) {
            return std::find(cut.begin(), cut.end(), y) == cut.end() || covered(cut);
          });
          if (swapped) {
            w += orbits.weight(x) - orbits.weight(y);
          } else {
            chosen[x] = 0;
            chosen[y] = 1;
          }
        }
      }
      if (!swapped) return false;
    }
    return false;
  }

  // Masters until one proposes a feasible set, none is left below the
  // incumbent, or the budget ends (one last master for the bound).
  void master_loop() {
    out.lower_bound = 0;
    for (int o = 0; o < orbits.size(); ++o)
      if (orbits.required[o]) out.lower_bound += orbits.weight(o);
    while (true) {
      // Out of budget: one last master for the bound of the cuts so far.
      const bool last = out_of_budget();
      const double left = limits.seconds > 0 ? std::max(1.0, limits.seconds - seconds_since(t0)) : 1e9;
      // Cutoff half an anchor above the incumbent: CBC may lower a cutoff by
      // up to 1 on an integral objective, so this keeps every set of best - 1;
      // a returned set of the incumbent's size means nothing smaller exists.
      // First the last solution with a few orbits swapped: a cover of the
      // bound's weight is an optimum without CBC (dome, cable edges, 2%:
      // 764 of 897 masters; the masters' time fell from 38 s to 13 s).
      MasterSolution ms;
      if (!last && swap_cover(previous, out.lower_bound, ms.chosen)) {
        ms.status = MasterSolution::Status::Optimal;
        ms.value = orbits.weight(ms.chosen);
      } else {
        // (A master that raises the bound can take seconds: tent, free
        // edges, 5%: 15 s from 18 to 19; its nodes poll.)
        ms = solve_master(orbits, cuts, best + 0.5, left, out.lower_bound, poll());
      }
      previous = ms.chosen;
      if (ms.status == MasterSolution::Status::Optimal && ms.value > best - 0.5)
        ms.status = MasterSolution::Status::NoneBelowCutoff;
      ++out.master_solves;
      if (last && ms.status == MasterSolution::Status::Optimal) {
        out.lower_bound = std::max(out.lower_bound, static_cast<int>(std::lround(ms.value)));
        out.hit_limit = true;
        break;
      }
      if (ms.status == MasterSolution::Status::NoneBelowCutoff) {
        out.lower_bound = std::max(out.lower_bound, best);
        break;
      }
      if (ms.status == MasterSolution::Status::Limit) {
        out.lower_bound = std::max(out.lower_bound, static_cast<int>(std::ceil(ms.bound - 1e-6)));
        out.hit_limit = true;
        break;
      }
      const int value = static_cast<int>(std::lround(ms.value));
      out.lower_bound = std::max(out.lower_bound, value);
      Eigen::MatrixX3d x;
      if (test(ms.chosen, &x)) {
        found(ms.chosen, x);
        break;
      }
      // A primal try at each new bound (a few per search; each costs a fast search).
      if (value > primal_value) {
        primal_value = value;
        if (primal_from(ms.chosen) && best <= out.lower_bound) break;
      }
    }
  }

  // The fast search warm-started from a master's solution (infeasible, but
  // it meets every cut so far): a smaller feasible set than the incumbent
  // becomes the incumbent. True when it does.
  bool primal_from(const std::vector<char>& chosen) {
    MembraneOptions o = opt;
    if (limits.seconds > 0) o.time_limit_s = std::max(0.01, limits.seconds - seconds_since(t0));
    o.initial_anchors.clear();
    const std::vector<char> sel = orbits.selection(chosen, nc);
    for (int c = 0; c < nc; ++c)
      if (sel[c]) o.initial_anchors.push_back(rp.cand[c]);
    const MembraneResult r = select_fast(rp, o);
    if (!r.feasible) return false;
    const std::vector<char> chosen_fast = orbit_choice(selection_of(rp, r));
    // Tested as every set here (its radius, its positions); a failure is a cut.
    Eigen::MatrixX3d x;
    if (orbits.weight(chosen_fast) >= best || !test(chosen_fast, &x, true)) return false;
    found(chosen_fast, x);
    ++out.primal_sets;
    return true;
  }

  const ReducedProblem& rp;
  const BoundLimits& limits;
  const Clock::time_point t0;
  const int nc;
  const Orbits orbits;
  AnchorLP lp;
  const std::vector<char>& incumbent;
  int best = nc + 1;  // anchors of the incumbent (free candidates)
  std::vector<std::vector<int>> cuts;
  bool valid = true;     // every cut proven (no Unknown verdict turned into a no-good)
  int proven_bound = 0;  // the bound when the first unproven cut came (all cuts before it proven)
  AnchorBound out;
  std::vector<char> previous;  // the last master's solution (per orbit)
  const MembraneOptions& opt;  // the fast search's, for the primal step (outlives the search)
  int primal_value = -1;
  mutable Every progress_every{2.0};  // (report_progress)
  // The progress report during a long LP or master (it may throw there
  // too); none without a progress callback.
  const std::function<void()> report = [this] { report_progress(); };
  const std::function<void()>* poll() const { return opt.progress ? &report : nullptr; }
};

}  // namespace

AnchorBound bound_anchors(const ReducedProblem& rp, const MembraneOptions& opt, const std::vector<char>& incumbent,
                          const BoundLimits& limits) {
  return BendersSearch(rp, opt, incumbent, limits).run();
}

MembraneResult select_exact(const ReducedProblem& rp, const MembraneOptions& opt, const BoundLimits& limits) {
  const auto t0 = Clock::now();
  // Incumbent: the fast path (least-squares positions, feasible when it says so).
  MembraneResult fast = select_fast(rp, opt);
  std::vector<char> incumbent;
  if (fast.feasible) incumbent = selection_of(rp, fast);
  BoundLimits left = limits;
  if (limits.seconds > 0) left.seconds = std::max(0.01, limits.seconds - seconds_since(t0));
  const AnchorBound b = bound_anchors(rp, opt, incumbent, left);

  MembraneResult res;
  if (!b.selection.empty()) {
    // A smaller set than the fast path's: least-squares positions when they
    // meet delta (lower E_approx), else the search's (minimax or LP) in
    // exact equilibrium. Then
    // the paper's trade-off from there: the fast path's w_anchor step, with
    // the set as required anchors (skipped when the least squares of the set
    // violate delta, where the fast path would first add anchors to it).
    const double delta = opt.delta_max * (1 - 1e-9);
    Eigen::MatrixX3d xC = solve_subset(rp, b.selection);
    const bool ls_feasible = all_deviations(rp, xC).maxCoeff() <= delta;
    if (!ls_feasible) xC = b.positions;
    res = make_result(rp, b.selection, xC, opt);
    const double energy = res.objective - opt.w_anchor * res.num_anchors();
    if (ls_feasible && opt.w_anchor < energy) {
      MembraneOptions from = opt;
      from.initial_anchors.clear();
      from.required_anchors.clear();
      for (const Anchor& a : res.anchors)
        if (is_selected(a.kind)) from.required_anchors.push_back(a.vertex);
      MembraneResult traded = select_fast(rp, from);
      if (traded.feasible) res = std::move(traded);
    }
  } else {
    res = std::move(fast);
  }
  res.stats.evaluations += b.checks;
  res.stats.iterations += b.master_solves;
  res.stats.setup_time_s = rp.setup_time_s;
  res.stats.time_s = seconds_since(t0);
  set_bound(res, rp, b);
  // A spent check budget (the fast solver's bound) is not a limit hit; the clock is.
  if (limits.checks <= 0) res.stats.hit_limit = res.stats.hit_limit || b.hit_limit;
  return res;
}

std::vector<char> selection_of(const ReducedProblem& rp, const MembraneResult& res) {
  std::vector<char> sel(rp.num_c(), 0);
  for (const Anchor& a : res.anchors)
    if (is_selected(a.kind)) {
      const auto it = std::lower_bound(rp.cand.begin(), rp.cand.end(), a.vertex);
      if (it != rp.cand.end() && *it == a.vertex) sel[it - rp.cand.begin()] = 1;
    }
  return sel;
}

void set_bound(MembraneResult& res, const ReducedProblem& rp, const AnchorBound& b) {
  const int ground = rp.num_point_ground();
  res.stats.lower_bound = ground + b.lower_bound;
  res.stats.proven_infeasible = b.proven_infeasible;
  // Every bound is proven (an unproven cut leaves the bound from before it):
  // a count that reaches it is optimal, whether or not the search finished.
  res.stats.proven_optimal = res.feasible && res.num_anchors() == res.stats.lower_bound;
  res.stats.bound_cuts = b.cuts;
  res.stats.bound_time_s = b.time_s;
}

}  // namespace velum::detail
