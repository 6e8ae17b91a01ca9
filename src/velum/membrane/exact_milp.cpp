// Exact anchor selection: a MILP on the reduced problem (select_anchors.cpp
// has the reduction) solved with COIN-OR CBC; the reference the fast path is
// measured against, for small instances (a few hundred vertices, tens of
// candidates).
//
// Variables: candidate positions x_c (3 per candidate, continuous) and b_c in
// {0,1} (c is an anchor). Non-candidate positions are the affine function
// x_N = B x_C + X0, so they need no variables.
//   min  sum_c b_c      (w_anchor * |A|; the quadratic E_approx is dropped:
//                        with w_anchor = 10 in diagonal units it only breaks
//                        ties; the returned positions minimize it afterwards
//                        when they can, see below)
//   membrane (eq. 1) at non-anchors, big-M:  |(S x_C + g)_c,k| <= M_c,k b_c
//        with M_c,k = |(S t + g)_c,k| + sum_j |S_cj| r delta, the exact bound
//        of the left side over the box |x_j,k - t_j,k| <= r delta that the
//        deviation constraints imply;
//   deviation (eq. 4), per vertex, a polyhedral inner approximation of the
//        ball |x_i - t_i| <= delta: |n_f . (x_i - t_i)| <= r delta for the 13
//        directions n_f of the cube's axes, face diagonals and body diagonals
//        (26 facets). Its circumradius is 1.12809 times its inradius, so
//        r = 1/1.12809 = 0.88645 (times 1 - 1e-4 for LP tolerances) makes the
//        polytope lie inside the ball: every MILP solution meets the true
//        2-norm bound, at the price of a slightly stricter feasible set.
// Positions are free in the MILP (paper eq. 5), so a subset may be feasible
// here although its least-squares positions (the fast path's test) are not.
// Lazy constraints: the candidates' bounds are always there; the first MILP
// bounds only milp_initial_vertices of the other vertices (evenly spread by
// index); each round adds the most violated vertices and re-solves, until the
// solution violates none.
// Returned positions: the least-squares positions of the chosen anchors when
// they meet delta_max (lower E_approx), else the MILP's anchor positions with
// the membrane vertices re-solved exactly from them (exact equilibrium).
#include <CbcModel.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <Eigen/Cholesky>

#include "velum/core/errors.hpp"
#include "velum/core/timing.hpp"
#include "velum/membrane/reduced_problem.hpp"

namespace velum::detail {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<Vec3> facet_directions() {
  std::vector<Vec3> dirs;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        const Vec3 d(a, b, c);
        if (d.squaredNorm() == 0) continue;
        // One of each +-pair: first non-zero coordinate positive.
        const double first = a != 0 ? a : (b != 0 ? b : c);
        if (first < 0) continue;
        dirs.push_back(d.normalized());
      }
  return dirs;  // 13
}

/// Candidate positions with the anchors' positions taken from x and the
/// membrane candidates re-solved exactly.
Eigen::MatrixX3d project(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixX3d& x) {
  const int nc = rp.num_c();
  std::vector<int> P, U;
  for (int c = 0; c < nc; ++c) (sel[c] ? P : U).push_back(c);
  Eigen::MatrixX3d out = x;
  if (U.empty()) return out;
  Eigen::MatrixX3d rhs = -rp.g(U, Eigen::all);
  if (!P.empty()) rhs -= rp.S(U, P) * x(P, Eigen::all);
  Eigen::LLT<Eigen::MatrixXd> suu(rp.S(U, U));
  const Eigen::MatrixXd xu = suu.solve(Eigen::MatrixXd(rhs));
  out(U, Eigen::all) = xu;
  return out;
}

}  // namespace

MembraneResult select_exact(const ReducedProblem& rp, const MembraneOptions& opt) {
  const auto t0 = Clock::now();
  const int nc = rp.num_c(), nn = rp.num_n();
  const std::vector<Vec3> dirs = facet_directions();
  const double r = opt.delta_max / 1.1280928107595818 * (1 - 1e-4);
  const int ncols = 4 * nc;
  auto xcol = [](int c, int k) { return 3 * c + k; };
  auto bcol = [nc](int c) { return 3 * nc + c; };

  MembraneStats stats;
  std::vector<char> in_w(nn, 0);
  std::vector<int> W;
  const int init = std::min(nn, std::max(0, opt.milp_initial_vertices));
  for (int k = 0; k < init; ++k) {
    const int i = static_cast<int>((static_cast<long long>(k) * nn) / init);
    if (!in_w[i]) {
      in_w[i] = 1;
      W.push_back(i);
    }
  }

  // Columns and the rows that do not change between rounds.
  std::vector<double> collb(ncols), colub(ncols), obj(ncols, 0.0);
  for (int c = 0; c < nc; ++c) {
    for (int k = 0; k < 3; ++k) {
      collb[xcol(c, k)] = rp.TC(c, k) - r;
      colub[xcol(c, k)] = rp.TC(c, k) + r;
    }
    collb[bcol(c)] = 0;
    colub[bcol(c)] = 1;
    obj[bcol(c)] = 1;
  }
  for (const int v : opt.required_anchors) {  // always anchors
    const auto it = std::lower_bound(rp.cand.begin(), rp.cand.end(), v);
    if (it != rp.cand.end() && *it == v) collb[bcol(static_cast<int>(it - rp.cand.begin()))] = 1;
  }
  const Eigen::MatrixX3d St_g = rp.S * rp.TC + rp.g;
  const Eigen::VectorXd S_abs_rows = rp.S.cwiseAbs().rowwise().sum();

  // Incumbent: the fast path at the inner radius r is feasible for every
  // round's MILP (|n . d| <= |d| <= r at every vertex, exact equilibrium).
  std::vector<double> incumbent;
  int incumbent_count = 0;
  {
    MembraneOptions inner = opt;
    inner.delta_max = r;
    inner.solver = AnchorSolver::Fast;
    const MembraneResult fast = select_fast(rp, inner);
    if (fast.feasible) {
      incumbent.assign(ncols, 0.0);
      for (int c = 0; c < nc; ++c) {
        const Eigen::RowVector3d x = (fast.positions.row(rp.cand[c]) - rp.origin) / rp.diag;
        for (int k = 0; k < 3; ++k) incumbent[xcol(c, k)] = std::clamp(x[k], collb[xcol(c, k)], colub[xcol(c, k)]);
      }
      for (const Anchor& a : fast.anchors)
        if (a.kind == AnchorKind::Free) {
          const int c = static_cast<int>(std::lower_bound(rp.cand.begin(), rp.cand.end(), a.vertex) - rp.cand.begin());
          incumbent[bcol(c)] = 1;
          ++incumbent_count;
        }
    }
  }

  std::vector<char> sel(nc, 1);
  Eigen::MatrixX3d x_milp = rp.TC;
  bool solved = false, infeasible = false;
  const double inf = OsiClpSolverInterface().getInfinity();

  for (int round = 0; round < opt.milp_max_rounds; ++round) {
    const double left = opt.time_limit_s > 0 ? opt.time_limit_s - seconds_since(t0) : 1e9;
    if (left <= 0) {
      stats.hit_limit = true;
      break;
    }
    CoinPackedMatrix A(false, 0, 0);
    A.setDimensions(0, ncols);
    std::vector<double> rowlb, rowub;
    std::vector<int> ind;
    std::vector<double> val;
    // Membrane big-M rows.
    for (int c = 0; c < nc; ++c)
      for (int k = 0; k < 3; ++k) {
        const double M = std::abs(St_g(c, k)) + S_abs_rows[c] * r + 1e-9;
        ind.clear();
        val.clear();
        for (int j = 0; j < nc; ++j)
          if (rp.S(c, j) != 0) {
            ind.push_back(xcol(j, k));
            val.push_back(rp.S(c, j));
          }
        ind.push_back(bcol(c));
        val.push_back(-M);
        A.appendRow(static_cast<int>(ind.size()), ind.data(), val.data());
        rowlb.push_back(-inf);
        rowub.push_back(-rp.g(c, k));
        val.back() = M;
        A.appendRow(static_cast<int>(ind.size()), ind.data(), val.data());
        rowlb.push_back(-rp.g(c, k));
        rowub.push_back(inf);
      }
    // Candidate deviation facets (the axes are the column bounds).
    for (int c = 0; c < nc; ++c)
      for (const Vec3& n : dirs) {
        if ((n.array() != 0).count() == 1) continue;
        ind.clear();
        val.clear();
        for (int k = 0; k < 3; ++k)
          if (n[k] != 0) {
            ind.push_back(xcol(c, k));
            val.push_back(n[k]);
          }
        const double center = n.dot(rp.TC.row(c).transpose());
        A.appendRow(static_cast<int>(ind.size()), ind.data(), val.data());
        rowlb.push_back(center - r);
        rowub.push_back(center + r);
      }
    // Deviation facets of the watched non-candidate vertices.
    for (int i : W) {
      const Vec3 center = (rp.TN.row(i) - rp.X0.row(i)).transpose();
      for (const Vec3& n : dirs) {
        ind.clear();
        val.clear();
        for (int c = 0; c < nc; ++c) {
          const double bic = rp.B(i, c);
          if (std::abs(bic) < 1e-14) continue;
          for (int k = 0; k < 3; ++k)
            if (n[k] != 0) {
              ind.push_back(xcol(c, k));
              val.push_back(n[k] * bic);
            }
        }
        A.appendRow(static_cast<int>(ind.size()), ind.data(), val.data());
        rowlb.push_back(n.dot(center) - r);
        rowub.push_back(n.dot(center) + r);
      }
    }

    // Symmetry: an orbit is one decision (b_c = b_o for its mirror images o).
    for (int c = 0; c < static_cast<int>(rp.orbit.size()); ++c)
      for (const int o : rp.orbit[c])
        if (o > c) {
          const int cols[2] = {bcol(c), bcol(o)};
          const double vals[2] = {1.0, -1.0};
          A.appendRow(2, cols, vals);
          rowlb.push_back(0.0);
          rowub.push_back(0.0);
        }

    OsiClpSolverInterface si;
    si.messageHandler()->setLogLevel(0);
    si.loadProblem(A, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
    for (int c = 0; c < nc; ++c) si.setInteger(bcol(c));
    CbcModel model(si);
    model.setLogLevel(0);
    model.messageHandler()->setLogLevel(0);
    model.setUseElapsedTime(true);
    model.setMaximumSeconds(left);
    if (!incumbent.empty()) model.setBestSolution(incumbent.data(), ncols, incumbent_count, true);
    model.branchAndBound();
    ++stats.evaluations;
    ++stats.iterations;
    if (model.isProvenInfeasible()) {
      infeasible = true;
      break;
    }
    const double* sol = model.bestSolution();
    if (!sol) {
      stats.hit_limit = true;
      break;
    }
    stats.milp_lower_bound = model.getBestPossibleObjValue();
    stats.milp_optimal = model.isProvenOptimal();
    if (!stats.milp_optimal) stats.hit_limit = true;
    for (int c = 0; c < nc; ++c) {
      sel[c] = sol[bcol(c)] > 0.5;
      for (int k = 0; k < 3; ++k) x_milp(c, k) = sol[xcol(c, k)];
    }
    solved = true;

    // Lazy step: facet violations of every other vertex.
    std::vector<std::pair<double, int>> viol;
    if (nn > 0) {
      const Eigen::MatrixX3d D = rp.B * x_milp + rp.X0 - rp.TN;
      for (int i = 0; i < nn; ++i) {
        if (in_w[i]) continue;
        double worst = 0;
        for (const Vec3& n : dirs) worst = std::max(worst, std::abs(D.row(i).dot(n.transpose())));
        if (worst > r + 1e-9) viol.emplace_back(-(worst - r), i);
      }
    }
    if (viol.empty()) break;
    solved = false;  // the solution violates vertices not yet in the MILP
    const size_t keep = std::min<size_t>(viol.size(), std::max(1, opt.milp_add_per_round));
    std::partial_sort(viol.begin(), viol.begin() + keep, viol.end());
    for (size_t k = 0; k < keep; ++k) {
      in_w[viol[k].second] = 1;
      W.push_back(viol[k].second);
    }
  }

  if (!solved && !infeasible) {
    // No verified MILP answer within the limits: fall back to the fast path.
    MembraneResult res = select_fast(rp, opt);
    res.stats.hit_limit = true;
    res.stats.time_s = seconds_since(t0);
    return res;
  }
  if (infeasible) std::fill(sel.begin(), sel.end(), 1);

  const double delta = opt.delta_max * (1 - 1e-9);
  Eigen::MatrixX3d xC = solve_subset(rp, sel);
  if (!infeasible && all_deviations(rp, xC).maxCoeff() > delta) {
    const Eigen::MatrixX3d xp = project(rp, sel, x_milp);
    if (all_deviations(rp, xp).maxCoeff() <= all_deviations(rp, xC).maxCoeff()) xC = xp;
  }
  MembraneResult res = make_result(rp, sel, xC, opt);
  res.stats = stats;
  res.stats.setup_time_s = rp.setup_time_s;
  res.stats.time_s = seconds_since(t0);
  return res;
}

}  // namespace velum::detail
