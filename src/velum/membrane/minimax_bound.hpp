#pragma once
// Internal: the smallest worst deviation an anchor set allows, bracketed
// from both sides by a reweighted least squares and a dual certificate
// (minimax_bound.cpp has the argument). The exact search's fast test of a
// set, ahead of its LPs (exact_selection.cpp).
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "velum/membrane/reduced_problem.hpp"

namespace velum::detail {

struct MinimaxBound {
  enum class Verdict { Feasible, Infeasible, Unknown } verdict = Verdict::Unknown;
  double lower = 0;          ///< every equilibrium of the set has max |x_i - t_i| >= lower (normalized)
  double upper = 0;          ///< the best positions found have max |x_i - t_i| = upper
  Eigen::MatrixX3d x;        ///< #C by 3: those positions (an exact equilibrium of the set)
  std::vector<int> support;  ///< Infeasible: candidates (not in the set) of a certificate, sorted
  std::vector<double> support_load;  ///< and their multipliers' effect S_cc |mu_c| (the largest matter most)
  int worst = -1;            ///< vertex of the largest deviation at the first iterate
  int iterations = 0;
  Eigen::VectorXd weights;   ///< Feasible: Lawson's weights (C rows, then N rows; 0 off play)
  double work = 0;  ///< multiply-adds of the deviations' matrix and the normal equations (see minimax_bound.cpp)
};

/// Is there an equilibrium of anchor set sel (per candidate, nonzero =
/// anchor, at a free position) with every vertex within radius of its
/// target? Feasible: x is one; Infeasible: every set whose anchors miss
/// `support` fails too (the certificate's bound is above radius); Unknown:
/// neither within max_iterations. Throws SolverError when the set leaves a
/// component without anchor. start_weights (C rows, then N rows; empty:
/// all 1, so that the first iterate is the least squares) warm-start
/// Lawson's iteration, e.g. from the weights of a set with one anchor more;
/// there, the N rows of weight 0 stay out of the iteration (and of the
/// certificate, whose loads are then 0 on them) until the rows in play are
/// within radius, when those of the others beyond it join. The iteration
/// also stops (Unknown) once `work` passes max_work. proof_only: only a
/// proof of infeasibility is wanted, so the iteration also gives up
/// (Unknown) once the certificate's bound, rising at its recent pace, would
/// stay below radius at max_iterations (Feasible is still returned when
/// found on the way).
MinimaxBound minimax_bound(const ReducedProblem& rp, const std::vector<char>& sel, double radius,
                           int max_iterations = 300, const Eigen::VectorXd& start_weights = {},
                           double max_work = std::numeric_limits<double>::infinity(), bool proof_only = false);

/// Lawson's start for minimax_bound (start_weights) from the deviations dev
/// (#V) of the set's least squares: 1 on every candidate and on the other
/// vertices within radius / 3 of the worst, 0 on the rest (those that come
/// beyond radius join later).
Eigen::VectorXd lawson_start(const ReducedProblem& rp, const Eigen::VectorXd& dev, double radius);

}  // namespace velum::detail
