#include "velum/develop/flatten.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Per-triangle data of the ARAP energy: 3D area and the gradients (in the
// triangle's own isometric 2D frame) of the three hat functions, so that the
// Jacobian of the map is J = sum_k uv_k g_k^T.
struct ArapTriangle {
  double area;
  Eigen::Vector2d g[3];
};

std::vector<ArapTriangle> arap_triangles(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const int nf = static_cast<int>(F.rows());
  std::vector<ArapTriangle> T(nf);
  double total = 0;
  std::vector<double> areas(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    areas[f] = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    total += areas[f];
  }
  const double mean = nf > 0 ? total / nf : 0;
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
    const double l1 = e1.norm();
    if (!(areas[f] > 1e-12 * mean) || !(l1 > 0))
      throw InvalidInputError("flatten_patch: triangle " + std::to_string(f) + " is degenerate (area " +
                              std::to_string(areas[f]) + ")");
    // Local frame: p0 at the origin, p1 on the x axis.
    const double x1 = l1, x2 = e2.dot(e1) / l1, y2 = 2.0 * areas[f] / l1;
    Eigen::Matrix2d X;
    X << x1, x2, 0.0, y2;
    const Eigen::Matrix2d Xi = X.inverse();
    T[f].area = areas[f];
    T[f].g[1] = Xi.row(0).transpose();
    T[f].g[2] = Xi.row(1).transpose();
    T[f].g[0] = -(T[f].g[1] + T[f].g[2]);
  }
  return T;
}

// Local step: the closest rotation to each triangle's Jacobian. Returns the
// ARAP energy sum A |J - R|^2 at U.
double arap_local(const std::vector<ArapTriangle>& T, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& U,
                  std::vector<Eigen::Matrix2d>& R) {
  double E = 0;
  R.resize(T.size());
  for (size_t f = 0; f < T.size(); ++f) {
    Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 3; ++k) J += U.row(F(f, k)).transpose() * T[f].g[k].transpose();
    // argmax_R tr(R^T J) over rotations: the angle of (J00 + J11, J10 - J01),
    // its cosine and sine without atan2, cos and sin.
    const double a = J(0, 0) + J(1, 1), b = J(1, 0) - J(0, 1), h = std::sqrt(a * a + b * b);
    const double c = h > 0 ? a / h : 1.0, s = h > 0 ? b / h : 0.0;
    R[f] << c, -s, s, c;
    E += T[f].area * (J - R[f]).squaredNorm();
  }
  return E;
}

// Smallest t > 0 where the signed area of a triangle moving linearly with
// velocities (f0, f1, f2) becomes zero; +inf if never.
double first_zero_area(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& d0, const Eigen::Vector2d& d1, const Eigen::Vector2d& d2) {
  const Eigen::Vector2d e1 = p1 - p0, e2 = p2 - p0, f1 = d1 - d0, f2 = d2 - d0;
  const double a = cross2(f1, f2), b = cross2(e1, f2) + cross2(f1, e2), c = cross2(e1, e2);
  const double inf = std::numeric_limits<double>::infinity();
  double best = inf;
  auto take = [&](double t) {
    if (t > 0 && t < best) best = t;
  };
  const double scale = std::abs(a) + std::abs(b) + std::abs(c);
  if (scale == 0) return inf;
  if (std::abs(a) <= 1e-14 * scale) {
    if (b != 0) take(-c / b);
    return best;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return inf;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q != 0) {
    take(q / a);
    take(c / q);
  } else {
    take(-b / (2 * a));
  }
  return best;
}

struct ArapOutcome {
  Eigen::MatrixX2d U;
  int iterations = 0;
  double energy = 0;
};

// ARAP local/global from a locally injective start U0; every accepted step
// keeps all signed areas positive. The global matrix (cotangent Laplacian,
// vertex 0 pinned) is factored once.
ArapOutcome arap(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& U0,
                 const FlattenOptions& opt) {
  const int nv = static_cast<int>(V.rows());
  const auto T = arap_triangles(V, F);
  double total_area = 0;
  for (const auto& t : T) total_area += t.area;

  ArapOutcome out;
  out.U = U0;
  std::vector<Eigen::Matrix2d> R;
  double E = arap_local(T, F, out.U, R);
  out.energy = E / total_area;
  if (nv < 3 || opt.arap_iterations <= 0) return out;

  // Pin vertex 0 (removes the translational null space).
  const int pin = 0;
  auto red = [&](int i) { return i < pin ? i : i - 1; };
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(9 * T.size());
  for (size_t f = 0; f < T.size(); ++f)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int a = F(f, i), b = F(f, j);
        if (a == pin || b == pin) continue;
        trip.emplace_back(red(a), red(b), T[f].area * T[f].g[i].dot(T[f].g[j]));
      }
  Eigen::SparseMatrix<double> L(nv - 1, nv - 1);
  L.setFromTriplets(trip.begin(), trip.end());
  SpdSolver solver(opt.backend);
  solver.compute(L);

  Eigen::MatrixXd B(nv - 1, 2);
  Eigen::MatrixX2d Unew(nv, 2), D(nv, 2);
  for (int it = 0; it < opt.arap_iterations; ++it) {
    if (out.energy < opt.arap_energy_floor) break;
    // Global step: minimize sum A |J(U) - R|^2 over U with the pin fixed.
    B.setZero();
    const Eigen::Vector2d up = out.U.row(pin).transpose();
    for (size_t f = 0; f < T.size(); ++f)
      for (int i = 0; i < 3; ++i) {
        const int a = F(f, i);
        if (a == pin) continue;
        // rhs_a += A g_i . r_c for both coordinates c, minus the pinned column.
        Eigen::Vector2d rhs = T[f].area * (R[f] * T[f].g[i]);
        for (int j = 0; j < 3; ++j)
          if (F(f, j) == pin) rhs -= T[f].area * T[f].g[i].dot(T[f].g[j]) * up;
        B.row(red(a)) += rhs.transpose();
      }
    const Eigen::MatrixXd X = solver.solve(B);
    for (int v = 0; v < nv; ++v) Unew.row(v) = v == pin ? out.U.row(pin) : Eigen::RowVector2d(X.row(red(v)));
    D = Unew - out.U;

    // Flip-free line search: the largest step keeping every signed area
    // positive, analytically per triangle (a quadratic in t).
    double tmax = std::numeric_limits<double>::infinity();
    for (int f = 0; f < F.rows(); ++f) {
      const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
      tmax = std::min(tmax, first_zero_area(out.U.row(a), out.U.row(b), out.U.row(c), D.row(a), D.row(b), D.row(c)));
    }
    const double t = std::min(1.0, opt.step_fraction * tmax);
    // Along the segment the proxy energy (fixed R) is convex and decreasing,
    // so any t in (0,1] does not raise the ARAP energy.
    Eigen::MatrixX2d Utry = out.U + t * D;
    const double Enew = arap_local(T, F, Utry, R);
    out.U = std::move(Utry);
    ++out.iterations;
    const double decrease = E - Enew;
    E = Enew;
    out.energy = E / total_area;
    if (decrease <= opt.arap_tolerance * std::max(E + decrease, 1e-300)) break;
  }
  return out;
}

}  // namespace

Eigen::VectorXd signed_areas(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F) {
  Eigen::VectorXd A(F.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d p0 = uv.row(F(f, 0)), p1 = uv.row(F(f, 1)), p2 = uv.row(F(f, 2));
    A(f) = 0.5 * cross2(p1 - p0, p2 - p0);
  }
  return A;
}

int count_flipped(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F) {
  const Eigen::VectorXd A = signed_areas(uv, F);
  return static_cast<int>((A.array() <= 0).count());
}

int boundary_self_intersections(const Eigen::MatrixX2d& uv, const std::vector<int>& loop) {
  const int n = static_cast<int>(loop.size());
  if (n < 4) return 0;
  struct Seg {
    Eigen::Vector2d a, b;
    double xmin, xmax, ymin, ymax;
    int i;
  };
  std::vector<Seg> segs(n);
  for (int i = 0; i < n; ++i) {
    Seg& s = segs[i];
    s.a = uv.row(loop[i]).transpose();
    s.b = uv.row(loop[(i + 1) % n]).transpose();
    s.xmin = std::min(s.a.x(), s.b.x());
    s.xmax = std::max(s.a.x(), s.b.x());
    s.ymin = std::min(s.a.y(), s.b.y());
    s.ymax = std::max(s.a.y(), s.b.y());
    s.i = i;
  }
  std::sort(segs.begin(), segs.end(), [](const Seg& x, const Seg& y) { return x.xmin < y.xmin || (x.xmin == y.xmin && x.i < y.i); });
  auto orient = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    const double o = cross2(q - p, r - p);
    return (o > 0) - (o < 0);
  };
  auto on_segment = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    // r collinear with pq: is it within the box of pq?
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  auto intersect = [&](const Seg& s, const Seg& t) {
    const int o1 = orient(s.a, s.b, t.a), o2 = orient(s.a, s.b, t.b);
    const int o3 = orient(t.a, t.b, s.a), o4 = orient(t.a, t.b, s.b);
    if (o1 != o2 && o3 != o4) return true;
    if (o1 == 0 && on_segment(s.a, s.b, t.a)) return true;
    if (o2 == 0 && on_segment(s.a, s.b, t.b)) return true;
    if (o3 == 0 && on_segment(t.a, t.b, s.a)) return true;
    if (o4 == 0 && on_segment(t.a, t.b, s.b)) return true;
    return false;
  };
  int count = 0;
  for (int p = 0; p < n; ++p) {
    for (int q = p + 1; q < n && segs[q].xmin <= segs[p].xmax; ++q) {
      const Seg &s = segs[p], &t = segs[q];
      const int d = std::abs(s.i - t.i);
      if (d == 1 || d == n - 1) continue;  // neighbours share a vertex
      if (t.ymin > s.ymax || s.ymin > t.ymax) continue;
      if (intersect(s, t)) ++count;
    }
  }
  return count;
}

Eigen::MatrixX2d tutte_embedding(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& loop) {
  const int nv = static_cast<int>(V.rows());
  if (loop.size() < 3) throw InvalidInputError("tutte_embedding: boundary loop has fewer than 3 vertices");
  Eigen::MatrixX2d U = Eigen::MatrixX2d::Zero(nv, 2);

  // Boundary on a circle of the same area as the patch, spaced by arc length.
  double area = 0;
  for (int f = 0; f < F.rows(); ++f)
    area += 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
  const double radius = std::sqrt(area / kPi);
  const int nb = static_cast<int>(loop.size());
  std::vector<double> arc(nb + 1, 0.0);
  for (int i = 0; i < nb; ++i) arc[i + 1] = arc[i] + (V.row(loop[(i + 1) % nb]) - V.row(loop[i])).norm();
  std::vector<int> bindex(nv, -1);
  for (int i = 0; i < nb; ++i) {
    const double th = 2 * kPi * arc[i] / arc[nb];
    U(loop[i], 0) = radius * std::cos(th);
    U(loop[i], 1) = radius * std::sin(th);
    bindex[loop[i]] = i;
  }

  // Interior unknowns.
  std::vector<int> inner(nv, -1);
  int ni = 0;
  for (int v = 0; v < nv; ++v)
    if (bindex[v] < 0) inner[v] = ni++;
  if (ni == 0) return U;

  // Mean-value weights w_ij = (tan(a/2) + tan(b/2)) / |x_i - x_j|, accumulated
  // per corner: the corner of face f at i adds tan(theta_i/2)/|x_i - x_j| to
  // w_ij and w_ik. Always positive, so the system is a convex combination.
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(ni, 2);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3), l = F(f, (k + 2) % 3);
      if (inner[i] < 0) continue;
      const Eigen::Vector3d a = V.row(j) - V.row(i), b = V.row(l) - V.row(i);
      const double la = a.norm(), lb = b.norm();
      const double th = std::atan2(a.cross(b).norm(), a.dot(b));
      const double t = std::tan(0.5 * th);
      for (const auto& [o, len] : {std::pair{j, la}, std::pair{l, lb}}) {
        const double w = t / len;
        trip.emplace_back(inner[i], inner[i], w);
        if (inner[o] >= 0)
          trip.emplace_back(inner[i], inner[o], -w);
        else
          B.row(inner[i]) += w * U.row(o);
      }
    }
  Eigen::SparseMatrix<double> A(ni, ni);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw SolverError("tutte_embedding: LU factorization of the Tutte system failed");
  const Eigen::MatrixXd X = lu.solve(B);
  for (int v = 0; v < nv; ++v)
    if (inner[v] >= 0) U.row(v) = X.row(inner[v]);
  return U;
}

namespace {

FlattenResult flatten_impl(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d* start,
                           const FlattenOptions& opt) {
  const int nv = static_cast<int>(V.rows());
  FlattenResult r;
  std::vector<char> used(nv, 0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= nv)
        throw InvalidInputError("flatten_patch: face " + std::to_string(f) + " has a vertex index out of range");
      used[F(f, k)] = 1;
    }
  for (int v = 0; v < nv; ++v)
    if (!used[v]) throw InvalidInputError("flatten_patch: vertex " + std::to_string(v) + " is not used by any face");
  if (F.rows() == 0) throw InvalidInputError("flatten_patch: the patch has no faces");

  Topology topo;
  try {
    topo = build_topology(TriMesh{V, F});
  } catch (const TopologyError& e) {
    r.message = std::string("not a disk: ") + e.what();
    return r;
  }
  const int chi = topo.euler_characteristic();
  if (topo.num_components != 1 || topo.boundary_loops.size() != 1 || chi != 1) {
    r.message = "not a disk: " + std::to_string(topo.num_components) + " component(s), " +
                std::to_string(topo.boundary_loops.size()) + " boundary loop(s), Euler characteristic " +
                std::to_string(chi);
    return r;
  }
  r.disk = true;
  const std::vector<int>& loop = topo.boundary_loops[0];
  {
    // A zero-area 3D triangle has no isometric image: report, do not throw.
    Eigen::VectorXd area(F.rows());
    for (int f = 0; f < F.rows(); ++f)
      area(f) = 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
    const double mean = area.mean();
    for (int f = 0; f < F.rows(); ++f)
      if (!(area(f) > 1e-12 * mean)) {
        r.message = "triangle " + std::to_string(f) + " is degenerate (area " + std::to_string(area(f)) + ")";
        return r;
      }
  }

  Eigen::MatrixX2d U0;
  if (start && start->rows() == nv && count_flipped(*start, F) == 0) {
    U0 = *start;
    r.warm_started = true;
  } else {
    U0 = tutte_embedding(V, F, loop);
  }
  const int flipped0 = count_flipped(U0, F);
  if (flipped0 > 0) {
    // Only possible through round-off in an extremely compressed Tutte map.
    r.uv = U0;
    r.flipped = flipped0;
    r.boundary_crossings = boundary_self_intersections(U0, loop);
    r.boundary_simple = r.boundary_crossings == 0;
    r.distortion = distortion(V, F, U0);
    r.message = "the Tutte start has " + std::to_string(flipped0) + " flipped triangle(s) (round-off)";
    return r;
  }
  ArapOutcome a = arap(V, F, U0, opt);
  r.uv = std::move(a.U);
  r.iterations = a.iterations;
  r.energy = a.energy;
  r.flipped = count_flipped(r.uv, F);
  r.locally_injective = r.flipped == 0;
  r.boundary_crossings = boundary_self_intersections(r.uv, loop);
  r.boundary_simple = r.boundary_crossings == 0;
  r.bijective = r.disk && r.locally_injective && r.boundary_simple;
  r.distortion = distortion(V, F, r.uv);
  if (!r.locally_injective)
    r.message = std::to_string(r.flipped) + " flipped triangle(s)";
  else if (!r.boundary_simple)
    r.message = "the boundary overlaps itself (" + std::to_string(r.boundary_crossings) + " crossing pair(s))";
  return r;
}

}  // namespace

FlattenResult flatten_patch(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const FlattenOptions& options) {
  return flatten_impl(V, F, nullptr, options);
}

FlattenResult flatten_patch(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv_start,
                            const FlattenOptions& options) {
  return flatten_impl(V, F, &uv_start, options);
}

}  // namespace velum
