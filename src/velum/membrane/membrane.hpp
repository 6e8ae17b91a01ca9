#pragma once
// Anchor selection and equilibrium of the tensile membrane on a patch layout
// (paper section 4.1, eq. 1-5; DESIGN.md "Membrane"):
//   minimize  sum_i |v_i - t_i|^2 + w_anchor |A|
//   s.t.      eq. 1 (membrane_model.hpp) at every non-anchor vertex,
//             |v_i - t_i| <= delta_max at every vertex,
// anchors A chosen among candidates on the patch sides. All lengths are
// fractions of the target's bounding-box diagonal and the squared deviations
// are measured in those units, so nothing depends on the mesh's units. With
// w_anchor = 10 one anchor outweighs sum |v_i - t_i|^2 unless the mesh has
// more than ~10 / delta_max^2 vertices: in practice the count is minimized
// first and the squared error breaks ties.
// Two solvers: a greedy on the least-squares positions (fast_selection.cpp)
// and a Benders search that proves the smallest count with free anchor
// positions, as eq. 5 allows (exact_selection.cpp); the second also gives
// the first a proven lower bound (MembraneOptions::bound_checks).
#include <memory>
#include <vector>
#include "velum/core/symmetry.hpp"

#include "velum/core/linear_solver.hpp"
#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/layout/layout.hpp"
#include "velum/membrane/membrane_model.hpp"

namespace velum {

/// Which boundary vertices are fixed ground anchors (up axis z).
enum class GroundMode {
  None,    ///< no ground anchors
  Auto,    ///< boundary vertices within ground_tolerance of the lowest boundary vertex
  Height,  ///< boundary vertices within ground_tolerance of z = ground_height
};

enum class AnchorSolver {
  Fast,   ///< reduced problem + greedy add / prune / swap (any size)
  Exact,  ///< Benders search (Clp + CBC) from the fast answer: proves the smallest count or stops at time_limit_s
};

/// How the greedy step picks the anchor to add near the worst vertex.
enum class GreedyRule {
  BestNearby,  ///< of the greedy_trials candidates nearest the worst vertex, the one that most reduces the max deviation
  Nearest,     ///< the candidate nearest the worst vertex (one evaluation per step)
};

struct MembraneOptions {
  /// Allowed deviation |v_i - t_i| at every vertex, fraction of the bbox diagonal (paper: 2%).
  double delta_max = 0.02;
  /// Cost of one anchor against sum |v_i - t_i|^2 in diagonal units (paper eq. 3: 10).
  /// Fast solver: after the greedy and the pruning minimize the count, it
  /// adds an anchor (orbit) near the worst vertex while that lowers
  /// sum |v_i - t_i|^2 by more than w_anchor per anchor added; so a larger
  /// w_anchor never gives more anchors nor a smaller E_approx. The exact
  /// solver minimizes the count first (the paper's objective whenever
  /// w_anchor exceeds every possible E_approx, #V delta_max^2), then runs
  /// the same step from its smallest set.
  double w_anchor = 10.0;
  AnchorSolver solver = AnchorSolver::Fast;
  /// Spacing of the candidates sampled along each patch side, fraction of the diagonal.
  double anchor_spacing = 0.05;
  GroundMode ground = GroundMode::None;
  /// z of the ground for GroundMode::Height, in the mesh's units (a coordinate).
  double ground_height = 0.0;
  /// Height tolerance of ground vertices, fraction of the diagonal.
  double ground_tolerance = 1e-3;
  /// Membrane equations, including the boundary model (free edges or edge
  /// cables, membrane_model.hpp): the reduction, both solvers and the
  /// residual use it.
  MembraneModelOptions model = {};
  SolverBackend backend = SolverBackend::Eigen;

  // --- fast solver
  /// Measured on a 10k-vertex canopy (bench_membrane BM_Variants): Nearest
  /// reaches the same anchor count as BestNearby with ~6x fewer evaluations.
  GreedyRule greedy = GreedyRule::Nearest;
  /// Candidates tried per greedy step (BestNearby) and per swap.
  int greedy_trials = 8;
  /// Rounds of swap moves after pruning (0 = none). Swaps lower the squared
  /// error at equal count and rarely remove an anchor; each round costs about
  /// #anchors x greedy_trials evaluations, so they are off by default.
  int swap_rounds = 0;
  /// Warm start: vertex ids of anchors to start the greedy from (those that
  /// are free candidates; others are ignored), e.g. the anchors of the
  /// previous layout during refinement. The prune step may remove them.
  std::vector<int> initial_anchors = {};
  /// Vertex ids that are always anchors (e.g. the tips of ear triangles,
  /// which any membrane model collapses onto their chord otherwise); those
  /// that are not free candidates are ignored. Never pruned or swapped.
  std::vector<int> required_anchors = {};
  /// Vertex ids that are never anchors (removed by the designer), sorted:
  /// left out of the candidates and the masts.
  std::vector<int> excluded_anchors = {};
  /// Interior vertices a mast may hold (mast_candidates, e.g. the peaks of
  /// the target): candidates like the others in both solvers, and the
  /// chosen ones are anchors of kind Mast. Construction-level.
  std::vector<int> masts = {};
  /// Cap on subset evaluations (deterministic stop).
  int max_evaluations = 20000;
  /// Mirror symmetry of the target (null or empty = none): the candidates
  /// are closed under it and both solvers decide each orbit (a candidate and
  /// its mirror images) as one, so the anchor set maps onto itself.
  /// Construction-level, like the candidates.
  std::shared_ptr<const SymmetryGroup> symmetry = {};
  /// When the least-squares positions of a subset exceed delta_max by at most
  /// this factor, look for other positions of the same anchors that meet it
  /// (reweighted least squares, repair_iterations per round; 0 = off).
  double repair_ratio = 1.5;
  int repair_iterations = 10;
  /// Descent after the pruning: each anchor left out when minimax positions
  /// of the others (minimax_bound, up to descent_iterations Lawson steps)
  /// still hold delta_max, two neighbouring anchors merged into one between
  /// them, three replaced by two (with up to half of descent_work) and runs
  /// along a boundary loop respaced with one fewer, when that holds; the
  /// anchors then at the positions closest to
  /// their targets within delta_max (off least squares, as eq. 5 allows);
  /// and when every candidate fails at least squares, by less than 3 x
  /// delta_max, the search starts from every candidate at minimax positions.
  /// 0 = off (the greedy's least-squares answer). It ends when its
  /// multiply-adds pass descent_work (a deterministic cap: seconds at most
  /// on one core).
  int descent_iterations = 100;
  double descent_work = 1e10;

  // --- both solvers
  /// Wall-clock limit of the selection in seconds (<= 0: none). Hitting it is
  /// reported in the statistics; results then depend on timing.
  double time_limit_s = 60.0;
  /// Called about every 2 s of the selection with stage "membrane", the
  /// fraction of time_limit_s spent (-1 without a limit) and where the
  /// search stands; it may throw to stop the selection (the command line's
  /// Ctrl-C does: the exact search used to run its full minute after one).
  /// Empty: none.
  ProgressFn progress = {};

  /// Fast solver: feasibility LPs the lower-bound search may spend after the
  /// greedy (0 = no bound; deterministic). Each costs about one greedy
  /// evaluation to a few; the bound is proven whatever the budget, only
  /// less tight when it runs out. The exact solver searches until
  /// time_limit_s instead.
  int bound_checks = 0;
};

enum class AnchorKind {
  Fixed,  ///< on the ground (MembraneOptions::ground): held at its target
  Free,   ///< a selected candidate: a point anchor at its equilibrium position
  Edge,   ///< a vertex of a rigid edge or mast ring (LoopSupport::Fixed): held at its target, not counted as an anchor
  Mast,   ///< a selected mast candidate (MembraneOptions::masts): a point anchor held by a mast from below
};

/// True for the anchors a solver selected (Free and Mast), false for the held ones.
inline bool is_selected(AnchorKind k) { return k == AnchorKind::Free || k == AnchorKind::Mast; }
/// "ground", "free", "edge" or "mast" (anchors.csv, design.json).
const char* anchor_kind_name(AnchorKind k);

struct Anchor {
  int vertex = -1;
  Vec3 position = Vec3::Zero();  ///< equilibrium position, mesh units
  AnchorKind kind = AnchorKind::Free;
  /// Net pull of the membrane and, for EdgeModel::Cable, of the edge cables
  /// ending here: sum_j (w_ij + c_ij) (v_j - v_i), mesh units (per unit prestress).
  Vec3 force = Vec3::Zero();
};

struct MembraneStats {
  int evaluations = 0;        ///< anchor subsets evaluated (fast; plus the bound search's feasibility tests)
  int full_evaluations = 0;   ///< evaluations checked on every vertex (fast)
  int iterations = 0;         ///< greedy additions + prune/swap moves (fast; plus the bound search's master solves)
  int repairs = 0;            ///< subsets made feasible by moving the anchors off least squares (fast)
  double setup_time_s = 0;    ///< per-layout factorization and reduction
  double time_s = 0;          ///< selection time
  bool hit_limit = false;     ///< stopped by time_limit_s or max_evaluations
  /// Proven lower bound on the anchor count (ground anchors included) for
  /// delta_max with free anchor positions (paper eq. 5), the orbits of the
  /// symmetry and the required anchors; 0 when none was computed.
  int lower_bound = 0;
  bool proven_optimal = false;     ///< the count equals the lower bound
  bool proven_infeasible = false;  ///< no set of candidates holds the membrane within delta_max
  int bound_cuts = 0;              ///< cuts of the bound search (exact_selection.cpp)
  double bound_time_s = 0;         ///< time of the bound search (included in time_s)
};

struct MembraneResult {
  Eigen::MatrixX3d positions;            ///< #V by 3 equilibrium positions, mesh units
  /// Held vertices first (ground and rigid-edge vertices, by id), then the selected ones.
  std::vector<Anchor> anchors;
  double max_deviation = 0;              ///< max |v_i - t_i| / diagonal
  double mean_deviation = 0;             ///< mean |v_i - t_i| / diagonal
  std::vector<double> patch_max_deviation;  ///< per patch of the layout, max over its vertices
  double residual = 0;                   ///< equilibrium_residual (membrane_model.hpp)
  double objective = 0;                  ///< sum |v_i - t_i|^2 (diagonal units) + w_anchor |A|
  bool feasible = false;                 ///< max_deviation <= delta_max
  int num_candidates = 0;                ///< free candidates (ground vertices excluded)
  MembraneStats stats;
  /// Point anchors: ground and selected (the vertices of rigid edges, kind Edge, are not counted).
  int num_anchors() const {
    int n = 0;
    for (const Anchor& a : anchors) n += a.kind != AnchorKind::Edge;
    return n;
  }
  /// Vertices held by rigid edges and mast rings (kind Edge).
  int num_edge_held() const { return static_cast<int>(anchors.size()) - num_anchors(); }
  /// Anchors held by masts (kind Mast; counted in num_anchors too).
  int num_masts() const {
    int n = 0;
    for (const Anchor& a : anchors) n += a.kind == AnchorKind::Mast;
    return n;
  }
};

/// The per-layout state of the anchor problem: candidates, ground anchors and
/// the reduction of the membrane to the candidate set (one sparse
/// factorization and a multi-RHS solve). Build it once per layout and call
/// solve() for any delta_max / w_anchor / solver settings: each call reuses
/// the reduction. Copies what it needs; the inputs may be destroyed after
/// construction. Construction uses the layout-level options (anchor_spacing,
/// ground*, model, backend); solve() uses the others.
class MembraneSolver {
public:
  /// Throws InvalidInputError when the sizes of layout and mesh disagree or a
  /// connected component of the mesh has no candidate and no ground vertex.
  MembraneSolver(const TriMesh& target, const Topology& topo, const Layout& layout, const MembraneOptions& options = {});
  /// Same with an explicit candidate list (vertex ids; ground vertices in it are dropped).
  MembraneSolver(const TriMesh& target, const Topology& topo, const Layout& layout, std::vector<int> candidates,
                 const MembraneOptions& options = {});
  ~MembraneSolver();
  MembraneSolver(MembraneSolver&&) noexcept;
  MembraneSolver& operator=(MembraneSolver&&) noexcept;

  /// Selects anchors and solves the equilibrium (options.solver).
  MembraneResult solve(const MembraneOptions& options) const;
  /// The least-squares equilibrium with exactly these free anchors (a subset
  /// of candidates()) plus the ground anchors; feasible is judged against
  /// options.delta_max.
  MembraneResult evaluate(const std::vector<int>& free_anchors, const MembraneOptions& options) const;

  /// The statistics of answer (a result of this solver) with its proven
  /// lower bound filled in: options.bound_checks feasibility LPs (at least
  /// one master solve) and options.time_limit_s. The anchors stay.
  MembraneStats bound(const MembraneResult& answer, const MembraneOptions& options) const;

  const std::vector<int>& candidates() const;  ///< free candidates, sorted
  const std::vector<int>& ground() const;      ///< fixed ground anchors, sorted
  double setup_time_s() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot: builds the MembraneSolver of the layout and solves.
MembraneResult solve_membrane(const TriMesh& target, const Topology& topo, const Layout& layout,
                              const MembraneOptions& options = {});

}  // namespace velum
