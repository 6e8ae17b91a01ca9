// Anchor selection: fast path vs the CBC MILP, anchors and time.
//   BM_Setup      per-layout reduction (factorization of K_NN, B, Schur complement)
//   BM_Fast       one anchor selection on a prepared layout (the pipeline's per-layout evaluation)
//   BM_Exact/Fast on small instances: anchor counts side by side
//   BM_EdgeModels free edges vs edge cables (T/p = 0.2 and 5 bbox diagonals):
//                 anchor counts at delta 2% on a hypar (boundary candidates
//                 only, the probe), a dome, a wave and real meshes
// Target: BM_Fast <= 100 ms at 10k vertices (without the descent, as the
// design evaluates each layout).
#include <benchmark/benchmark.h>

#include "../tests/membrane/layout_helpers.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

struct Case {
  TriMesh mesh;
  Topology topo;
  Layout layout;
};

Case make_case(const char* name, int resolution) {
  Case c;
  c.mesh = make_example(name, resolution);
  c.topo = build_topology(c.mesh);
  c.layout = velum::testing::quadrant_layout(c.mesh, c.topo);
  return c;
}

// canopy (ring disk): resolution 2n gives 6 n^2 faces: 36 -> ~2k faces, 82 -> ~10k, 116 -> ~20k faces (~10k vertices).
const int kSizes[] = {36, 82, 116};

void BM_Setup(benchmark::State& state) {
  const Case c = make_case("canopy", static_cast<int>(state.range(0)));
  for (auto _ : state) {
    MembraneSolver solver(c.mesh, c.topo, c.layout);
    benchmark::DoNotOptimize(solver.candidates().data());
  }
  state.counters["V"] = c.mesh.num_vertices();
  state.counters["F"] = c.mesh.num_faces();
}

// range(2): the descent at minimax positions (MembraneOptions::
// descent_iterations; off in the design's per-layout evaluations, on in its
// last step and in `velum membrane`).
void BM_Fast(benchmark::State& state) {
  const Case c = make_case("canopy", static_cast<int>(state.range(0)));
  const MembraneSolver solver(c.mesh, c.topo, c.layout);
  MembraneOptions o;
  o.delta_max = static_cast<double>(state.range(1)) / 1000.0;
  if (state.range(2) == 0) o.descent_iterations = 0;
  MembraneResult r;
  for (auto _ : state) r = solver.solve(o);
  state.counters["V"] = c.mesh.num_vertices();
  state.counters["C"] = r.num_candidates;
  state.counters["anchors"] = r.num_anchors();
  state.counters["feasible"] = r.feasible;
  state.counters["evals"] = r.stats.evaluations;
  state.counters["full_evals"] = r.stats.full_evaluations;
  state.counters["max_dev"] = r.max_deviation;
  state.counters["setup_s"] = solver.setup_time_s();
}

// Search variants at 10k vertices, delta 4%: greedy rule (0 best of nearby, 1 nearest) x swap rounds x repair.
void BM_Variants(benchmark::State& state) {
  static const Case c = make_case("canopy", kSizes[2]);
  static const MembraneSolver solver(c.mesh, c.topo, c.layout);
  MembraneOptions o;
  o.delta_max = 0.04;
  o.greedy = state.range(0) == 0 ? GreedyRule::BestNearby : GreedyRule::Nearest;
  o.swap_rounds = static_cast<int>(state.range(1));
  o.repair_iterations = static_cast<int>(state.range(2));
  o.descent_iterations = 0;  // the search variants as measured before the descent
  MembraneResult r;
  for (auto _ : state) r = solver.solve(o);
  state.counters["anchors"] = r.num_anchors();
  state.counters["feasible"] = r.feasible;
  state.counters["evals"] = r.stats.evaluations;
  state.counters["full_evals"] = r.stats.full_evaluations;
}

struct Small {
  const char* name;
  int resolution;
  double spacing, delta;
};
const Small kSmall[] = {{"hypar", 6, 0.1, 0.03}, {"wave", 8, 0.1, 0.03}, {"vault", 6, 0.1, 0.03}};

void BM_Small(benchmark::State& state, AnchorSolver solver_kind) {
  const Small& s = kSmall[state.range(0)];
  const Case c = make_case(s.name, s.resolution);
  MembraneOptions o;
  o.anchor_spacing = s.spacing;
  o.delta_max = s.delta;
  o.solver = solver_kind;
  const MembraneSolver solver(c.mesh, c.topo, c.layout, o);
  MembraneResult r;
  for (auto _ : state) r = solver.solve(o);
  state.SetLabel(s.name);
  state.counters["V"] = c.mesh.num_vertices();
  state.counters["C"] = r.num_candidates;
  state.counters["anchors"] = r.num_anchors();
  state.counters["optimal"] = r.stats.proven_optimal;
}

void BM_SmallFast(benchmark::State& state) { BM_Small(state, AnchorSolver::Fast); }
void BM_SmallExact(benchmark::State& state) { BM_Small(state, AnchorSolver::Exact); }

// Free edges vs edge cables. Cases: 0 hypar 32x32, every boundary vertex a
// candidate, one patch; 1 dome, 2 wave (quadrant patches, default spacing);
// 3 station.ply, 4 inspired_mesh.obj (real canopies, quadrant patches,
// spacing 3%). Models: 0 free, 1 cable T/p = 0.2 diagonal, 2 cable 5 diagonals.
struct EdgeCase {
  const char* label;
  Case c;
  std::vector<int> candidates;  // empty: anchor_candidates of the layout
  double spacing = 0.05;
};

const EdgeCase& edge_case(int k) {
  static std::vector<EdgeCase> cases;
  if (cases.empty()) {
    auto example = [](const char* name, int res) {
      EdgeCase e;
      e.label = name;
      e.c = make_case(name, res);
      return e;
    };
    auto real = [](const char* file) {
      EdgeCase e;
      e.label = file;
      e.c.mesh = load_surface(std::string(VELUM_DATA_DIR) + "/" + file).mesh;
      e.c.topo = build_topology(e.c.mesh);
      e.c.layout = velum::testing::quadrant_layout(e.c.mesh, e.c.topo);
      e.spacing = 0.03;
      return e;
    };
    EdgeCase h = example("hypar", 32);
    h.c.layout = velum::testing::single_patch_layout(h.c.mesh, h.c.topo);
    for (int v = 0; v < h.c.mesh.num_vertices(); ++v)
      if (h.c.topo.boundary_vertex[v]) h.candidates.push_back(v);
    cases.push_back(std::move(h));
    cases.push_back(example("dome", 20));
    cases.push_back(example("wave", 24));
    cases.push_back(real("station.ply"));
    cases.push_back(real("inspired_mesh.obj"));
  }
  return cases[k];
}

void BM_EdgeModels(benchmark::State& state) {
  const EdgeCase& e = edge_case(static_cast<int>(state.range(0)));
  const double tension[] = {0.0, 0.2, 5.0};
  MembraneOptions o;
  o.delta_max = 0.02;
  o.anchor_spacing = e.spacing;
  const double f = tension[state.range(1)];
  if (f > 0) o.model = {.edges = EdgeModel::Cable, .cable_tension = f * bbox_diagonal(e.c.mesh.V)};
  MembraneResult r;
  for (auto _ : state) {
    const MembraneSolver solver = e.candidates.empty() ? MembraneSolver(e.c.mesh, e.c.topo, e.c.layout, o)
                                                       : MembraneSolver(e.c.mesh, e.c.topo, e.c.layout, e.candidates, o);
    r = solver.solve(o);
  }
  state.SetLabel(std::string(e.label) + (f > 0 ? " cable T/p=" + std::to_string(f).substr(0, 3) + "diag" : " free"));
  state.counters["V"] = e.c.mesh.num_vertices();
  state.counters["C"] = r.num_candidates;
  state.counters["anchors"] = r.num_anchors();
  state.counters["feasible"] = r.feasible;
  state.counters["max_dev"] = r.max_deviation;
  state.counters["residual"] = r.residual;
}

}  // namespace

BENCHMARK(BM_EdgeModels)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Setup)->Arg(kSizes[0])->Arg(kSizes[1])->Arg(kSizes[2])->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Fast)
    ->Args({kSizes[0], 20, 0})
    ->Args({kSizes[1], 20, 0})
    ->Args({kSizes[2], 20, 0})
    ->Args({kSizes[0], 20, 1})
    ->Args({kSizes[1], 20, 1})
    ->Args({kSizes[2], 20, 1})
    ->Args({kSizes[2], 40, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Variants)
    ->ArgsProduct({{0, 1}, {0, 1, 3}, {0, 10}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SmallFast)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_SmallExact)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
