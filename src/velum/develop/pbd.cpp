#include "velum/develop/pbd.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"

namespace velum {

double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d) {
  const Eigen::Vector3d e = b - a;
  const Eigen::Vector3d n1 = e.cross(c - a);   // normal of (a, b, c)
  const Eigen::Vector3d n2 = (d - a).cross(e); // normal of (b, a, d)
  const double len = e.norm();
  if (len == 0) return 0;
  return std::atan2(n1.cross(n2).dot(e) / len, n1.dot(n2));
}

namespace {

// Angle and gradient together (they share the cross products).
bool angle_and_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& d, double& angle, Eigen::Vector3d g[4]) {
  const Eigen::Vector3d e = b - a;
  const Eigen::Vector3d n1 = e.cross(c - a), n2 = (d - a).cross(e);
  const double le2 = e.squaredNorm(), q1 = n1.squaredNorm(), q2 = n2.squaredNorm();
  if (!(le2 > 0) || !(q1 > 1e-24 * le2 * le2) || !(q2 > 1e-24 * le2 * le2)) {
    for (int k = 0; k < 4; ++k) g[k].setZero();
    angle = 0;
    return false;
  }
  const double le = std::sqrt(le2);
  angle = std::atan2(n1.cross(n2).dot(e) / le, n1.dot(n2));
  // Moving a wing tip along its face normal rotates that face about the hinge
  // by (distance / height); the hinge vertices take the rest so that the
  // gradient is invariant under translations and rotations (barycentric
  // weights of the wing tips' projections onto the hinge).
  g[2] = -le / q1 * n1;
  g[3] = -le / q2 * n2;
  const double ac = (c - a).dot(e) / le2, ad = (d - a).dot(e) / le2;
  g[0] = -(1 - ac) * g[2] - (1 - ad) * g[3];
  g[1] = -ac * g[2] - ad * g[3];
  return true;
}

}  // namespace

bool dihedral_angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                             const Eigen::Vector3d& d, Eigen::Vector3d g[4]) {
  double angle = 0;
  return angle_and_gradient(a, b, c, d, angle, g);
}

namespace {

double per_sweep(double k, int n) {
  if (k <= 0) return 0;
  if (k >= 1) return 1;
  return 1 - std::pow(1 - k, 1.0 / n);
}

double wrap_angle(double x) {
  constexpr double pi = std::numbers::pi;
  while (x > pi) x -= 2 * pi;
  while (x <= -pi) x += 2 * pi;
  return x;
}

}  // namespace

void pbd_project(Eigen::MatrixX3d& X, const std::vector<double>& w, const std::vector<DistanceConstraint>& distance,
                 const std::vector<BendingConstraint>& bending, const Eigen::MatrixX3d* pull_target,
                 const PbdOptions& opt, const Eigen::MatrixX3d* tether_centres) {
  const int nv = static_cast<int>(X.rows());
  if (static_cast<int>(w.size()) != nv)
    throw InvalidInputError("pbd_project: inv_mass has " + std::to_string(w.size()) + " entries for " +
                            std::to_string(nv) + " vertices");
  if (opt.pull_stiffness > 0 && (!pull_target || pull_target->rows() != nv))
    throw InvalidInputError("pbd_project: pull_stiffness > 0 needs a pull target with one row per vertex");
  if (!(opt.tether_radius >= 0)) throw InvalidInputError("pbd_project: tether_radius must be >= 0");
  if (opt.tether_radius > 0 && (!tether_centres || tether_centres->rows() != nv))
    throw InvalidInputError("pbd_project: tether_radius > 0 needs tether centres with one row per vertex");
  const int n = std::max(1, opt.iterations);
  const double kd = per_sweep(opt.distance_stiffness, n);
  const int bend_every = std::max(1, opt.bending_interval);
  const double kb = per_sweep(opt.bending_stiffness, (n + bend_every - 1) / bend_every);
  const double kp = per_sweep(opt.pull_stiffness, n);
  // Work on a packed copy: X is column-major, so its rows are strided.
  std::vector<Eigen::Vector3d> P(nv);
  for (int v = 0; v < nv; ++v) P[v] = X.row(v).transpose();
  std::vector<Eigen::Vector3d> T;
  if (kp > 0) {
    T.resize(nv);
    for (int v = 0; v < nv; ++v) T[v] = pull_target->row(v).transpose();
  }
  const double r = opt.tether_radius;
  std::vector<Eigen::Vector3d> C;
  if (r > 0) {
    C.resize(nv);
    for (int v = 0; v < nv; ++v) C[v] = tether_centres->row(v).transpose();
  }
  Eigen::Vector3d g[4];
  for (int it = 0; it < opt.iterations; ++it) {
    if (kd > 0)
      for (const auto& c : distance) {
        const double wsum = w[c.a] + w[c.b];
        if (wsum <= 0) continue;
        const Eigen::Vector3d p = P[c.a] - P[c.b];
        const double len = p.norm();
        if (len == 0) continue;
        const Eigen::Vector3d corr = (kd * (len - c.rest) / (len * wsum)) * p;
        P[c.a] -= w[c.a] * corr;
        P[c.b] += w[c.b] * corr;
      }
    if (kb > 0 && it % bend_every == 0)
      for (const auto& c : bending) {
        const int id[4] = {c.a, c.b, c.c, c.d};
        double angle = 0;
        if (!angle_and_gradient(P[c.a], P[c.b], P[c.c], P[c.d], angle, g)) continue;
        const double C = wrap_angle(angle - c.rest_angle);
        double denom = 0;
        for (int k = 0; k < 4; ++k) denom += w[id[k]] * g[k].squaredNorm();
        if (denom <= 0) continue;
        const double s = kb * C / denom;
        for (int k = 0; k < 4; ++k) P[id[k]] -= (s * w[id[k]]) * g[k];
      }
    if (kp > 0)
      for (int v = 0; v < nv; ++v)
        if (w[v] > 0) P[v] += kp * (T[v] - P[v]);
    if (r > 0)
      for (int v = 0; v < nv; ++v) {
        if (w[v] <= 0) continue;
        const Eigen::Vector3d d = P[v] - C[v];
        const double len = d.norm();
        if (len > r) P[v] = C[v] + (r / len) * d;
      }
  }
  for (int v = 0; v < nv; ++v) X.row(v) = P[v].transpose();
}

}  // namespace velum
