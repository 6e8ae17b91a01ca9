#pragma once
// Internal: Clp and CBC solves that call a poll function while they run and
// leave the process's signal handlers to the process. The exact anchor
// search (exact_selection.cpp) polls its progress report, which throws at
// the command line's Ctrl-C: a long LP or master then stops within a report
// instead of running to its end.
#include <functional>

class CbcModel;
class OsiClpSolverInterface;

namespace velum::detail {

/// Clp's initialSolve installs a SIGINT handler of its own while it runs
/// (and stops only that LP at a Ctrl-C): this switches it off for lp.
void keep_our_signal_handlers(OsiClpSolverInterface& lp);

/// lp.initialSolve(), with poll (when not null) called at the end of every
/// simplex iteration. An exception from poll stops the solve and is
/// rethrown from here.
void initial_solve_polled(OsiClpSolverInterface& lp, const std::function<void()>* poll);

/// model.branchAndBound(), with poll (when not null) called after every
/// node. An exception from poll stops the search and is rethrown from here.
void branch_and_bound_polled(CbcModel& model, const std::function<void()>* poll);

}  // namespace velum::detail
