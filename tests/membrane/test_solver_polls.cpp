// The polled Clp and CBC solves of the exact anchor search (solver_polls):
// the poll runs while the solver works, a throw from it stops the solve and
// comes out of it, and a poll that does not throw leaves the answer alone.
#include <gtest/gtest.h>

#include <CbcModel.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <functional>
#include <stdexcept>
#include <vector>

#include "velum/membrane/solver_polls.hpp"

using namespace velum::detail;

namespace {

// A deterministic pseudo-random stream in [0, 1).
struct Stream {
  unsigned long long s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

// A set cover like the exact search's masters: n binary columns of cost 1,
// m rows "at least one of these k".
OsiClpSolverInterface set_cover(int n, int m, int k, unsigned long long seed) {
  Stream r{seed};
  CoinPackedMatrix A(false, 0, 0);
  A.setDimensions(0, n);
  for (int i = 0; i < m; ++i) {
    std::vector<int> idx;
    while (static_cast<int>(idx.size()) < k) {
      const int j = static_cast<int>(r.next() * n);
      if (std::find(idx.begin(), idx.end(), j) == idx.end()) idx.push_back(j);
    }
    std::sort(idx.begin(), idx.end());
    const std::vector<double> ones(k, 1.0);
    A.appendRow(k, idx.data(), ones.data());
  }
  const std::vector<double> lo(n, 0.0), up(n, 1.0), cost(n, 1.0), rlo(m, 1.0), rup(m, COIN_DBL_MAX);
  OsiClpSolverInterface si;
  si.messageHandler()->setLogLevel(0);
  si.loadProblem(A, lo.data(), up.data(), cost.data(), rlo.data(), rup.data());
  for (int j = 0; j < n; ++j) si.setInteger(j);
  return si;
}

// A dense LP: max sum x subject to A x <= 1, 0 <= x <= 1, A positive.
OsiClpSolverInterface dense_lp(int n, unsigned long long seed) {
  Stream r{seed};
  CoinPackedMatrix A(false, 0, 0);
  A.setDimensions(0, n);
  std::vector<int> idx(n);
  for (int j = 0; j < n; ++j) idx[j] = j;
  for (int i = 0; i < n; ++i) {
    std::vector<double> row(n);
    for (double& a : row) a = 0.01 + r.next();
    A.appendRow(n, idx.data(), row.data());
  }
  const std::vector<double> lo(n, 0.0), up(n, 1.0), cost(n, -1.0), rlo(n, -COIN_DBL_MAX), rup(n, 1.0);
  OsiClpSolverInterface si;
  si.messageHandler()->setLogLevel(0);
  si.loadProblem(A, lo.data(), up.data(), cost.data(), rlo.data(), rup.data());
  return si;
}

CbcModel quiet_model(OsiClpSolverInterface& si) {
  CbcModel model(si);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  model.setNumberStrong(0);  // as the exact search's masters
  model.setNumberBeforeTrust(0);
  return model;
}

}  // namespace

TEST(SolverPolls, BranchAndBoundPollsEveryNodeAndStopsAtAThrow) {
  OsiClpSolverInterface si = set_cover(50, 120, 5, 7);
  // Unpolled: the reference answer, and enough nodes to stop within.
  CbcModel plain = quiet_model(si);
  branch_and_bound_polled(plain, nullptr);
  ASSERT_TRUE(plain.isProvenOptimal());
  ASSERT_GT(plain.getNodeCount(), 100);
  // Polled without a throw: the same optimum, one call per node or so.
  int calls = 0;
  const std::function<void()> count = [&] { ++calls; };
  CbcModel polled = quiet_model(si);
  branch_and_bound_polled(polled, &count);
  ASSERT_TRUE(polled.isProvenOptimal());
  EXPECT_DOUBLE_EQ(polled.getObjValue(), plain.getObjValue());
  EXPECT_GE(calls, plain.getNodeCount() / 2);
  // A throw at the 10th call ends the search there and comes out.
  calls = 0;
  const std::function<void()> stop = [&] {
    if (++calls == 10) throw std::runtime_error("interrupted");
  };
  CbcModel stopped = quiet_model(si);
  EXPECT_THROW(branch_and_bound_polled(stopped, &stop), std::runtime_error);
  EXPECT_EQ(calls, 10);
  EXPECT_LT(stopped.getNodeCount(), plain.getNodeCount() / 4);
}

TEST(SolverPolls, InitialSolvePollsEveryIterationAndStopsAtAThrow) {
  OsiClpSolverInterface plain = dense_lp(120, 11);
  keep_our_signal_handlers(plain);
  initial_solve_polled(plain, nullptr);
  ASSERT_TRUE(plain.isProvenOptimal());
  const int iterations = plain.getIterationCount();
  ASSERT_GT(iterations, 40);
  int calls = 0;
  const std::function<void()> count = [&] { ++calls; };
  OsiClpSolverInterface polled = dense_lp(120, 11);
  keep_our_signal_handlers(polled);
  initial_solve_polled(polled, &count);
  ASSERT_TRUE(polled.isProvenOptimal());
  EXPECT_NEAR(polled.getObjValue(), plain.getObjValue(), 1e-9 * std::abs(plain.getObjValue()));
  EXPECT_GE(calls, iterations / 2);
  calls = 0;
  const std::function<void()> stop = [&] {
    if (++calls == 5) throw std::runtime_error("interrupted");
  };
  OsiClpSolverInterface stopped = dense_lp(120, 11);
  keep_our_signal_handlers(stopped);
  EXPECT_THROW(initial_solve_polled(stopped, &stop), std::runtime_error);
  EXPECT_EQ(calls, 5);
  EXPECT_FALSE(stopped.isProvenOptimal());
}

namespace {
volatile std::sig_atomic_t seen = 0;
void mark(int) { seen = 1; }
}  // namespace

TEST(SolverPolls, ASignalDuringAnLPReachesTheProcesssHandler) {
  // Clp's own SIGINT handler took a Ctrl-C during an LP (and stopped only
  // that LP); with keep_our_signal_handlers the process's handler gets it.
  struct sigaction ours {
  }, before{};
  ours.sa_handler = mark;
  sigemptyset(&ours.sa_mask);
  ASSERT_EQ(sigaction(SIGINT, &ours, &before), 0);
  seen = 0;
  OsiClpSolverInterface lp = dense_lp(60, 3);
  keep_our_signal_handlers(lp);
  bool raised = false;
  const std::function<void()> raise_once = [&] {
    if (!raised) {
      raised = true;
      std::raise(SIGINT);
    }
  };
  initial_solve_polled(lp, &raise_once);
  sigaction(SIGINT, &before, nullptr);
  EXPECT_TRUE(raised);
  EXPECT_EQ(seen, 1);
  EXPECT_TRUE(lp.isProvenOptimal());  // Clp did not stop at it either
}
