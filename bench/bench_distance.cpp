// AABB distance queries and isotropic remeshing (mesh/distance.hpp,
// mesh/remesh.hpp) on ~20k-face meshes.
//   bench_distance --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/remesh.hpp"
#include "velum/mesh/surface.hpp"

namespace {

using namespace velum;

const TriMesh& sphere() {
  static const TriMesh m = make_sphere(5);  // 20480 faces
  return m;
}

const TriMesh& camelhead() {
  static const TriMesh m = load_surface(std::string(VELUM_DATA_DIR) + "/camelhead.off").mesh;  // 22704 faces
  return m;
}

Eigen::MatrixX3d query_points(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i) P.row(i) << u(rng), u(rng), u(rng);
  return P;
}

void BM_BuildTree(benchmark::State& state) {
  const TriMesh& m = sphere();
  for (auto _ : state) {
    DistanceQuery q(m);
    benchmark::DoNotOptimize(q.num_faces());
  }
  state.counters["faces"] = m.num_faces();
}
BENCHMARK(BM_BuildTree)->Unit(benchmark::kMillisecond);

// 100k closest-point queries in the bounding cube; arg = threads.
void BM_Queries100k(benchmark::State& state) {
  const DistanceQuery q(sphere());
  const Eigen::MatrixX3d P = query_points(100000);
  for (auto _ : state) {
    Eigen::VectorXd d = q.distances(P, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["queries/s"] = benchmark::Counter(100000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Queries100k)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Queries close to the surface (the common case: samples of a nearby mesh).
void BM_NearSurfaceQueries100k(benchmark::State& state) {
  const DistanceQuery q(sphere());
  Eigen::MatrixX3d P = query_points(100000);
  P = P.rowwise().normalized() * 1.01;
  for (auto _ : state) {
    Eigen::VectorXd d = q.distances(P, 1);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["queries/s"] = benchmark::Counter(100000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_NearSurfaceQueries100k)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SegmentTests100k(benchmark::State& state) {
  const DistanceQuery q(sphere());
  const Eigen::MatrixX3d P = query_points(100001);
  for (auto _ : state) {
    int hits = 0;
    for (int i = 0; i < 100000; ++i) hits += q.segment_intersects(P.row(i).transpose(), P.row(i + 1).transpose());
    benchmark::DoNotOptimize(hits);
  }
}
BENCHMARK(BM_SegmentTests100k)->Unit(benchmark::kMillisecond);

void BM_TwoSidedDistance(benchmark::State& state) {
  const TriMesh& a = sphere();
  const TriMesh b = map_vertices(a, [](const Vec3& p) { return Vec3(1.01 * p); });
  for (auto _ : state) {
    HausdorffResult h = two_sided_distance(a, b);
    benchmark::DoNotOptimize(h.hausdorff);
  }
}
BENCHMARK(BM_TwoSidedDistance)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RemeshCamelhead(benchmark::State& state) {
  const TriMesh& m = camelhead();
  RemeshOptions o;
  o.target_edge_length = 0.01 * bbox_diagonal(m.V);
  int faces = 0;
  for (auto _ : state) {
    RemeshResult r = remesh_isotropic(m, o);
    faces = r.faces_after;
  }
  state.counters["faces_in"] = m.num_faces();
  state.counters["faces_out"] = faces;
}
BENCHMARK(BM_RemeshCamelhead)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
