#include "velum/physics/equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/parallel.hpp"
#include "velum/core/timing.hpp"
#include "velum/physics/face_operator.hpp"

namespace velum {

namespace {

using Mat32 = Eigen::Matrix<double, 3, 2>;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// A face's fabric: isotropic (E t, nu: the closed form below), or
// orthotropic with its plane-stress stiffness C in the face's rest frame.
struct Material {
  double Et = 0, nu = 0;
  bool isotropic = true;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();  ///< Voigt (E11, E22, 2 E12) -> (S11, S22, S12)
};

/// The relaxed plane-stress energy of one face: value, second Piola-Kirchhoff
/// stress S (Voigt S11 S22 S12, paired with e = E11 E22 2E12), tangent D.
struct Relaxed {
  double W = 0;
  Eigen::Vector3d S = Eigen::Vector3d::Zero();
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  FabricState state = FabricState::Slack;
  Eigen::Vector2d e = Eigen::Vector2d::Zero();  ///< principal Green strains e1 >= e2
};

// The strain of direction (cos a, sin a), t t^T in Voigt form (t1^2, t2^2,
// 2 t1 t2), and its first and second derivatives in a.
Eigen::Vector3d direction_strain(double a, int derivative) {
  const double c = std::cos(2 * a), s = std::sin(2 * a);
  if (derivative == 1) return {-s, s, 2 * c};
  if (derivative == 2) return {-2 * c, 2 * c, -4 * s};
  return {0.5 * (1 + c), 0.5 * (1 - c), s};
}

// Tension-field relaxation of an orthotropic fabric. A wrinkle along t takes
// up the compression across the folds: the elastic strain is e + b T (T the
// strain of direction t, b >= 0), and with b at its best
//   W*(e) = W(e) - max over t with s_t < 0 of phi(t) = s_t^2 / (2 q_t)
// (s_t = T.C e the stress along t, q_t = T.C T). The stress C (e + b T) is
// uniaxial across t; when it is compressive too, the face is slack. For an
// isotropic C this is the closed form of relaxed_energy (a test checks it).
Relaxed relaxed_orthotropic(const Eigen::Vector3d& e, const Eigen::Matrix3d& C, Relaxed r, bool tangent) {
  const Eigen::Vector3d S = C * e;
  const double W = 0.5 * e.dot(S);
  auto taut = [&] {
    r.state = FabricState::Taut;
    r.S = S;
    r.W = W;
    if (tangent) r.D = C;
    return r;
  };
  if (0.5 * (S(0) + S(1)) >= std::hypot(0.5 * (S(0) - S(1)), S(2))) return taut();  // both principal stresses >= 0
  // phi(a) and its derivatives in the wrinkle angle a.
  struct Phi {
    double value = 0, d1 = 0, d2 = 0, s = 0, q = 0;
  };
  auto phi = [&](double a) {
    const Eigen::Vector3d T = direction_strain(a, 0), T1 = direction_strain(a, 1), T2 = direction_strain(a, 2);
    Phi p;
    p.s = T.dot(S);
    p.q = T.dot(C * T);
    const double s1 = T1.dot(S), s2 = T2.dot(S), q1 = 2 * T.dot(C * T1), q2 = 2 * (T1.dot(C * T1) + T.dot(C * T2));
    p.value = 0.5 * p.s * p.s / p.q;
    p.d1 = p.s * s1 / p.q - 0.5 * p.s * p.s * q1 / (p.q * p.q);
    p.d2 = (s1 * s1 + p.s * s2) / p.q - 2 * p.s * s1 * q1 / (p.q * p.q) - 0.5 * p.s * p.s * q2 / (p.q * p.q) +
           p.s * p.s * q1 * q1 / (p.q * p.q * p.q);
    return p;
  };
  // phi's max with s_t < 0 is the min of g = s_t / sqrt(q_t) (smooth, no
  // constraint). Newton on g' from the direction of the smaller principal
  // stress (the answer when C is isotropic); when a step is not a clear
  // descent, sampling and golden section around the best sample.
  auto g = [&](double x) {
    const Eigen::Vector3d T = direction_strain(x, 0);
    return T.dot(S) / std::sqrt(T.dot(C * T));
  };
  double a = 0.5 * std::atan2(2 * S(2), S(0) - S(1)) + 0.5 * kPi;
  bool found = false;
  for (int it = 0; it < 12 && !found; ++it) {
    const Eigen::Vector3d T = direction_strain(a, 0), T1 = direction_strain(a, 1), T2 = direction_strain(a, 2);
    const double s0 = T.dot(S), s1 = T1.dot(S), s2 = T2.dot(S), q = T.dot(C * T), q1 = 2 * T.dot(C * T1),
                 q2 = 2 * (T1.dot(C * T1) + T.dot(C * T2)), rq = std::sqrt(q);
    const double g1 = s1 / rq - 0.5 * s0 * q1 / (q * rq);
    const double g2 = s2 / rq - s1 * q1 / (q * rq) - 0.5 * s0 * q2 / (q * rq) + 0.75 * s0 * q1 * q1 / (q * q * rq);
    if (!(g2 > 0) || std::abs(g1 / g2) > kPi / 8) break;
    a -= g1 / g2;
    found = std::abs(g1 / g2) < 1e-13;
  }
  if (!found) {
    constexpr int kSamples = 36;
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kSamples; ++k) {
      const double ak = kPi * k / kSamples, gk = g(ak);
      if (gk < best) {
        best = gk;
        a = ak;
      }
    }
    const double ratio = 0.5 * (std::sqrt(5.0) - 1);
    double lo = a - kPi / kSamples, hi = a + kPi / kSamples;
    double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo), g1 = g(x1), g2 = g(x2);
    for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
      if (g1 < g2) {
        hi = x2, x2 = x1, g2 = g1, x1 = hi - ratio * (hi - lo), g1 = g(x1);
      } else {
        lo = x1, x1 = x2, g1 = g2, x2 = lo + ratio * (hi - lo), g2 = g(x2);
      }
    }
    a = 0.5 * (lo + hi);
  }
  if (const Phi p0 = phi(a); p0.d2 < 0 && std::abs(p0.d1 / p0.d2) < 1e-6) a -= p0.d1 / p0.d2;
  const Phi p = phi(a);
  if (!(p.s < 0)) return taut();  // no compression after all (round-off at the boundary)
  const Eigen::Vector3d T = direction_strain(a, 0), CT = C * T;
  const Eigen::Vector3d Se = S - (p.s / p.q) * CT;  // C (e + b T), b = -s / q
  const Eigen::Vector3d N = direction_strain(a + 0.5 * kPi, 0);
  if (!(N.dot(Se) > 0)) return r;  // compressive across the folds too: slack
  r.state = FabricState::Wrinkled;
  r.S = Se;
  r.W = W - p.value;
  if (tangent) {
    // d2W*/de2 = C - phi_ee - phi_ea phi_ae / phi_aa (phi_aa < 0 at the max).
    const Eigen::Vector3d T1 = direction_strain(a, 1), CT1 = C * T1;
    const double s1 = T1.dot(S), q1 = 2 * T.dot(CT1);
    const Eigen::Vector3d v = (s1 * CT + p.s * CT1) / p.q - p.s * q1 / (p.q * p.q) * CT;
    Eigen::Matrix3d D = C - CT * CT.transpose() / p.q;
    if (p.d2 < 0) D += v * v.transpose() / p.d2;
    // Positive semi-definite, as the relaxed energy is convex (round-off aside).
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (D + D.transpose()));
    r.D = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  }
  return r;
}

Relaxed relaxed_energy(double E11, double E22, double E12, const Material& m, bool tangent) {
  Relaxed r;
  Eigen::Matrix2d E;
  E << E11, E12, E12, E22;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(E);
  const double e1 = es.eigenvalues()(1), e2 = es.eigenvalues()(0);
  r.e = {e1, e2};
  if (!(e1 > 0)) return r;  // slack
  if (!m.isotropic) return relaxed_orthotropic(Eigen::Vector3d(E11, E22, 2 * E12), m.C, r, tangent);
  const double nu = m.nu;
  if (e2 >= -nu * e1) {
    r.state = FabricState::Taut;
    const double c = m.Et / (1 - nu * nu);
    r.S = {c * (E11 + nu * E22), c * (E22 + nu * E11), c * (1 - nu) * E12};
    r.W = 0.5 * (r.S(0) * E11 + r.S(1) * E22 + 2 * r.S(2) * E12);
    if (tangent) r.D << c, c * nu, 0, c * nu, c, 0, 0, 0, c * (1 - nu) / 2;
    return r;
  }
  r.state = FabricState::Wrinkled;
  const Eigen::Vector2d n1 = es.eigenvectors().col(1), n2 = es.eigenvectors().col(0);
  const Eigen::Vector3d mv(n1.x() * n1.x(), n1.y() * n1.y(), n1.x() * n1.y());
  r.S = m.Et * e1 * mv;
  r.W = 0.5 * m.Et * e1 * e1;
  if (tangent) {
    // Uniaxial stiffness along n1 plus the rotation of n1 with the strain
    // (dn1 = n2 (n2^T dE n1) / (e1 - e2)); both positive semi-definite.
    const Eigen::Vector3d q(n1.x() * n2.x(), n1.y() * n2.y(), 0.5 * (n1.x() * n2.y() + n1.y() * n2.x()));
    r.D = m.Et * mv * mv.transpose() + 2 * m.Et * e1 / (e1 - e2) * q * q.transpose();
  }
  return r;
}

struct FaceEval {
  double energy = 0;
  Vec9 grad = Vec9::Zero();
  Mat9 hess = Mat9::Zero();
};

Mat32 gradient_of(const FaceOperator& op, const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F, int f) {
  Mat32 G = Mat32::Zero();
  for (int k = 0; k < 3; ++k) G += X.row(F(f, k)).transpose() * op.B.row(k);
  return G;
}

FaceEval eval_face(const FaceOperator& op, const Mat32& G, const Material& m, bool hess) {
  FaceEval out;
  if (op.area <= 0) return out;
  const Eigen::Vector3d f1 = G.col(0), f2 = G.col(1);
  const Relaxed r = relaxed_energy(0.5 * (f1.squaredNorm() - 1), 0.5 * (f2.squaredNorm() - 1), 0.5 * f1.dot(f2), m, hess);
  out.energy = op.area * r.W;
  if (r.state == FabricState::Slack) return out;
  // de = Gm dvec(G): rows (f1.df1, f2.df2, f2.df1 + f1.df2), vec(G) = (col 0, col 1).
  Eigen::Matrix<double, 3, 6> Gm = Eigen::Matrix<double, 3, 6>::Zero();
  Gm.block<1, 3>(0, 0) = f1.transpose();
  Gm.block<1, 3>(1, 3) = f2.transpose();
  Gm.block<1, 3>(2, 0) = f2.transpose();
  Gm.block<1, 3>(2, 3) = f1.transpose();
  const Eigen::Matrix<double, 6, 1> gF = Gm.transpose() * r.S;
  for (int k = 0; k < 3; ++k)
    out.grad.segment<3>(3 * k) = op.area * (op.B(k, 0) * gF.head<3>() + op.B(k, 1) * gF.tail<3>());
  if (!hess) return out;
  Mat6 HF = Gm.transpose() * r.D * Gm;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  HF.block<3, 3>(0, 0) += r.S(0) * I;
  HF.block<3, 3>(3, 3) += r.S(1) * I;
  HF.block<3, 3>(0, 3) += r.S(2) * I;
  HF.block<3, 3>(3, 0) += r.S(2) * I;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      Eigen::Matrix3d blk = Eigen::Matrix3d::Zero();
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) blk += op.B(k, j) * op.B(l, i) * HF.block<3, 3>(3 * j, 3 * i);
      out.hess.block<3, 3>(3 * k, 3 * l) = op.area * blk;
    }
  return out;
}

/// Pressure p_t along each face's area normal, a third on each corner.
Eigen::MatrixX3d pressure_forces(const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F, const Eigen::VectorXd& p) {
  Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(X.rows(), 3);
  if (p.size() == 0) return out;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
    const Eigen::RowVector3d n = (0.5 * p(f) / 3.0) * (b - a).cross(c - a).transpose();
    for (int k = 0; k < 3; ++k) out.row(F(f, k)) += n;
  }
  return out;
}

/// Solves (H + B) p = rhs by conjugate gradients preconditioned with the
/// factored H (lower triangle stored; B the part of the Hessian H leaves out,
/// applied by rest_times). Stops at a relative residual of 1e-4 or 25
/// iterations: an inexact Newton step, still a descent direction. Without a
/// B (rest_times gives 0) this is one solve.
template <class RestTimes>
Eigen::VectorXd newton_direction(const Eigen::SparseMatrix<double>& H, const SpdSolver& M, const Eigen::VectorXd& rhs,
                                 const RestTimes& rest_times) {
  Eigen::VectorXd x = M.solve(rhs);
  auto apply = [&](const Eigen::VectorXd& v) {
    return Eigen::VectorXd(H.selfadjointView<Eigen::Lower>() * v + rest_times(v));
  };
  Eigen::VectorXd r = rhs - apply(x);
  const double bnorm = rhs.norm();
  if (!(bnorm > 0) || r.norm() <= 1e-4 * bnorm) return x;
  Eigen::VectorXd z = M.solve(r), d = z;
  double rz = r.dot(z);
  for (int it = 0; it < 25 && r.norm() > 1e-4 * bnorm; ++it) {
    const Eigen::VectorXd Ad = apply(d);
    const double dAd = d.dot(Ad);
    if (!(dAd > 0)) break;
    const double a = rz / dAd;
    x += a * d;
    r -= a * Ad;
    z = M.solve(r);
    const double rz_new = r.dot(z);
    d = z + (rz_new / rz) * d;
    rz = rz_new;
  }
  return x;
}

class Problem {
public:
  Problem(const FabricModel& m, const Eigen::MatrixX3d& X0, int threads)
      : m_(m), nv_(static_cast<int>(X0.rows())), threads_(threads) {
    mats_.assign(1, Material{m.stiffness, m.poisson});
    if (m.stiffness_weft > 0 && m.shear_stiffness > 0) {  // orthotropic: C per face, along its warp
      mats_.assign(m.F.rows(), Material{m.stiffness, m.poisson, false});
      for (int f = 0; f < m.F.rows(); ++f)
        mats_[f].C = orthotropic_stiffness(m.stiffness, m.stiffness_weft, m.poisson, m.shear_stiffness,
                                           m.warp_angle.size() > 0 ? m.warp_angle(f) : 0.0);
    }
    ops_.resize(m.F.rows());
    for (int f = 0; f < m.F.rows(); ++f) ops_[f] = face_operator(m.rest, f);
    free_.assign(nv_, 0);
    std::vector<char> fixed(nv_, 0);
    for (int v : m.fixed) fixed[v] = 1;
    nfree_ = 0;
    for (int v = 0; v < nv_; ++v) free_[v] = fixed[v] ? -1 : nfree_++;
    evals_.resize(m.F.rows());
  }

  int num_free() const { return nfree_; }
  int free_index(int v) const { return free_[v]; }

  /// Internal energy (membrane + cables + bending) minus f . X.
  double energy(const Eigen::MatrixX3d& X, const Eigen::MatrixX3d& f) {
    evaluate(X, false);
    double e = 0;
    for (const FaceEval& fe : evals_) e += fe.energy;
    for (const AxialElement& c : m_.cables) {
      const double l = (X.row(c.b) - X.row(c.a)).norm();
      if (l > c.rest_length) e += 0.5 * c.stiffness / c.rest_length * (l - c.rest_length) * (l - c.rest_length);
    }
    if (m_.bending_stiffness > 0) {
      const Eigen::MatrixX3d d = X - m_.bending_reference;
      e += 0.5 * m_.bending_stiffness * (d.transpose() * (m_.bending * d)).trace();
    }
    if (f.size() > 0) e -= (f.array() * X.array()).sum();
    return e;
  }

  /// Gradient of the internal energy at every vertex (#V by 3) and, when H
  /// is given, its Hessian over the free vertices' coordinates (lower
  /// triangle, one fixed sparsity pattern for every call). The bending term
  /// enters the Hessian by its diagonal only: it is tiny, and its full
  /// operator (two rings of neighbours) would double the factorization's
  /// fill; the line search keeps the steps descending.
  Eigen::MatrixX3d gradient(const Eigen::MatrixX3d& X, Eigen::SparseMatrix<double>* H) {
    evaluate(X, H != nullptr);
    Eigen::MatrixX3d g = Eigen::MatrixX3d::Zero(nv_, 3);
    for (int f = 0; f < m_.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) g.row(m_.F(f, k)) += evals_[f].grad.segment<3>(3 * k).transpose();
    std::vector<Eigen::Matrix3d> cable_K(m_.cables.size(), Eigen::Matrix3d::Zero());
    for (size_t e = 0; e < m_.cables.size(); ++e) {
      const AxialElement& c = m_.cables[e];
      const Eigen::Vector3d d = X.row(c.b) - X.row(c.a);
      const double l = d.norm();
      if (!(l > c.rest_length)) continue;
      const Eigen::Vector3d u = d / l;
      const double T = c.stiffness * (l - c.rest_length) / c.rest_length;
      g.row(c.b) += T * u.transpose();
      g.row(c.a) -= T * u.transpose();
      cable_K[e] = c.stiffness / c.rest_length * u * u.transpose() + T / l * (Eigen::Matrix3d::Identity() - u * u.transpose());
    }
    if (m_.bending_stiffness > 0) g += m_.bending_stiffness * (m_.bending * (X - m_.bending_reference));
    if (!H) return g;
    if (slots_.empty()) build_pattern();
    if (H->nonZeros() != pattern_.nonZeros() || H->rows() != pattern_.rows()) *H = pattern_;
    double* val = H->valuePtr();
    std::fill(val, val + H->nonZeros(), 0.0);
    size_t s = 0;
    auto add_block = [&](const Eigen::Matrix3d& K, bool diagonal_block) {
      for (int c = 0; c < 3; ++c)
        for (int r = diagonal_block ? c : 0; r < 3; ++r, ++s)
          if (slots_[s] >= 0) val[slots_[s]] += K(r, c);
    };
    for (int f = 0; f < m_.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) add_block(evals_[f].hess.block<3, 3>(3 * k, 3 * l), k == l);
    for (size_t e = 0; e < m_.cables.size(); ++e) {
      add_block(cable_K[e], true);
      add_block(cable_K[e], true);
      add_block(-cable_K[e], false);
      add_block(-cable_K[e], false);
    }
    for (int v = 0; v < nv_; ++v)
      if (free_[v] >= 0) add_block(bending_diag_(v) * Eigen::Matrix3d::Identity(), true);
    return g;
  }

  /// The part of the Hessian gradient() leaves out, times p (free
  /// coordinates): the bending operator off its diagonal.
  Eigen::VectorXd bending_rest_times(const Eigen::VectorXd& p) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(p.size());
    if (!(m_.bending_stiffness > 0)) return out;
    Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(nv_, 3);
    for (int v = 0; v < nv_; ++v)
      if (free_[v] >= 0) P.row(v) = p.segment<3>(3 * free_[v]).transpose();
    const Eigen::MatrixX3d Q = m_.bending_stiffness * (m_.bending * P);
    for (int v = 0; v < nv_; ++v)
      if (free_[v] >= 0) out.segment<3>(3 * free_[v]) = (Q.row(v) - bending_diag_(v) * P.row(v)).transpose();
    return out;
  }

  /// Per-face principal stresses, strains, state and deformed area at X.
  void measure(const Eigen::MatrixX3d& X, FabricResult& r) const {
    const int nf = static_cast<int>(m_.F.rows());
    r.stress.setZero(nf, 2);
    r.strain.setZero(nf, 2);
    r.area.setZero(nf);
    r.state.assign(nf, FabricState::Slack);
    r.cauchy.assign(nf, Eigen::Matrix3d::Zero());
    for (int f = 0; f < nf; ++f) {
      if (ops_[f].area <= 0) continue;
      const Mat32 G = gradient_of(ops_[f], X, m_.F, f);
      const Eigen::Matrix2d C = G.transpose() * G;
      const Relaxed rx = relaxed_energy(0.5 * (C(0, 0) - 1), 0.5 * (C(1, 1) - 1), 0.5 * C(0, 1), material(f), false);
      const double J = G.col(0).cross(G.col(1)).norm();
      r.area(f) = ops_[f].area * J;
      r.state[f] = rx.state;
      r.strain(f, 0) = std::sqrt(std::max(0.0, 1 + 2 * rx.e(0))) - 1;
      r.strain(f, 1) = std::sqrt(std::max(0.0, 1 + 2 * rx.e(1))) - 1;
      if (rx.state == FabricState::Slack || !(J > 0)) continue;
      // Cauchy stress sigma = G S G^T / J: its nonzero principal values are
      // the eigenvalues of S C / J (real: S C is similar to C^1/2 S C^1/2).
      Eigen::Matrix2d S;
      S << rx.S(0), rx.S(2), rx.S(2), rx.S(1);
      const Eigen::Matrix2d M = S * C / J;
      const double tr = M.trace(), det = M.determinant();
      const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
      r.stress(f, 0) = 0.5 * tr + disc;
      r.stress(f, 1) = std::max(0.0, 0.5 * tr - disc);
      r.cauchy[f] = G * S * G.transpose() / J;
    }
  }

private:
  /// The Hessian's pattern (lower triangle) and, in the order gradient()
  /// adds them, the value slot of every block entry (-1: a fixed vertex or
  /// the upper triangle).
  void build_pattern() {
    std::vector<Eigen::Triplet<double>> trip;
    std::vector<std::pair<int, int>> entries;  // (row, col) in adding order, -1 when dropped
    auto add_block = [&](int va, int vb, bool diagonal_block) {
      const int ia = free_[va], ib = free_[vb];
      for (int c = 0; c < 3; ++c)
        for (int r = diagonal_block ? c : 0; r < 3; ++r) {
          const int row = 3 * ia + r, col = 3 * ib + c;
          if (ia < 0 || ib < 0 || row < col) {
            entries.emplace_back(-1, -1);
          } else {
            entries.emplace_back(row, col);
            trip.emplace_back(row, col, 0.0);
          }
        }
    };
    for (int f = 0; f < m_.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) add_block(m_.F(f, k), m_.F(f, l), k == l);
    for (const AxialElement& c : m_.cables) {
      add_block(c.a, c.a, true);
      add_block(c.b, c.b, true);
      add_block(c.b, c.a, false);
      add_block(c.a, c.b, false);
    }
    for (int v = 0; v < nv_; ++v)
      if (free_[v] >= 0) add_block(v, v, true);
    pattern_.resize(3 * nfree_, 3 * nfree_);
    pattern_.setFromTriplets(trip.begin(), trip.end());
    pattern_.makeCompressed();
    const auto* outer = pattern_.outerIndexPtr();
    const auto* inner = pattern_.innerIndexPtr();
    slots_.resize(entries.size());
    for (size_t e = 0; e < entries.size(); ++e) {
      const auto [row, col] = entries[e];
      if (row < 0) {
        slots_[e] = -1;
        continue;
      }
      const auto* lo = inner + outer[col];
      const auto* hi = inner + outer[col + 1];
      slots_[e] = static_cast<int>(std::lower_bound(lo, hi, row) - inner);
    }
    bending_diag_ = m_.bending_stiffness > 0 ? Eigen::VectorXd(m_.bending_stiffness * m_.bending.diagonal())
                                             : Eigen::VectorXd::Zero(nv_);
  }

  void evaluate(const Eigen::MatrixX3d& X, bool hess) {
    parallel_for(static_cast<int>(m_.F.rows()), threads_,
                 [&](int f) { evals_[f] = eval_face(ops_[f], gradient_of(ops_[f], X, m_.F, f), material(f), hess); });
  }

  const FabricModel& m_;
  int nv_ = 0, nfree_ = 0;
  int threads_ = 0;
  const Material& material(int f) const { return mats_.size() == 1 ? mats_[0] : mats_[f]; }

  std::vector<Material> mats_;  // one (isotropic) or one per face (orthotropic)
  std::vector<FaceOperator> ops_;
  std::vector<int> free_;
  std::vector<FaceEval> evals_;
  Eigen::SparseMatrix<double> pattern_;
  std::vector<int> slots_;
  Eigen::VectorXd bending_diag_;
};

void check_model(const FabricModel& m, const Eigen::MatrixX3d& X0) {
  const auto bad = [](const std::string& what) { throw InvalidInputError("solve_fabric: " + what); };
  const int nv = static_cast<int>(X0.rows());
  if (m.F.rows() > 0 && (m.F.minCoeff() < 0 || m.F.maxCoeff() >= nv)) bad("a face index is out of range");
  if (m.rest.rows() != m.F.rows() || m.rest.cols() != 6) bad("rest must be #F by 6");
  if (!(m.stiffness > 0) || !std::isfinite(m.stiffness)) bad("the membrane stiffness E t must be > 0");
  if (!(m.poisson >= 0 && m.poisson < 0.5)) bad("the Poisson ratio must be in [0, 0.5)");
  if (!(m.stiffness_weft >= 0) || !(m.shear_stiffness >= 0) || !std::isfinite(m.stiffness_weft + m.shear_stiffness) ||
      (m.stiffness_weft > 0) != (m.shear_stiffness > 0))
    bad("an orthotropic fabric needs both the weft stiffness and the shear stiffness > 0");
  if (m.stiffness_weft > 0 && !(m.poisson * m.poisson * m.stiffness_weft < m.stiffness))
    bad("the orthotropic Poisson ratio must satisfy nu12^2 E2 < E1");
  if (m.warp_angle.size() > 0 && (m.warp_angle.size() != m.F.rows() || !m.warp_angle.allFinite()))
    bad("warp_angle must have #F finite entries");
  for (int v : m.fixed)
    if (v < 0 || v >= nv) bad("fixed vertex " + std::to_string(v) + " is out of range");
  for (const AxialElement& c : m.cables) {
    if (c.a < 0 || c.a >= nv || c.b < 0 || c.b >= nv || c.a == c.b) bad("a cable element has bad vertex ids");
    if (!(c.rest_length > 0) || !(c.stiffness > 0)) bad("a cable element needs rest length > 0 and EA > 0");
  }
  if (m.bending_stiffness < 0) bad("the bending stiffness must be >= 0");
  if (m.bending_stiffness > 0 && (m.bending.rows() != nv || m.bending.cols() != nv || m.bending_reference.rows() != nv))
    bad("the bending operator and reference must have #V rows");
  if (m.forces.size() > 0 && m.forces.rows() != nv) bad("forces must be #V by 3");
  if (m.pressure.size() > 0 && m.pressure.size() != m.F.rows()) bad("pressure must have #F entries");
  if (!X0.allFinite()) bad("the start positions are not finite");
}

}  // namespace

Eigen::Matrix3d orthotropic_stiffness(double warp, double weft, double nu12, double shear, double angle) {
  // Q in the warp/weft frame, turned into the rest frame: C = Te^T Q Te
  // (Te: rest-frame strain -> warp/weft strain, Voigt with 2 E12).
  const double k = 1 / (1 - nu12 * nu12 * weft / warp);
  Eigen::Matrix3d Q;
  Q << k * warp, k * nu12 * weft, 0, k * nu12 * weft, k * weft, 0, 0, 0, shear;
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d Te;
  Te << c * c, s * s, c * s, s * s, c * c, -c * s, -2 * c * s, 2 * c * s, c * c - s * s;
  return Te.transpose() * Q * Te;
}

FabricPoint relaxed_fabric(const Eigen::Vector3d& E, double stiffness, double poisson) {
  const Relaxed r = relaxed_energy(E(0), E(1), E(2), Material{stiffness, poisson}, true);
  return {r.W, r.S, r.D, r.state};
}

FabricPoint relaxed_fabric(const Eigen::Vector3d& E, const Eigen::Matrix3d& C) {
  const Relaxed r = relaxed_energy(E(0), E(1), E(2), Material{0, 0, false, C}, true);
  return {r.W, r.S, r.D, r.state};
}

const char* fabric_state_name(FabricState s) {
  switch (s) {
    case FabricState::Taut: return "taut";
    case FabricState::Wrinkled: return "wrinkled";
    case FabricState::Slack: return "slack";
  }
  return "?";
}

FabricResult solve_fabric(const FabricModel& m, const Eigen::MatrixX3d& X0, const FabricOptions& o) {
  check_model(m, X0);
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return seconds_since(t0); };
  Problem prob(m, X0, o.threads);
  const int nv = static_cast<int>(X0.rows());
  FabricResult r;
  r.X = X0;

  double mean_edge = 0;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) mean_edge += (X0.row(m.F(f, k)) - X0.row(m.F(f, (k + 1) % 3))).norm();
  mean_edge /= std::max<Eigen::Index>(1, 3 * m.F.rows());
  const Eigen::MatrixX3d constant = m.forces.size() > 0 ? m.forces : Eigen::MatrixX3d::Zero(nv, 3);
  auto loads = [&](const Eigen::MatrixX3d& X) { return Eigen::MatrixX3d(constant + pressure_forces(X, m.F, m.pressure)); };
  Eigen::MatrixX3d f = loads(r.X);
  r.force_scale = std::max(nv > 0 ? f.rowwise().norm().maxCoeff() : 0.0, m.stiffness * mean_edge * 1e-3);
  const double tol = o.tolerance * r.force_scale;

  auto free_residual = [&](const Eigen::MatrixX3d& g) {
    double res = 0;
    for (int v = 0; v < nv; ++v)
      if (prob.free_index(v) >= 0) res = std::max(res, (g.row(v) - f.row(v)).norm());
    return res;
  };

  // The shift's scale when the Hessian is (nearly) zero, e.g. all slack.
  double stiffness_floor = m.stiffness;
  for (const AxialElement& c : m.cables) stiffness_floor = std::max(stiffness_floor, c.stiffness / c.rest_length);
  stiffness_floor *= 1e-6;
  // Small systems: CHOLMOD's simplicial factorization (the supernodal one's
  // BLAS threads cost more than they bring below about 20 000 unknowns).
  const bool small = 3 * prob.num_free() < 20000;
  SpdSolver solver(o.backend == SolverBackend::Cholmod && small ? SolverBackend::CholmodSimplicial : o.backend);
  Eigen::SparseMatrix<double> H;
  double mu = 0;  // Levenberg-Marquardt shift, relative to the mean diagonal
  double E = prob.energy(r.X, f);
  const int n = 3 * prob.num_free();
  for (r.iterations = 0;; ++r.iterations) {
    const Eigen::MatrixX3d g = prob.gradient(r.X, &H);
    r.residual = free_residual(g);
    if (r.residual <= tol || n == 0) {
      r.converged = true;
      break;
    }
    if (r.iterations >= o.max_iterations) {
      r.failure = "no equilibrium after " + std::to_string(o.max_iterations) + " Newton iterations";
      break;
    }
    if (elapsed() > o.time_limit_s) {
      r.failure = "no equilibrium within the time limit of " + std::to_string(o.time_limit_s) + " s";
      break;
    }
    Eigen::VectorXd rhs(n);
    for (int v = 0; v < nv; ++v)
      if (const int i = prob.free_index(v); i >= 0) rhs.segment<3>(3 * i) = (f.row(v) - g.row(v)).transpose();
    const double mean_diag = std::max(stiffness_floor, H.diagonal().cwiseAbs().mean());
    bool stepped = false;
    double shifted = 0;  // the shift H carries now
    for (int attempt = 0; attempt < 30 && !stepped; ++attempt) {
      const double shift = std::max(mu, 1e-12) * mean_diag;
      for (int i = 0; i < n; ++i) H.coeffRef(i, i) += shift - shifted;
      shifted = shift;
      try {
        solver.refactor(H);
      } catch (const SolverError&) {
        mu = std::max(1e-8, 10 * mu);
        continue;
      }
      const Eigen::VectorXd p = newton_direction(H, solver, rhs, [&](const Eigen::VectorXd& x) {
        return prob.bending_rest_times(x);
      });
      Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(nv, 3);
      for (int v = 0; v < nv; ++v)
        if (const int i = prob.free_index(v); i >= 0) P.row(v) = p.segment<3>(3 * i).transpose();
      const double slope = -rhs.dot(p);  // directional derivative of E along P
      if (!(slope < 0) || !p.allFinite()) {
        mu = std::max(1e-8, 10 * mu);
        continue;
      }
      double alpha = 1;
      for (int ls = 0; ls < 12; ++ls, alpha *= 0.5) {
        const Eigen::MatrixX3d Xn = r.X + alpha * P;
        const double En = prob.energy(Xn, f);
        if (std::isfinite(En) && En <= E + 1e-4 * alpha * slope) {
          r.X = Xn;
          stepped = true;
          break;
        }
      }
      if (!stepped) {
        mu = std::max(1e-8, 10 * mu);
      } else if (alpha == 1) {
        mu = mu > 1e-10 ? mu / 10 : 0;
      }
    }
    if (!stepped) {
      r.failure = "the Newton step cannot lower the energy (residual " + std::to_string(r.residual) + ")";
      break;
    }
    f = loads(r.X);
    E = prob.energy(r.X, f);
  }
  r.energy = E;
  const Eigen::MatrixX3d g = prob.gradient(r.X, nullptr);
  r.reactions.resize(static_cast<int>(m.fixed.size()), 3);
  for (size_t k = 0; k < m.fixed.size(); ++k) r.reactions.row(k) = g.row(m.fixed[k]) - f.row(m.fixed[k]);
  r.cable_tension.resize(static_cast<int>(m.cables.size()));
  for (size_t k = 0; k < m.cables.size(); ++k) {
    const AxialElement& c = m.cables[k];
    const double l = (r.X.row(c.b) - r.X.row(c.a)).norm();
    r.cable_tension(k) = std::max(0.0, c.stiffness * (l - c.rest_length) / c.rest_length);
  }
  prob.measure(r.X, r);
  return r;
}

}  // namespace velum
