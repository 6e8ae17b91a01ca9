#pragma once
// Internal: the exact anchor search (logic-based Benders: a CBC master over
// anchor sets, LP feasibility checks with cuts) on the reduced problem.
#include <Eigen/Core>
#include <vector>

#include "velum/membrane/reduced_problem.hpp"

namespace velum::detail {

/// Budget of bound_anchors (<= 0: none).
struct BoundLimits {
  double seconds = 0;  ///< wall clock (results then depend on timing)
  int checks = 0;      ///< feasibility LPs (deterministic)
};

/// The fast answer, then the bound search from it within limits; the
/// search's set when it is smaller. Stats carry the bound.
MembraneResult select_exact(const ReducedProblem& rp, const MembraneOptions& options, const BoundLimits& limits);

/// The Benders search of exact_selection.cpp.
struct AnchorBound {
  int lower_bound = 0;           ///< proven lower bound on the free anchors (#C + 1: no set is feasible)
  bool proven_infeasible = false;  ///< the search proved that no set is feasible
  bool hit_limit = false;        ///< stopped by the budget
  std::vector<char> selection;   ///< a feasible set with lower_bound anchors when the search found one
  Eigen::MatrixX3d positions;    ///< its candidate positions, in exact equilibrium
  int cuts = 0, master_solves = 0, checks = 0;  ///< checks: feasibility tests of anchor sets
  int primal_sets = 0;                          ///< incumbents found by the fast search from a master's solution
  double time_s = 0;
};

/// Lower bound on the number of free anchors (options.delta_max, symmetry
/// orbits, required anchors) and, within the budget, a smallest feasible
/// set. incumbent: a feasible selection (per candidate) or empty.
AnchorBound bound_anchors(const ReducedProblem& rp, const MembraneOptions& options,
                          const std::vector<char>& incumbent, const BoundLimits& limits);
/// The free anchors of a result as a selection per candidate.
std::vector<char> selection_of(const ReducedProblem& rp, const MembraneResult& res);
/// Writes the bound into res.stats (counts with the ground anchors).
void set_bound(MembraneResult& res, const ReducedProblem& rp, const AnchorBound& b);

}  // namespace velum::detail
