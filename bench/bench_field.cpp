// Timing of the field stage: principal curvatures and the whole cross field
// (curvature + frames + one Hermitian solve + matchings + singularities) on a
// warped grid (open, anisotropic) and an icosphere (closed, the fallback path)
// of about 10k and 100k vertices. Target: <= 1 s for 100k vertices.
#include <benchmark/benchmark.h>

#include <cmath>

#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/cross_field.hpp"

using namespace velum;

namespace {

TriMesh wave(int n) {
  return map_vertices(make_grid(n, n, 2, 2), [](const Vec3& p) {
    return Vec3(p.x(), p.y(), 0.3 * std::sin(3 * p.x()) * std::cos(2 * p.y()));
  });
}

// n = 100 -> 10201 vertices, n = 316 -> 100489 vertices.
void BM_Curvature_Wave(benchmark::State& state) {
  const TriMesh m = wave(static_cast<int>(state.range(0)));
  const Topology t = build_topology(m);
  for (auto _ : state) benchmark::DoNotOptimize(principal_curvatures(m, t));
  state.counters["vertices"] = m.num_vertices();
}
BENCHMARK(BM_Curvature_Wave)->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CrossField_Wave(benchmark::State& state) {
  const TriMesh m = wave(static_cast<int>(state.range(0)));
  const Topology t = build_topology(m);
  int singularities = 0;
  for (auto _ : state) {
    const CrossField f = compute_cross_field(m, t);
    singularities = static_cast<int>(f.singularities.size());
  }
  state.counters["vertices"] = m.num_vertices();
  state.counters["singularities"] = singularities;
}
BENCHMARK(BM_CrossField_Wave)->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime();

// Subdivisions 5 -> 10242 vertices, 7 -> 163842 vertices (no curvature
// anisotropy: the smoothest-field fallback with its inverse iterations).
void BM_CrossField_Sphere(benchmark::State& state) {
  const TriMesh m = make_sphere(static_cast<int>(state.range(0)));
  const Topology t = build_topology(m);
  for (auto _ : state) benchmark::DoNotOptimize(compute_cross_field(m, t));
  state.counters["vertices"] = m.num_vertices();
}
BENCHMARK(BM_CrossField_Sphere)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
