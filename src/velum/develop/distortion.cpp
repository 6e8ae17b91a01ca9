#include "velum/develop/distortion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"

namespace velum {

DistortionResult distortion(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv) {
  if (V.rows() != uv.rows())
    throw InvalidInputError("distortion: V has " + std::to_string(V.rows()) + " rows but uv has " +
                            std::to_string(uv.rows()));
  const int nf = static_cast<int>(F.rows());
  DistortionResult r;
  r.stretch.resize(nf);
  double sum = 0, wsum = 0, asum = 0, mx = 0;
  for (int f = 0; f < nf; ++f) {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || b < 0 || a >= V.rows() || b >= V.rows())
        throw InvalidInputError("distortion: face " + std::to_string(f) + " has a vertex index out of range");
      const double l3 = (V.row(a) - V.row(b)).norm();
      const double l2 = (uv.row(a) - uv.row(b)).norm();
      const double e = l2 > 0 ? std::abs(l3 / l2 - 1.0) : std::numeric_limits<double>::infinity();
      s = std::max(s, e);
    }
    r.stretch(f) = s;
    const Eigen::RowVector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0));
    const Eigen::RowVector3d e2 = V.row(F(f, 2)) - V.row(F(f, 0));
    const double area = 0.5 * e1.cross(e2).norm();
    sum += s;
    wsum += area * s;
    asum += area;
    mx = std::max(mx, s);
  }
  if (nf > 0) {
    r.avg_d = 100.0 * sum / nf;
    r.avg_d_area_weighted = asum > 0 ? 100.0 * wsum / asum : r.avg_d;
    r.max_d = 100.0 * mx;
  }
  return r;
}

bool within_stretch_limit(const DistortionResult& d, double max_avg, double max_max) {
  return d.avg_d <= 100.0 * max_avg && d.max_d <= 100.0 * max_max;
}

}  // namespace velum
