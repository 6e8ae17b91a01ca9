#pragma once
// Internal helpers of the field stage (not part of the public API).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"

namespace velum::detail {

/// Per-vertex tangent frames: n = area-weighted normal, e1 = first usable
/// neighbour edge projected into the tangent plane, e2 = n x e1 (#V by 3 each).
void vertex_frames(const TriMesh& m, const Topology& t, Eigen::MatrixX3d& n, Eigen::MatrixX3d& e1,
                   Eigen::MatrixX3d& e2);

/// principal_curvatures with the frames given (n, e1, e2 as from vertex_frames).
Curvature curvatures_in_frames(const TriMesh& m, const Topology& t, const Eigen::MatrixX3d& n,
                               const Eigen::MatrixX3d& e1, const Eigen::MatrixX3d& e2,
                               const CurvatureOptions& options);

/// Angle wrapped into (-period/2, period/2].
inline double wrap(double a, double period) {
  double r = std::remainder(a, period);
  if (r <= -period / 2) r += period;
  return r;
}

/// Runs fn(begin, end) over [0, n) in contiguous blocks on up to `threads`
/// threads (0 = hardware concurrency, capped at 8). Each index is handled
/// by exactly one call, so the result does not depend on the thread count as
/// long as fn writes only to its own indices.
template <class Fn>
void parallel_for(int n, int threads, Fn&& fn) {
  int nt = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  nt = std::clamp(nt, 1, 8);
  if (n < 2048) nt = 1;
  if (nt == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  const int block = (n + nt - 1) / nt;
  for (int i = 1; i < nt; ++i) {
    const int b = std::min(n, i * block), e = std::min(n, (i + 1) * block);
    if (b < e) pool.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(0, std::min(n, block));
  for (auto& th : pool) th.join();
}

}  // namespace velum::detail
