// MembraneSolver: the reduced problem of a layout (reduced_problem.cpp),
// built once, and the anchor searches on it (fast_selection.cpp,
// exact_selection.cpp).
#include <algorithm>
#include <chrono>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/timing.hpp"
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/membrane/exact_selection.hpp"
#include "velum/membrane/fast_selection.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/membrane/reduced_problem.hpp"

namespace velum {

struct MembraneSolver::Impl {
  detail::ReducedProblem rp;
};

namespace {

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
  detail::build_reduced(impl_->rp, target, topo, layout, std::move(candidates), options);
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
  const auto t0 = Clock::now();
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

