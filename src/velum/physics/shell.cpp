#include "velum/physics/shell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Eigenvalues>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/parallel.hpp"
#include "velum/physics/face_operator.hpp"

namespace velum {

namespace {

using Mat32 = Eigen::Matrix<double, 3, 2>;

void check_faces(const Eigen::MatrixX3i& F, int nv, const char* who) {
  if (F.rows() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv))
    throw InvalidInputError(std::string(who) + ": a face index is out of range for " + std::to_string(nv) +
                            " vertices");
}

// project_gradient through the eigenvectors of G^T G, for a gradient near
// a segment (its smaller singular value below 1e-9 of the larger), where
// the closed form of project_gradient divides by it.
Mat32 project_gradient_eigen(const Mat32& G, MembraneLaw law) {
  // Polar decomposition through the 2x2 Gram matrix: G = U S V^T with
  // S^2, V the eigen-decomposition of G^T G and U = G V S^-1, so that
  // U diag(s) V^T = G V diag(s / sigma) V^T.
  const Eigen::Matrix2d C = G.transpose() * G;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(C);
  const Eigen::Vector2d lambda = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Matrix2d Vm = es.eigenvectors();
  const double s1 = std::sqrt(lambda(1));  // the larger
  const double s0 = std::sqrt(lambda(0));
  if (!(s1 > 1e-12)) {
    // A collapsed triangle: no direction to restore; leave it (no force).
    return G;
  }
  auto target = [&](double sigma) { return law == MembraneLaw::TensionOnly ? std::min(sigma, 1.0) : 1.0; };
  const Eigen::Vector3d u1 = G * Vm.col(1) / s1;
  Eigen::Vector3d u0;
  if (s0 > 1e-9 * s1) {
    u0 = G * Vm.col(0) / s0;
  } else {
    // Collapsed to a segment: any unit vector orthogonal to u1.
    const Eigen::Vector3d a = std::abs(u1.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    u0 = (a - a.dot(u1) * u1).normalized();
  }
  return target(s1) * u1 * Vm.col(1).transpose() + target(s0) * u0 * Vm.col(0).transpose();
}

}  // namespace

Mat32 project_gradient(const Mat32& G, MembraneLaw law) {
  // P = U diag(t(s)) V^T = G V diag(t(s) / s) V^T = G f(C), C = G^T G =
  // V diag(s^2) V^T, f(l) = t(sqrt l) / sqrt l. On the two eigenvalues of the
  // 2x2 C, f(C) = f0 I + beta (C - l0 I) with beta the slope between
  // (l0, f0) and (l1, f1): no eigenvectors, no trigonometry (the
  // eigen-solver took 12% of a design's time).
  const double p = G.col(0).squaredNorm(), q = G.col(1).squaredNorm(), r = G.col(0).dot(G.col(1));
  const double half_gap = 0.5 * (p - q);  // no std::hypot: slow, and these are near 1
  const double l1 = 0.5 * (p + q) + std::sqrt(half_gap * half_gap + r * r);
  const double s1 = std::sqrt(l1);
  if (!(s1 > 1e-12)) return G;  // a collapsed triangle: no direction to restore
  // det C = |g0 x g1|^2, without the cancellation of p q - r^2.
  const double l0 = Eigen::Vector3d(G.col(0)).cross(Eigen::Vector3d(G.col(1))).squaredNorm() / l1;
  const double s0 = std::sqrt(l0);
  if (!(s0 > 1e-9 * s1)) return project_gradient_eigen(G, law);
  const bool tension_only = law == MembraneLaw::TensionOnly;
  if (tension_only && s1 <= 1) return G;  // slack in every direction
  double f0, beta;
  if (!tension_only || s0 >= 1) {
    // f = 1 / sqrt(l) at both: the slope in closed form, without a difference.
    f0 = 1 / s0;
    beta = -1 / (s0 * s1 * (s0 + s1));
  } else {
    f0 = 1;  // the compressed direction keeps its length
    beta = (1 / s1 - 1) / (l1 - l0);
  }
  Eigen::Matrix2d M;
  M << p - l0, r, r, q - l0;
  M *= beta;
  M.diagonal().array() += f0;
  return G * M;
}

Eigen::SparseMatrix<double> cotan_laplacian(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                            Eigen::VectorXd* areas) {
  const int nv = static_cast<int>(V.rows());
  check_faces(F, nv, "cotan_laplacian");
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(12 * F.rows());
  Eigen::VectorXd area = Eigen::VectorXd::Zero(nv);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                  V.row(F(f, 2)).transpose()};
    const double a2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int k = 0; k < 3; ++k) area(F(f, k)) += a2 / 6.0;
    if (!(a2 > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k is opposite the edge (i, j).
      const int i = F(f, (k + 1) % 3), j = F(f, (k + 2) % 3);
      const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
      const double c = 0.5 * std::clamp(u.dot(w) / a2, -1e3, 1e3);
      t.emplace_back(i, j, c);
      t.emplace_back(j, i, c);
      t.emplace_back(i, i, -c);
      t.emplace_back(j, j, -c);
    }
  }
  Eigen::SparseMatrix<double> L(nv, nv);
  L.setFromTriplets(t.begin(), t.end());
  if (areas) {
    const double mean_area = nv > 0 ? std::max(area.mean(), 1e-300) : 1.0;
    *areas = area.cwiseMax(1e-6 * mean_area);
  }
  return L;
}

Eigen::SparseMatrix<double> bending_operator(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  Eigen::VectorXd area;
  const Eigen::SparseMatrix<double> L = cotan_laplacian(V, F, &area);
  const Eigen::SparseMatrix<double> W = L.transpose() * area.cwiseInverse().asDiagonal() * L;
  return W;
}

Eigen::MatrixXd isometric_rest(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  check_faces(F, static_cast<int>(V.rows()), "isometric_rest");
  Eigen::MatrixXd rest = Eigen::MatrixXd::Zero(F.rows(), 6);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0)), e2 = V.row(F(f, 2)) - V.row(F(f, 0));
    const double l1 = e1.norm();
    if (!(l1 > 0)) continue;
    const Eigen::Vector3d x = e1 / l1;
    const double u2 = e2.dot(x);
    const double v2 = (e2 - u2 * x).norm();
    rest.row(f) << 0, 0, l1, 0, u2, v2;
  }
  return rest;
}

ShellResult solve_shell(const ShellModel& m, const Eigen::MatrixX3d& X0, const ShellOptions& opt, SpdSolver* factor) {
  const int nv = static_cast<int>(X0.rows()), nf = static_cast<int>(m.F.rows());
  check_faces(m.F, nv, "solve_shell");
  if (m.rest.rows() != nf || m.rest.cols() != 6)
    throw InvalidInputError("solve_shell: rest has " + std::to_string(m.rest.rows()) + " by " +
                            std::to_string(m.rest.cols()) + " entries for " + std::to_string(nf) +
                            " faces (needs #F by 6)");
  const bool bend = opt.bending_weight > 0 && m.bending.rows() > 0;
  if (bend && (m.bending.rows() != nv || m.bending.cols() != nv || m.bending_reference.rows() != nv))
    throw InvalidInputError("solve_shell: the bending operator or reference does not have " + std::to_string(nv) +
                            " rows");
  const bool tether = m.tether_radius > 0 && m.tether_centres.rows() > 0;
  if (tether && m.tether_centres.rows() != nv)
    throw InvalidInputError("solve_shell: tether_centres has " + std::to_string(m.tether_centres.rows()) +
                            " rows for " + std::to_string(nv) + " vertices");
  if (m.forces.rows() > 0 && m.forces.rows() != nv)
    throw InvalidInputError("solve_shell: forces has " + std::to_string(m.forces.rows()) + " rows for " +
                            std::to_string(nv) + " vertices");
  if (!(opt.stretch_weight > 0) || !(opt.bending_weight >= 0))
    throw InvalidInputError("solve_shell: stretch_weight must be > 0 and bending_weight >= 0");

  // Free vertices get compact indices; fixed ones (and vertices of no face)
  // keep their start positions.
  std::vector<int> slot(nv, -1);
  std::vector<char> used(nv, 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) used[m.F(f, k)] = 1;
  for (int v : m.fixed) {
    if (v < 0 || v >= nv)
      throw InvalidInputError("solve_shell: fixed vertex " + std::to_string(v) + " is out of range");
    used[v] = 0;
  }
  std::vector<int> free_vertices;
  for (int v = 0; v < nv; ++v)
    if (used[v]) {
      slot[v] = static_cast<int>(free_vertices.size());
      free_vertices.push_back(v);
    }
  const int n = static_cast<int>(free_vertices.size());

  ShellResult res;
  res.X = X0;
  std::vector<FaceOperator> ops(nf);
  for (int f = 0; f < nf; ++f) {
    ops[f] = face_operator(m.rest, f);
    ops[f].area *= opt.stretch_weight;
  }

  // Global matrix over the free vertices, and the constant part of the
  // right-hand side (bending reference, loads, coupling to fixed vertices).
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(9 * nf + (bend ? m.bending.nonZeros() : 0) + n);
  Eigen::MatrixX3d rhs0 = Eigen::MatrixX3d::Zero(n, 3);
  auto add = [&](int a, int b, double w) {
    const int i = slot[a];
    if (i < 0) return;
    const int j = slot[b];
    if (j >= 0) trip.emplace_back(i, j, w);
    else rhs0.row(i) -= w * X0.row(b);
  };
  for (int f = 0; f < nf; ++f) {
    if (ops[f].area <= 0) continue;
    const Eigen::Matrix3d K = ops[f].area * ops[f].B * ops[f].B.transpose();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) add(m.F(f, a), m.F(f, b), K(a, b));
  }
  const double wb = opt.bending_weight;
  if (bend) {
    for (int k = 0; k < m.bending.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(m.bending, k); it; ++it)
        add(static_cast<int>(it.row()), static_cast<int>(it.col()), wb * it.value());
    const Eigen::MatrixX3d bref = wb * (m.bending * m.bending_reference);
    for (int i = 0; i < n; ++i) rhs0.row(i) += bref.row(free_vertices[i]);
  }
  if (m.forces.rows() > 0)
    for (int i = 0; i < n; ++i) rhs0.row(i) += m.forces.row(free_vertices[i]);
  // A tiny diagonal keeps a vertex that nothing holds (a component without
  // fixed vertices) from making the system singular; its right-hand side is
  // the current position, so it damps and does not pull.
  double diag_mean = 0;
  for (const auto& t : trip)
    if (t.row() == t.col()) diag_mean += t.value();
  diag_mean = n > 0 ? std::max(diag_mean / n, 1e-300) : 1.0;
  const double eps = 1e-9 * diag_mean;
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, eps);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());

  const double diag = std::max(bbox_diagonal(X0), 1e-300);
  std::vector<Eigen::Matrix3d> pull(nf);  // per face: its corners' share of the right-hand side
  std::vector<double> face_energy(nf, 0.0);
  // Projects every face and returns the energy at X (stretch + bending - loads).
  auto local_step = [&](const Eigen::MatrixX3d& X) {
    parallel_for(nf, opt.threads, [&](int f) {
      if (ops[f].area <= 0) return;
      Mat32 G = Mat32::Zero();
      for (int k = 0; k < 3; ++k) G += X.row(m.F(f, k)).transpose() * ops[f].B.row(k);
      const Mat32 P = project_gradient(G, opt.law);
      face_energy[f] = ops[f].area * (G - P).squaredNorm();
      pull[f] = ops[f].area * ops[f].B * P.transpose();  // rows: corners
    });
    double e = 0;
    for (int f = 0; f < nf; ++f) e += face_energy[f];
    if (bend) {
      const Eigen::MatrixX3d d = X - m.bending_reference;
      e += wb * (d.transpose() * (m.bending * d)).trace();
    }
    if (m.forces.rows() > 0) e -= (m.forces.array() * X.array()).sum();
    return e;
  };
  auto clamp_to_tether = [&](Eigen::MatrixX3d& X) {
    int on = 0;
    if (!tether) return on;
    const double r = m.tether_radius;
    for (int v : free_vertices) {
      const Eigen::RowVector3d d = X.row(v) - m.tether_centres.row(v);
      const double len = d.norm();
      if (len > r) {
        X.row(v) = m.tether_centres.row(v) + (r / len) * d;
        ++on;
      } else if (len > r * (1 - 1e-9)) {
        ++on;
      }
    }
    return on;
  };

  if (n > 0) {
    std::optional<SpdSolver> own;
    SpdSolver& solver = factor ? *factor : own.emplace(opt.backend);
    solver.refactor(A);  // a new solver analyses first
    Eigen::MatrixX3d rhs(n, 3);
    // Chebyshev semi-iterative acceleration (Wang 2015): the new iterate is
    // pushed along (x_{k+1} - x_{k-1}) by omega; restarted (omega = 1)
    // whenever the energy rises, so every accepted state lowers it.
    const double rho = opt.chebyshev_rho;
    double omega = 1.0, last_energy = std::numeric_limits<double>::infinity();
    Eigen::MatrixX3d before = res.X;  // x_{k-1}
    for (int it = 0; it < opt.max_iterations; ++it) {
      const double energy = local_step(res.X);
      if (rho > 0 && energy > last_energy * (1 + 1e-12) && omega > 1) {
        // The extrapolation overshot: step back to x_{k-1} and restart.
        res.X = before;
        omega = 1.0;
        last_energy = local_step(res.X);
      } else {
        last_energy = energy;
      }
      rhs = rhs0;
      for (int i = 0; i < n; ++i) rhs.row(i) += eps * res.X.row(free_vertices[i]);  // the diagonal holds, not pulls
      for (int f = 0; f < nf; ++f) {
        if (ops[f].area <= 0) continue;
        for (int k = 0; k < 3; ++k) {
          const int i = slot[m.F(f, k)];
          if (i >= 0) rhs.row(i) += pull[f].row(k);
        }
      }
      const Eigen::MatrixXd Y = solver.solve(rhs);
      Eigen::MatrixX3d Xn = res.X;
      for (int i = 0; i < n; ++i) Xn.row(free_vertices[i]) = Y.row(i);
      if (rho > 0 && it >= 2) {
        omega = omega == 1.0 ? 2.0 / (2.0 - rho * rho) : 4.0 / (4.0 - rho * rho * omega);
        Xn = (omega * (Xn - before) + before).eval();
      }
      res.tethered = clamp_to_tether(Xn);
      if (!Xn.allFinite()) throw SolverError("solve_shell: the relaxation diverged (non-finite positions)");
      res.last_step = (Xn - res.X).rowwise().norm().maxCoeff() / diag;
      before = std::move(res.X);
      res.X = std::move(Xn);
      res.iterations = it + 1;
      if (res.last_step < opt.tolerance) {
        res.converged = true;
        break;
      }
    }
  } else {
    res.converged = true;
  }
  local_step(res.X);
  for (int f = 0; f < nf; ++f) res.stretch_energy += face_energy[f];
  if (bend) {
    const Eigen::MatrixX3d d = res.X - m.bending_reference;
    res.bending_energy = wb * (d.transpose() * (m.bending * d)).trace();
  }
  return res;
}

}  // namespace velum
