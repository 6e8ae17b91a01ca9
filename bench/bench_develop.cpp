// Developability loop on ~20k-face meshes cut into ~10 patches (DESIGN.md
// "Flattening"; target <= 1 s per loop round on 2 cores).
//   bench_develop --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "velum/core/topology.hpp"
#include "velum/develop/develop.hpp"
#include "velum/examples/shapes.hpp"

namespace {

using namespace velum;

struct Case {
  TriMesh mesh;
  Topology topo;
  Eigen::VectorXi face_patch;
  std::vector<int> anchors;
};

Vec3 centroid(const TriMesh& m, int f) {
  return (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
}

// Dome (58 rings: 20184 faces): a central disk plus 9 sectors of the ring.
Case dome_case() {
  Case c;
  c.mesh = make_example("dome", 58);
  c.topo = build_topology(c.mesh);
  c.face_patch.resize(c.mesh.num_faces());
  for (int f = 0; f < c.mesh.num_faces(); ++f) {
    const Vec3 p = centroid(c.mesh, f);
    const double r = std::hypot(p.x(), p.y());
    const double a = std::atan2(p.y(), p.x()) + std::numbers::pi;
    c.face_patch(f) = r < 1.6 ? 0 : 1 + std::min(8, static_cast<int>(a / (2 * std::numbers::pi) * 9));
  }
  const auto& loop = c.topo.boundary_loops[0];
  for (size_t i = 0; i < loop.size(); i += 4) c.anchors.push_back(loop[i]);
  return c;
}

// Wave (130 x 78 cells: 20280 faces): a 5 x 2 grid of patches.
Case wave_case() {
  Case c;
  c.mesh = make_example("wave", 130);
  c.topo = build_topology(c.mesh);
  c.face_patch.resize(c.mesh.num_faces());
  for (int f = 0; f < c.mesh.num_faces(); ++f) {
    const Vec3 p = centroid(c.mesh, f);
    const int i = std::min(4, static_cast<int>((p.x() + 5) / 2.0));
    const int j = p.y() > 0 ? 1 : 0;
    c.face_patch(f) = 2 * i + j;
  }
  const auto& loop = c.topo.boundary_loops[0];
  for (size_t i = 0; i < loop.size(); i += 4) c.anchors.push_back(loop[i]);
  return c;
}

const Case& get_case(int which) {
  static const Case dome = dome_case();
  static const Case wave = wave_case();
  return which == 0 ? dome : wave;
}

// range(0): 0 = dome, 1 = wave; range(1): rounds (0 = first flattening only);
// range(2): threads.
void BM_Develop(benchmark::State& state) {
  const Case& c = get_case(static_cast<int>(state.range(0)));
  DevelopOptions o;
  o.max_iterations = static_cast<int>(state.range(1));
  o.threads = static_cast<int>(state.range(2));
  // A limit no mesh reaches, so that every round runs.
  o.max_avg_stretch = 1e-6;
  o.max_max_stretch = 1e-6;
  DevelopResult r;
  for (auto _ : state) {
    r = develop(c.mesh, c.topo, c.face_patch, c.anchors, o);
    benchmark::DoNotOptimize(r.V.data());
  }
  state.counters["faces"] = c.mesh.num_faces();
  state.counters["patches"] = static_cast<double>(r.patches.size());
  state.counters["rounds"] = r.iterations;
  state.counters["maxD0_pct"] = r.max_d_initial;
  state.counters["maxD_pct"] = r.max_d;
  state.counters["avgD0_pct"] = r.avg_d_initial;
  state.counters["avgD_pct"] = r.avg_d;
  state.counters["disp_max_pct"] = r.max_displacement;
  state.counters["disp_mean_pct"] = r.mean_displacement;
  state.counters["shell_it"] = r.shell_iterations;
  state.counters["bend_deg"] = r.smoothness.surface.mean_deg;
  state.counters["ref_bend_deg"] = r.smoothness.surface.reference_mean_deg;
  state.counters["creased"] = r.smoothness.surface.creased;
}
BENCHMARK(BM_Develop)
    ->ArgsProduct({{0, 1}, {0, 5}, {1, 2}})
    ->ArgNames({"mesh", "rounds", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// The loop with the default limits (1% / 6%), as the pipeline runs it.
void BM_DevelopDefaultLimits(benchmark::State& state) {
  const Case& c = get_case(static_cast<int>(state.range(0)));
  DevelopOptions o;
  o.threads = 2;
  DevelopResult r;
  for (auto _ : state) {
    r = develop(c.mesh, c.topo, c.face_patch, c.anchors, o);
    benchmark::DoNotOptimize(r.V.data());
  }
  state.counters["rounds"] = r.iterations;
  state.counters["converged"] = r.converged;
  state.counters["maxD0_pct"] = r.max_d_initial;
  state.counters["maxD_pct"] = r.max_d;
  state.counters["avgD_pct"] = r.avg_d;
  state.counters["disp_max_pct"] = r.max_displacement;
  state.counters["smooth"] = r.smoothness.surface.smooth;
  state.counters["creased"] = r.smoothness.surface.creased;
}
BENCHMARK(BM_DevelopDefaultLimits)->Arg(0)->Arg(1)->ArgName("mesh")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
