// Curvature-aligned 4-RoSy field: one Hermitian solve of the connection
// Laplacian plus a soft alignment term in the complex fourth-power
// representation (Knoeppel et al. 2013, Diamanti et al. 2014 for N = 4).
#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/field/curvature.hpp"

namespace velum {
namespace {

using cd = std::complex<double>;

/// Angle of the vector d in the tangent frame (a, b).
double frame_angle(const Vec3& d, const Vec3& a, const Vec3& b) { return std::atan2(d.dot(b), d.dot(a)); }

}  // namespace

double field_edge_jump(const CrossField& field, const Topology& t, int e) {
  const int i = t.edges(e, 0), j = t.edges(e, 1);
  return wrap_angle(field.theta[j] + field.matching[e] * kPi / 2 - field.theta[i] - field.transport[e], kPi / 2);
}

void field_matchings(CrossField& field, const Topology& t) {
  field.matching.resize(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e) {
    const int i = t.edges(e, 0), j = t.edges(e, 1);
    const double turns = (field.theta[i] + field.transport[e] - field.theta[j]) / (kPi / 2);
    const long r = std::lround(turns);
    field.matching[e] = static_cast<int>(((r % 4) + 4) % 4);
  }
}

void field_singularities(CrossField& field, const TriMesh& m, const Topology& t) {
  field.singularities.clear();
  std::vector<double> jump(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e) jump[e] = field_edge_jump(field, t, e);
  for (int f = 0; f < m.num_faces(); ++f) {
    double sum_jump = 0, sum_transport = 0;
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), e = t.face_edges(f, k);
      const double sign = t.edges(e, 0) == u ? 1.0 : -1.0;
      sum_jump += sign * jump[e];
      sum_transport += sign * field.transport[e];
    }
    // The holonomy of the discrete connection around the face (its Gaussian
    // curvature, small) turns a parallel field; the rest is the index.
    const double holonomy = wrap_angle(sum_transport, 2 * kPi);
    const int index = static_cast<int>(std::lround((sum_jump + holonomy) / (kPi / 2)));
    if (index != 0) {
      Singularity s;
      s.face = f;
      s.index = index;
      s.position = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3.0;
      field.singularities.push_back(s);
    }
  }
}

CrossField compute_cross_field(const TriMesh& m, const Topology& t, const CrossFieldOptions& options) {
  const int nv = m.num_vertices(), ne = t.num_edges();
  if (t.num_vertices != nv || t.num_faces != m.num_faces())
    throw InvalidInputError("compute_cross_field: the topology (" + std::to_string(t.num_vertices) +
                            " vertices) does not match the mesh (" + std::to_string(nv) + " vertices)");
  if (!(options.alignment >= 0) || !std::isfinite(options.alignment))
    throw InvalidInputError("compute_cross_field: alignment must be a finite number >= 0, got " +
                            std::to_string(options.alignment));
  if (!(options.length_scale > 0) || !(options.isotropy_threshold >= 0 && options.isotropy_threshold < 1) ||
      !(options.anisotropy_percentile > 0 && options.anisotropy_percentile <= 1))
    throw InvalidInputError(
        "compute_cross_field: need length_scale > 0, isotropy_threshold in [0,1), anisotropy_percentile in (0,1]");

  CrossField field;
  detail::vertex_frames(m, t, field.normal, field.e1, field.e2);
  field.curvature = detail::curvatures_in_frames(m, t, field.normal, field.e1, field.e2, options.curvature);
  const Curvature& c = field.curvature;

  // --- anisotropy and alignment weights
  field.anisotropy = Eigen::VectorXd::Zero(nv);
  field.alignment_weight = Eigen::VectorXd::Zero(nv);
  if (nv > 0) {
    std::vector<double> diff(nv), kmax(nv);
    for (int v = 0; v < nv; ++v) {
      diff[v] = std::abs(c.k1[v] - c.k2[v]);
      kmax[v] = std::max(std::abs(c.k1[v]), std::abs(c.k2[v]));
    }
    const double diag = bbox_diagonal(m.V);
    const double scale = std::max({quantile(diff, options.anisotropy_percentile),
                                   options.umbilic_ratio * quantile(kmax, options.anisotropy_percentile),
                                   diag > 0 ? 1e-3 / diag : 1e-300});
    for (int v = 0; v < nv; ++v) {
      const double a = std::clamp(diff[v] / scale, 0.0, 1.0);
      field.anisotropy[v] = a;
      field.alignment_weight[v] =
          std::clamp((a - options.isotropy_threshold) / (1 - options.isotropy_threshold), 0.0, 1.0);
    }
  }

  // --- transport angles along the edges
  field.transport.resize(ne);
  for (int e = 0; e < ne; ++e) {
    const int i = t.edges(e, 0), j = t.edges(e, 1);
    const Vec3 d = m.vertex(j) - m.vertex(i);
    const double ai = frame_angle(d, field.e1.row(i).transpose(), field.e2.row(i).transpose());
    const double aj = frame_angle(d, field.e1.row(j).transpose(), field.e2.row(j).transpose());
    field.transport[e] = wrap_angle(aj - ai, 2 * kPi);
  }

  // --- the Hermitian system (L + Lambda + eps M) z = Lambda q
  const Eigen::VectorXd area = vertex_areas(m);
  const double total_area = area.sum();
  const Eigen::VectorXd cot = cotan_weights(m, t);
  // Lower triangle, assembled column by column straight from the sorted
  // one-rings (column v: the diagonal, then the neighbours w > v).
  Eigen::VectorXd lambda(nv), wedge(ne);
  Eigen::VectorXd diag = Eigen::VectorXd::Zero(nv);
  for (int e = 0; e < ne; ++e) {
    wedge[e] = std::clamp(cot[e], 1e-2, 1e2);  // positive: keeps L semidefinite
    diag[t.edges(e, 0)] += wedge[e];
    diag[t.edges(e, 1)] += wedge[e];
  }
  const double coef = total_area > 0 ? options.alignment / (options.length_scale * options.length_scale * total_area) : 0;
  const double mean_diag = nv ? diag.mean() : 1.0, mean_area = nv && total_area > 0 ? total_area / nv : 1.0;
  const double eps = 1e-9 * std::max(mean_diag, 1e-300) / mean_area;
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(nv);
  Eigen::SparseMatrix<cd> K(nv, nv);
  {
    Eigen::VectorXi col_nnz(nv);
    for (int v = 0; v < nv; ++v) {
      int upper = 0;
      for (int w : t.neighbors(v)) upper += w > v;
      col_nnz[v] = 1 + upper;
    }
    K.reserve(col_nnz);
  }
  for (int v = 0; v < nv; ++v) {
    lambda[v] = coef * area[v] * field.alignment_weight[v];
    const Vec3 d1 = c.d1.row(v).transpose();
    const double phi = frame_angle(d1, field.e1.row(v).transpose(), field.e2.row(v).transpose());
    rhs[v] = lambda[v] * std::polar(1.0, 4 * phi);
    // Isolated vertices get a unit diagonal so the matrix stays regular.
    const double d = diag[v] > 0 ? diag[v] + lambda[v] + eps * area[v] : 1.0;
    K.insert(v, v) = cd(d, 0);
    const auto nb = t.neighbors(v);
    const auto ed = t.vertex_edges(v);
    for (std::size_t k = 0; k < nb.size(); ++k) {
      if (nb[k] <= v) continue;
      // Edge (v, w) with v = edges(e,0): z_w ~ r z_v, r = exp(4 i transport).
      const int e = ed[k];
      K.insert(nb[k], v) = -wedge[e] * std::polar(1.0, 4 * field.transport[e]);
    }
  }
  K.makeCompressed();
  // CHOLMOD's supernodal complex Cholesky: about twice as fast as Eigen's
  // simplicial LDLT on 100k vertices (bench/bench_field.cpp).
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<cd>, Eigen::Lower> ldlt;
  ldlt.compute(K);
  if (ldlt.info() != Eigen::Success)
    throw SolverError("compute_cross_field: factorization of the " + std::to_string(nv) +
                      "-vertex connection Laplacian failed");
  Eigen::VectorXcd z = ldlt.solve(rhs);

  // --- components without alignment: smoothest field by inverse iteration
  std::vector<int> vcomp(nv, -1);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) vcomp[m.F(f, k)] = t.face_component[f];
  const int ncomp = t.num_components;
  std::vector<double> comp_lambda(ncomp, 0.0);
  for (int v = 0; v < nv; ++v)
    if (vcomp[v] >= 0) comp_lambda[vcomp[v]] += lambda[v];
  std::vector<char> fallback(ncomp, 0);
  for (int k = 0; k < ncomp; ++k) fallback[k] = comp_lambda[k] <= 0;
  field.fallback_components = static_cast<int>(std::count(fallback.begin(), fallback.end(), 1));
  if (field.fallback_components > 0) {
    Eigen::VectorXcd x = Eigen::VectorXcd::Zero(nv);
    for (int v = 0; v < nv; ++v)
      if (vcomp[v] >= 0 && fallback[vcomp[v]]) x[v] = 1.0;
    std::vector<double> norm2(ncomp);
    for (int it = 0; it < options.fallback_iterations; ++it) {
      Eigen::VectorXcd b(nv);
      for (int v = 0; v < nv; ++v) b[v] = x[v] * std::max(area[v], 1e-300);
      const Eigen::VectorXcd previous = x;
      x = ldlt.solve(b);
      std::fill(norm2.begin(), norm2.end(), 0.0);
      for (int v = 0; v < nv; ++v)
        if (vcomp[v] >= 0 && fallback[vcomp[v]]) norm2[vcomp[v]] += std::norm(x[v]) * area[v];
        else x[v] = 0.0;
      for (int v = 0; v < nv; ++v)
        if (vcomp[v] >= 0 && fallback[vcomp[v]] && norm2[vcomp[v]] > 0) x[v] /= std::sqrt(norm2[vcomp[v]]);
      // Converged when the iterate stops turning: |<x, previous>_M| ~ |x| |previous|
      // (both M-normalised per component after the first step).
      if (it > 0) {
        cd dot = 0;
        double nx = 0, np = 0;
        for (int v = 0; v < nv; ++v) {
          dot += std::conj(previous[v]) * x[v] * area[v];
          nx += std::norm(x[v]) * area[v];
          np += std::norm(previous[v]) * area[v];
        }
        if (nx > 0 && np > 0 && 1 - std::abs(dot) / std::sqrt(nx * np) < 1e-10) break;
      }
    }
    for (int v = 0; v < nv; ++v)
      if (vcomp[v] >= 0 && fallback[vcomp[v]]) z[v] = x[v];
  }

  field.theta.resize(nv);
  for (int v = 0; v < nv; ++v) field.theta[v] = std::abs(z[v]) > 0 ? std::arg(z[v]) / 4 : 0.0;
  field_matchings(field, t);
  field_singularities(field, m, t);
  return field;
}

FieldStats field_stats(const CrossField& field, const Topology& t) {
  FieldStats s;
  s.vertices = static_cast<int>(field.theta.size());
  s.singularities = static_cast<int>(field.singularities.size());
  s.index_sum = field.index_sum();
  s.euler_characteristic = t.euler_characteristic();
  for (const auto& x : field.singularities) (x.index > 0 ? s.positive : s.negative) += 1;
  s.fallback_components = field.fallback_components;

  std::vector<double> dev;
  for (int v = 0; v < s.vertices; ++v) {
    if (field.anisotropy.size() == s.vertices) s.anisotropy_mean += field.anisotropy[v];
    if (field.anisotropy.size() != s.vertices || field.anisotropy[v] < 0.5) continue;
    const Vec3 d1 = field.curvature.d1.row(v).transpose();
    const double phi = std::atan2(d1.dot(field.e2.row(v).transpose()), d1.dot(field.e1.row(v).transpose()));
    dev.push_back(std::abs(wrap_angle(field.theta[v] - phi, kPi / 2)) * 180 / kPi);
  }
  if (s.vertices > 0) s.anisotropy_mean /= s.vertices;
  s.alignment_vertices = static_cast<int>(dev.size());
  if (!dev.empty()) {
    double sum = 0;
    for (double d : dev) sum += d;
    s.alignment_mean_deg = sum / dev.size();
    s.alignment_p95_deg = quantile(dev, 0.95);
  }
  const int ne = t.num_edges();
  if (ne > 0 && field.matching.size() == ne && field.transport.size() == ne) {
    double sum = 0;
    for (int e = 0; e < ne; ++e) {
      const double j = std::abs(field_edge_jump(field, t, e)) * 180 / kPi;
      sum += j;
      s.jump_max_deg = std::max(s.jump_max_deg, j);
    }
    s.jump_mean_deg = sum / ne;
  }
  return s;
}

}  // namespace velum
