#pragma once
// Internal: the fast anchor search (greedy addition, pruning, swaps) on the
// reduced problem.
#include "velum/membrane/reduced_problem.hpp"

namespace velum::detail {

/// A small feasible anchor set by the greedy search of fast_selection.cpp
/// (not proven smallest; stats count the evaluations).
MembraneResult select_fast(const ReducedProblem& rp, const MembraneOptions& options);

}  // namespace velum::detail
