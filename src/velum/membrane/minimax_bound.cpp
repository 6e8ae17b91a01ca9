// The fast test of an anchor set in the exact search: the smallest worst
// deviation over the set's equilibria, bracketed from above by positions
// and from below by a dual certificate.
//
// The set. P: the selected candidates (anchors, free positions), U: the
// other candidates, membrane vertices: S_U x_C + g_U = 0 (reduced_problem.cpp
// has S, g, B, X0). Its equilibria are x_C = E x_P + e0 (E_P = I,
// E_U = -S_UU^-1 S_UP), and with x_N = B x_C + X0 every deviation d_i =
// x_i - t_i (i in C and N; the ground does not move) is affine in x_P.
//
// From above: Lawson's algorithm for the Chebyshev (minimax) problem, a
// least squares reweighted by w_i <- w_i |d_i|. Each iterate is an exact
// equilibrium; the first within radius is a witness. The fast path's
// descent (fast_selection.cpp) starts each test from the weights of the last
// set that held, on the rows that mattered there: a vertex out of play joins
// when the rows in play come within radius and it does not.
//
// From below, the certificate (weak duality, checked here in plain
// arithmetic, not taken from a solver): for multipliers mu (one 3-vector
// per membrane candidate, zero off a set U' within U) and any loads u_N on
// the always-membrane vertices, put
//   u_C = S_{:,U'} mu - B^T u_N.
// Every x_C with S_U' x_C + g_U' = 0 -- every equilibrium of every set
// whose anchors miss U' -- then has
//   sum_{i in C, N} u_i . d_i = -mu . g_U' + u_N . (X0 - T_N) - u_C . T_C =: s,
// a constant, so its max_i |d_i| >= |s| / sum_i |u_i|. When that is above
// radius, no set without an anchor in U' is feasible: the cut. The
// multipliers come from the weighted least squares: u_i = w_i d_i is
// orthogonal to the equilibria there, and mu = S_UU^-1 (u_C + B^T u_N)_U;
// then the multipliers of least weight are dropped while the bound stays
// above radius, which makes the cut small.
#include "velum/membrane/minimax_bound.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace velum::detail {

namespace {

// proof_only: the pace of the certificate's bound is taken over the last
// kStallWindow iterates, from kStallStart + kStallWindow iterates on. 5 and
// 3 measured best with the exact search's cap of 100 iterations (a window
// of 3 proved wave, cable edges, 2%, in 44 s instead of 33; one of 8 in 45 s,
// and dome, cable edges, 2%, took 46 s instead of 32).
constexpr int kStallWindow = 5, kStallStart = 3;

/// The certificate of loads u (C rows, then N rows) on the membrane
/// candidates U, its multipliers in the order they may be dropped (least
/// effect first): its bound with the first k of them set to zero. The
/// columns of S in that order are copied once, and u_C is carried from one
/// k to the next, so that a bisection over k costs about one product with
/// them in all (column by column for each k, the bisection took a sixth of
/// the fast search on station's 668 candidates).
class Certificate {
public:
  Eigen::MatrixX3d BtuN;  ///< #C by 3: B^T u_N
  double n_part = 0;      ///< u_N . (X0 - T_N)
  double n_norms = 0;     ///< sum over N of |u_i|

  /// The multipliers mu (one row each) of the candidates cands, in the
  /// order they may be dropped when bound() is to drop them; then
  /// fresh_bound before bound.
  void set(const ReducedProblem& rp, std::vector<int> cands, Eigen::MatrixX3d mu) {
    rp_ = &rp;
    cands_ = std::move(cands);
    mu_ = std::move(mu);
    g_ = rp.g(cands_, Eigen::all);
    copied_ = false;
  }
  const Eigen::MatrixX3d& mu() const { return mu_; }

  /// The bound with the first k multipliers dropped, from the last k's.
  double bound(const Eigen::MatrixX3d& TC, int k) {
    copy_columns();
    if (k > k_) {
      uC_.noalias() -= SU_.middleCols(k_, k - k_) * mu_.middleRows(k_, k - k_);
      s_ += (mu_.middleRows(k_, k - k_).array() * g_.middleRows(k_, k - k_).array()).sum();
    } else if (k < k_) {
      uC_.noalias() += SU_.middleCols(k, k_ - k) * mu_.middleRows(k, k_ - k);
      s_ -= (mu_.middleRows(k, k_ - k).array() * g_.middleRows(k, k_ - k).array()).sum();
    }
    k_ = k;
    return value(TC);
  }

  /// The same bound computed afresh (no round-off carried from other k).
  double fresh_bound(const Eigen::MatrixX3d& TC, int k) {
    const Eigen::Index kept = mu_.rows() - k;
    uC_ = -BtuN;
    if (k == 0) {
      // S times the multipliers in place: the columns are copied only when
      // the bisection runs (most iterates prove nothing).
      Eigen::MatrixX3d padded = Eigen::MatrixX3d::Zero(rp_->num_c(), 3);
      padded(cands_, Eigen::all) = mu_;
      uC_.noalias() += rp_->S * padded;
    } else {
      copy_columns();
      uC_.noalias() += SU_.rightCols(kept) * mu_.bottomRows(kept);
    }
    s_ = n_part - (mu_.bottomRows(kept).array() * g_.bottomRows(kept).array()).sum();
    k_ = k;
    return value(TC);
  }

private:
  void copy_columns() {
    if (copied_) return;
    SU_ = rp_->S(Eigen::all, cands_);
    copied_ = true;
  }
  double value(const Eigen::MatrixX3d& TC) const {
    const double s = s_ - (uC_.array() * TC.array()).sum();
    const double norms = uC_.rowwise().norm().sum() + n_norms;
    return norms > 0 ? std::abs(s) / norms : 0.0;
  }

  const ReducedProblem* rp_ = nullptr;
  std::vector<int> cands_;  ///< the multipliers' candidates, in drop order
  Eigen::MatrixXd SU_;      ///< #C by #U: their columns of S (copied for the bisection)
  bool copied_ = false;
  Eigen::MatrixX3d mu_, g_;
  Eigen::MatrixX3d uC_;  ///< u_C with the first k_ multipliers dropped
  double s_ = 0;         ///< the constant's part of mu and u_N, likewise
  int k_ = 0;
};

}  // namespace

MinimaxBound minimax_bound(const ReducedProblem& rp, const std::vector<char>& sel, double radius, int max_iterations,
                           const Eigen::VectorXd& start_weights, double max_work, bool proof_only) {
  const int nc = rp.num_c(), nn = rp.num_n();
  // The set's equilibria x_C = E x_P + e0.
  const SubsetEquilibria eq = subset_equilibria(rp, sel, "minimax_bound");
  const std::vector<int>& U = eq.U;
  const int np = static_cast<int>(eq.P.size()), nu = static_cast<int>(U.size());
  const Eigen::MatrixXd& E = eq.E;
  const Eigen::MatrixX3d& e0 = eq.e0;
  const Eigen::LLT<Eigen::MatrixXd>& suu = eq.suu;
  // The rows in play: every candidate, and the other vertices of positive
  // start weight (all of them without a warm start). Deviations
  // d = M x_P + m0 of the candidates (rows 0..nc), then of those vertices.
  const bool warm = start_weights.size() == nc + nn;
  std::vector<int> on_n;  // N indices of the rows after the candidates'
  for (int i = 0; i < nn; ++i)
    if (!warm || start_weights[nc + i] > 0) on_n.push_back(i);
  Eigen::MatrixXd M(nc + static_cast<int>(on_n.size()), np);
  Eigen::MatrixX3d m0(M.rows(), 3);
  M.topRows(nc) = E;
  m0.topRows(nc) = e0 - rp.TC;
  // The rows of B of the vertices in play, in on_n's order (B itself while
  // that is every membrane vertex in order): kept for the certificates'
  // B^T u_N, which copied them from B at every iteration.
  Eigen::MatrixXd BN;
  bool natural = false;  // on_n is 0, 1, ..., nn - 1
  auto fill_rows = [&](int from) {
    if (from == 0 && static_cast<int>(on_n.size()) == nn && std::is_sorted(on_n.begin(), on_n.end())) {
      natural = true;
      M.bottomRows(nn) = rp.B * E;
      m0.bottomRows(nn) = membrane_positions(rp, e0) - rp.TN;
      return;
    }
    const std::vector<int> ids(on_n.begin() + from, on_n.end());
    BN.conservativeResize(static_cast<Eigen::Index>(on_n.size()), nc);
    BN.bottomRows(ids.size()) = rp.B(ids, Eigen::all);
    M.bottomRows(ids.size()) = BN.bottomRows(ids.size()) * E;
    m0.bottomRows(ids.size()) = BN.bottomRows(ids.size()) * e0 + rp.X0(ids, Eigen::all) - rp.TN(ids, Eigen::all);
  };
  if (!on_n.empty()) fill_rows(0);

  MinimaxBound out;
  out.work = static_cast<double>(on_n.size()) * nc * np;
  out.upper = std::numeric_limits<double>::infinity();
  Eigen::VectorXd w = Eigen::VectorXd::Ones(M.rows());
  if (warm) {
    w.head(nc) = start_weights.head(nc);
    for (size_t k = 0; k < on_n.size(); ++k) w[nc + k] = start_weights[nc + on_n[k]];
    w = w.cwiseMax(1e-12);
  }
  Eigen::MatrixX3d xP = Eigen::MatrixX3d::Zero(np, 3);
  std::vector<double> lowers;  // out.lower after each iterate (proof_only)
  for (int it = 0; it < max_iterations && out.work <= max_work; ++it) {
    out.iterations = it + 1;
    const int nr = static_cast<int>(M.rows());
    if (np > 0) {
      // The normal equations over the rows of weight > 1e-9 and the
      // anchors (Lawson's weights fall fast away from the worst vertices;
      // the rest changes the solution by less than that, and neither the
      // witness nor the certificate depends on the solve being exact; the
      // anchors' own rows keep the system definite). An anchor's row of M
      // is a row of the identity: its weight goes on the diagonal, and only
      // the other rows make up the rank update (the work is counted as
      // with the anchors' rows in it, so that the fast search's work caps
      // -- and its answers -- stay what they were).
      std::vector<int> rows;
      for (int i = 0; i < nr; ++i)
        if (w[i] > 1e-9 && !(i < nc && sel[i])) rows.push_back(i);
      out.work += static_cast<double>(rows.size() + np) * np * np + 3.0 * nr * np;
      const Eigen::VectorXd sw = w(rows).cwiseSqrt();
      const Eigen::MatrixXd SM = sw.asDiagonal() * M(rows, Eigen::all);
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(np, np);
      // (without rows, Eigen's blocking divides by zero: SIGFPE on tent)
      if (!rows.empty()) A.selfadjointView<Eigen::Lower>().rankUpdate(SM.transpose());
      const Eigen::VectorXd wP = w(eq.P);
      A.diagonal() += wP;
      const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> a(A);
      if (a.info() != Eigen::Success) break;
      xP = a.solve(
          -(SM.transpose() * (sw.asDiagonal() * m0(rows, Eigen::all)) + wP.asDiagonal() * m0(eq.P, Eigen::all)));
    }
    const Eigen::MatrixX3d D = M * xP + m0;
    const Eigen::VectorXd dev = D.rowwise().norm();
    Eigen::Index top_row = 0;
    const double upper = dev.maxCoeff(&top_row);
    if (it == 0) out.worst = top_row < nc ? rp.cand[top_row] : rp.rest[on_n[top_row - nc]];
    if (upper <= radius && static_cast<int>(on_n.size()) < nn) {
      // Within radius on the rows in play: the other vertices too? Those
      // beyond it join (up to 64, the worst first) at the largest weight.
      const Eigen::MatrixX3d x = E * xP + e0;
      const Eigen::VectorXd all = all_deviations(rp, x);
      out.work += 3.0 * nn * nc;
      std::vector<char> in(nn, 0);
      for (const int i : on_n) in[i] = 1;
      std::vector<std::pair<double, int>> over;
      for (int i = 0; i < nn; ++i)
        if (!in[i] && all[rp.rest[i]] > radius) over.emplace_back(-all[rp.rest[i]], i);
      if (!over.empty()) {
        std::sort(over.begin(), over.end());
        over.resize(std::min<size_t>(over.size(), 64));
        const int from = static_cast<int>(on_n.size());
        for (const auto& [d, i] : over) on_n.push_back(i);
        M.conservativeResize(nc + on_n.size(), Eigen::NoChange);
        m0.conservativeResize(M.rows(), Eigen::NoChange);
        fill_rows(from);
        out.work += static_cast<double>(over.size()) * nc * np;
        const double top = w.maxCoeff();
        w.conservativeResize(M.rows());
        w.tail(over.size()).setConstant(top);
        continue;
      }
    }
    if (upper < out.upper) {
      out.upper = upper;
      out.x = E * xP + e0;
    }
    if (out.upper <= radius) {
      out.verdict = MinimaxBound::Verdict::Feasible;
      out.weights = Eigen::VectorXd::Zero(nc + nn);
      out.weights.head(nc) = w.head(nc);
      for (size_t k = 0; k < on_n.size(); ++k) out.weights[nc + on_n[k]] = w[nc + k];
      return out;
    }
    // The certificate of this iterate's loads u_i = w_i d_i (zero on the
    // vertices not in play).
    const Eigen::MatrixX3d u = w.asDiagonal() * D;
    Certificate cert;
    cert.BtuN = Eigen::MatrixX3d::Zero(nc, 3);
    if (natural) {
      cert.BtuN = rp.B.transpose() * u.bottomRows(nn);
      cert.n_part = (u.bottomRows(nn).array() * (rp.X0 - rp.TN).array()).sum();
      cert.n_norms = u.bottomRows(nn).rowwise().norm().sum();
    } else if (!on_n.empty()) {
      const Eigen::MatrixX3d uN = u.bottomRows(on_n.size());
      cert.BtuN = BN.transpose() * uN;
      cert.n_part = (uN.array() * (rp.X0(on_n, Eigen::all) - rp.TN(on_n, Eigen::all)).array()).sum();
      cert.n_norms = uN.rowwise().norm().sum();
    }
    // The multipliers mu = S_UU^-1 (u_C + B^T u_N)_U.
    Eigen::MatrixX3d mu(nu, 3);
    if (nu > 0) {
      const Eigen::MatrixX3d h = u.topRows(nc) + cert.BtuN;
      mu = suu.solve(Eigen::MatrixXd(h(U, Eigen::all)));
    }
    cert.set(rp, U, mu);
    const double lower = cert.fresh_bound(rp.TC, 0);
    out.lower = std::max(out.lower, lower);
    if (lower > radius) {
      // The multipliers in the order they may be dropped, least effect
      // (S_cc |mu_c|) first (sorted only here: most iterates prove nothing).
      std::vector<int> order(nu);
      std::vector<double> key(nu);
      for (int j = 0; j < nu; ++j) key[j] = rp.S(U[j], U[j]) * mu.row(j).norm();
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
      std::vector<int> u_order(nu);
      for (int q = 0; q < nu; ++q) u_order[q] = U[order[q]];
      cert.set(rp, std::move(u_order), mu(order, Eigen::all));
      cert.fresh_bound(rp.TC, 0);  // (the u_C that the bisection carries; the proof at 0 is `lower`)
      // Drop the multipliers of least effect while the bound stays above
      // radius: the most that can go, by bisection.
      int lo = 0, hi = nu;  // dropping lo keeps the proof; hi: not known
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        (cert.bound(rp.TC, mid) > radius ? lo : hi) = mid;
      }
      // The proof is the bound computed afresh (the bisection carried u_C).
      if (lo > 0 && !(cert.fresh_bound(rp.TC, lo) > radius)) lo = 0;
      out.verdict = MinimaxBound::Verdict::Infeasible;
      std::vector<std::pair<int, double>> kept;  // (candidate, load), in U's order
      for (int q = lo; q < nu; ++q)
        if (cert.mu().row(q).squaredNorm() > 0) kept.emplace_back(U[order[q]], key[order[q]]);
      std::sort(kept.begin(), kept.end());
      for (const auto& [c, load] : kept) {
        out.support.push_back(c);
        out.support_load.push_back(load);
      }
      return out;
    }
    if (proof_only) {
      // Give up once the bound, rising at its pace over the last
      // kStallWindow iterates, would still be below radius at the last
      // iteration (the bound's rise slows down as Lawson's iteration
      // converges, so the pace tends to promise more than is left). On
      // wave (cable edges, 2%), the sets that ran to a fixed cap undecided
      // took half of the exact search's time (a fixed 40 gave vault and
      // tent their time back, but not wave's proof); with this rule and a
      // cap of 100, the search proves wave's optimum in 33 s.
      lowers.push_back(out.lower);
      const int k = static_cast<int>(lowers.size()) - 1;
      if (k >= kStallWindow + kStallStart) {
        const double pace = (out.lower - lowers[k - kStallWindow]) / kStallWindow;
        if (out.lower + pace * (max_iterations - it - 1) < radius) return out;
      }
    }
    // Lawson's step.
    // (w <- w |d|^2 or ^3 converged faster at first but then oscillated:
    // on the dome, more sets were left undecided.)
    w = w.cwiseProduct(dev);
    const double top = w.maxCoeff();
    if (!(top > 0)) break;
    w = (w / top).cwiseMax(1e-12);
    // A warm start's rows of tiny weight come back where they violate.
    if (warm)
      for (int i = 0; i < nr; ++i)
        if (dev[i] > radius) w[i] = std::max(w[i], 1e-3);
  }
  return out;
}

Eigen::VectorXd lawson_start(const ReducedProblem& rp, const Eigen::VectorXd& dev, double radius) {
  const int nc = rp.num_c(), nn = rp.num_n();
  const double top = dev.size() > 0 ? dev.maxCoeff() : 0.0;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(nc + nn);
  w.head(nc).setOnes();
  for (int i = 0; i < nn; ++i)
    if (dev[rp.rest[i]] > top - radius / 3) w[nc + i] = 1;
  return w;
}

}  // namespace velum::detail
