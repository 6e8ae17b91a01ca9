// Principal curvatures from a weighted least-squares quadric fit in the local
// frame of each vertex (see curvature.hpp).
#include "velum/field/curvature.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/parallel.hpp"

namespace velum {
namespace {

/// Breadth-first ring growth around one vertex: `grow()` appends the next
/// ring to `points`; `mark`/`stamp` avoid clearing a #V array per vertex.
struct RingCollector {
  const Topology& t;
  std::vector<int>& mark;
  std::vector<int> points;  // the centre first, then ring by ring
  std::size_t ring_begin = 0;
  int stamp = -1;

  void start(int v) {
    points.clear();
    points.push_back(v);
    mark[v] = stamp = v;
    ring_begin = 0;
  }
  /// Adds one ring; returns false when nothing new was reached.
  bool grow() {
    const std::size_t end = points.size();
    for (std::size_t i = ring_begin; i < end; ++i)
      for (int w : t.neighbors(points[i]))
        if (mark[w] != stamp) {
          mark[w] = stamp;
          points.push_back(w);
        }
    ring_begin = end;
    return points.size() > end;
  }
};

struct Fit {
  double k1 = 0, k2 = 0;
  Vec2 dir1 = Vec2(1, 0);  // in (e1, e2)
  bool ok = false;         // well conditioned
  double residual = 0;     // weighted RMS height residual, in units of h
};

/// Fits z = a x^2 + b xy + c y^2 + d x + e y to the first `count` points of
/// P (local coordinates, already divided by the length scale h) with weights.
Fit fit_quadric(const std::vector<Vec3>& P, const std::vector<double>& W, int count, double h) {
  Fit fit;
  if (count < 3) return fit;
  const bool tilt = count >= 5;
  Eigen::Matrix<double, 5, 5> N = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  for (int i = 0; i < count; ++i) {
    const double x = P[i].x(), y = P[i].y(), z = P[i].z();
    // The quadratic part is scaled by |d|^2 / rho^2 = 1 + z^2 / rho^2: then
    // 2 z / |d|^2 (the circle through v tangent to the plane) is fitted, which
    // is exact on spheres and removes the leading bias of a plain quadric.
    const double rho2 = x * x + y * y;
    const double s = rho2 > 0 ? 1 + z * z / rho2 : 1.0;
    Eigen::Matrix<double, 5, 1> row;
    row << s * x * x, s * x * y, s * y * y, x, y;
    N.noalias() += W[i] * row * row.transpose();
    rhs += W[i] * z * row;
  }
  if (!tilt) {  // drop the linear terms: unit rows/columns keep the 5 x 5 solve
    N.bottomRows<2>().setZero();
    N.rightCols<2>().setZero();
    N(3, 3) = N(4, 4) = 1;
    rhs.tail<2>().setZero();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> eig(N, Eigen::EigenvaluesOnly);
  const double lmax = eig.eigenvalues()[4], lmin = eig.eigenvalues()[0];
  if (!(lmax > 0)) return fit;
  fit.ok = tilt && lmin > 1e-4 * lmax;
  // Ridge regularisation keeps ill-conditioned fits (one-sided, nearly
  // collinear neighbourhoods) bounded; it is negligible on well-posed ones.
  N.diagonal().array() += 1e-8 * lmax;
  const Eigen::Matrix<double, 5, 1> sol = N.ldlt().solve(rhs);
  double r2 = 0, wsum = 0;
  for (int i = 0; i < count; ++i) {
    const double x = P[i].x(), y = P[i].y(), z = P[i].z();
    const double rho2 = x * x + y * y;
    const double s = rho2 > 0 ? 1 + z * z / rho2 : 1.0;
    const double r = z - (s * (sol[0] * x * x + sol[1] * x * y + sol[2] * y * y) + sol[3] * x + sol[4] * y);
    r2 += W[i] * r * r;
    wsum += W[i];
  }
  fit.residual = wsum > 0 ? std::sqrt(r2 / wsum) : 0.0;
  const double a = sol[0], b = sol[1], c = sol[2];
  const double d = tilt ? sol[3] : 0.0, e = tilt ? sol[4] : 0.0;
  // Monge patch at the origin: fundamental forms of the graph z = f(x, y).
  const double g = std::sqrt(1 + d * d + e * e);
  Eigen::Matrix2d I, II;
  I << 1 + d * d, d * e, d * e, 1 + e * e;
  II << 2 * a / g, b / g, b / g, 2 * c / g;
  // Shape operator I^-1 II, symmetrised with the Cholesky factor of I:
  // S = L^-1 II L^-T has the principal curvatures as eigenvalues, and the
  // principal directions (in x, y) are L^-T times its eigenvectors.
  const Eigen::Matrix2d Linv = I.llt().matrixL().solve(Eigen::Matrix2d::Identity());
  const Eigen::Matrix2d S = Linv * II * Linv.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(S);
  // Coordinates were divided by h: curvature scales by 1/h.
  fit.k2 = es.eigenvalues()[0] / h;
  fit.k1 = es.eigenvalues()[1] / h;
  const Vec2 v = Linv.transpose() * es.eigenvectors().col(1);
  fit.dir1 = v.norm() > 0 ? Vec2(v.normalized()) : Vec2(1, 0);
  return fit;
}

}  // namespace

namespace detail {

void vertex_frames(const TriMesh& m, const Topology& t, Eigen::MatrixX3d& n, Eigen::MatrixX3d& e1,
                   Eigen::MatrixX3d& e2) {
  const int nv = m.num_vertices();
  n = vertex_normals(m);
  e1.resize(nv, 3);
  e2.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    Vec3 nv3 = n.row(v).transpose();
    if (nv3.squaredNorm() < 0.5) {  // isolated or degenerate: any frame
      nv3 = Vec3::UnitZ();
      n.row(v) = nv3.transpose();
    }
    Vec3 a = Vec3::Zero();
    for (int w : t.neighbors(v)) {
      const Vec3 d = m.vertex(w) - m.vertex(v);
      a = d - d.dot(nv3) * nv3;
      if (a.norm() > 1e-12 * std::max(1.0, d.norm())) break;
    }
    if (a.norm() == 0) a = nv3.unitOrthogonal();
    a.normalize();
    e1.row(v) = a.transpose();
    e2.row(v) = nv3.cross(a).transpose();
  }
}

}  // namespace detail

Curvature principal_curvatures(const TriMesh& m, const Topology& t, const CurvatureOptions& options) {
  const int nv = m.num_vertices();
  if (t.num_vertices != nv || t.num_faces != m.num_faces())
    throw InvalidInputError("principal_curvatures: the topology (" + std::to_string(t.num_vertices) +
                            " vertices) does not match the mesh (" + std::to_string(nv) + " vertices)");
  Eigen::MatrixX3d n, e1, e2;
  detail::vertex_frames(m, t, n, e1, e2);
  return detail::curvatures_in_frames(m, t, n, e1, e2, options);
}

namespace detail {

Curvature curvatures_in_frames(const TriMesh& m, const Topology& t, const Eigen::MatrixX3d& n,
                               const Eigen::MatrixX3d& e1, const Eigen::MatrixX3d& e2,
                               const CurvatureOptions& options) {
  const int nv = m.num_vertices();
  if (options.rings < 0 || options.max_rings < 1 || options.min_points < 0)
    throw InvalidInputError("principal_curvatures: rings must be >= 0, max_rings >= 1 and min_points >= 0 (got " +
                            std::to_string(options.rings) + ", " + std::to_string(options.max_rings) + ", " +
                            std::to_string(options.min_points) + ")");

  Curvature c;
  c.k1 = Eigen::VectorXd::Zero(nv);
  c.k2 = Eigen::VectorXd::Zero(nv);
  c.d1 = e1;
  c.d2 = e2;
  c.residual = Eigen::VectorXd::Zero(nv);
  c.rings = Eigen::VectorXi::Zero(nv);
  const int max_rings = options.rings > 0 ? options.rings : std::max(2, options.max_rings);
  const int first_rings = options.rings > 0 ? options.rings : 2;

  auto work = [&](int begin, int end) {
    std::vector<int> mark(nv, -1);
    RingCollector rc{t, mark, {}};
    std::vector<Vec3> P;
    std::vector<double> W;
    for (int v = begin; v < end; ++v) {
      const Vec3 p = m.vertex(v), nn = n.row(v).transpose(), a = e1.row(v).transpose(), b = e2.row(v).transpose();
      rc.start(v);
      if (!rc.grow()) continue;  // isolated vertex
      // The length scale h is the mean 1-ring distance: coordinates are O(1).
      double h = 0;
      for (std::size_t i = 1; i < rc.points.size(); ++i) h += (m.vertex(rc.points[i]) - p).norm();
      h /= static_cast<double>(rc.points.size() - 1);
      if (!(h > 0)) continue;
      P.clear();
      int rings = 1;
      bool more = true;
      while (rings < first_rings && (more = rc.grow())) ++rings;
      Fit fit;
      while (true) {
        for (std::size_t i = P.size() + 1; i < rc.points.size(); ++i) {
          const Vec3 d = (m.vertex(rc.points[i]) - p) / h;
          P.emplace_back(d.dot(a), d.dot(b), d.dot(nn));
        }
        const int count = static_cast<int>(P.size());
        // Gaussian weights with a bandwidth of the neighbourhood's RMS radius.
        double s2 = 0;
        for (int i = 0; i < count; ++i) s2 += P[i].head<2>().squaredNorm();
        s2 = std::max(s2 / count, 1e-12);
        W.resize(count);
        for (int i = 0; i < count; ++i) W[i] = std::exp(-0.5 * P[i].head<2>().squaredNorm() / s2);
        fit = fit_quadric(P, W, count, h);
        if (options.rings > 0 || !more || rings >= max_rings || (fit.ok && count >= options.min_points && fit.residual <= options.noise_tolerance)) break;
        if (!(more = rc.grow())) break;
        ++rings;
      }
      c.residual[v] = fit.residual;
      c.rings[v] = rings;
      c.k1[v] = fit.k1;
      c.k2[v] = fit.k2;
      const Vec3 d1 = (fit.dir1.x() * a + fit.dir1.y() * b).normalized();
      c.d1.row(v) = d1.transpose();
      c.d2.row(v) = nn.cross(d1).transpose();
    }
  };
  // At most 8 threads, each with 2048 vertices or more.
  const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  parallel_for_blocks(nv, std::min(threads, 8), work, 2048);
  return c;
}

}  // namespace detail

}  // namespace velum
