// Layout benchmark: candidate generation (direction graph, farthest-point
// seeds, tracing) and 20 greedy insertions on a ~20k-face mesh.
#include <benchmark/benchmark.h>

#include <cmath>

#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/layout/path_system.hpp"

namespace {

struct Fixture {
  velum::TriMesh mesh;
  velum::Topology topology;
  velum::CrossField field;
};

// The canopy example at a resolution giving about 20k faces, with its cross field.
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.mesh = velum::make_example("canopy", 116);
    x.topology = velum::build_topology(x.mesh);
    x.field = velum::compute_cross_field(x.mesh, x.topology);
    return x;
  }();
  return f;
}

void BM_Candidates(benchmark::State& state) {
  const Fixture& f = fixture();
  velum::PathSystemOptions o;
  o.num_seeds = static_cast<int>(state.range(0));
  for (auto _ : state) {
    velum::PathSystem ps(f.mesh, f.topology, f.field, o);
    benchmark::DoNotOptimize(ps.candidates().size());
  }
  state.counters["faces"] = f.mesh.num_faces();
  state.counters["candidates"] = 2 * o.num_seeds;
}

void BM_Insert20(benchmark::State& state) {
  const Fixture& f = fixture();
  velum::PathSystemOptions o;
  o.num_seeds = static_cast<int>(state.range(0));
  int inserted = 0, patches = 0;
  for (auto _ : state) {
    state.PauseTiming();
    velum::PathSystem ps(f.mesh, f.topology, f.field, o);
    state.ResumeTiming();
    inserted = 0;
    for (int i = 0; i < 20; ++i) inserted += ps.insert_next().inserted ? 1 : 0;
    patches = ps.layout().num_patches();
  }
  state.counters["faces"] = f.mesh.num_faces();
  state.counters["inserted"] = inserted;
  state.counters["patches"] = patches;
}

void BM_Voronoi(benchmark::State& state) {
  const Fixture& f = fixture();
  velum::VoronoiOptions o;
  o.regions = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(velum::voronoi_layout(f.mesh, f.topology, o).num_patches());
}

}  // namespace

BENCHMARK(BM_Candidates)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Insert20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Voronoi)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
