// Laplacian smoothing of path polylines in the tangent plane with projection
// onto the target and a flip guard.
#include "velum/layout/smooth_paths.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi regions of the vertices, edges and face (Ericson, Real-Time Collision Detection 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (std::abs(denom) < 1e-300) return a;
  return a + ab * (vb / denom) + ac * (vc / denom);
}

SmoothResult smooth_paths(const TriMesh& target, const Topology& t, const Eigen::MatrixX3d& V,
                          std::span<const TracedPath> paths, const std::vector<char>& fixed_vertex,
                          const SmoothOptions& options) {
  const int nv = target.num_vertices();
  if (V.rows() != nv)
    throw InvalidInputError("smooth_paths: V has " + std::to_string(V.rows()) + " rows, the target " +
                            std::to_string(nv) + " vertices");
  if (!fixed_vertex.empty() && static_cast<int>(fixed_vertex.size()) != nv)
    throw InvalidInputError("smooth_paths: fixed_vertex must have #V entries");
  SmoothResult r;
  r.V = V;
  const Eigen::MatrixX3d target_face_normal = face_normals(target);
  const Eigen::VectorXd target_area = face_areas(target);
  const Eigen::MatrixX3d vnormal = vertex_normals(target);
  std::vector<char> moved(nv, 0);

  auto face_ok = [&](int f) {
    const Vec3 a = r.V.row(target.F(f, 0)), b = r.V.row(target.F(f, 1)), c = r.V.row(target.F(f, 2));
    const Vec3 n = (b - a).cross(c - a);
    const double area2 = n.norm();
    if (area2 < 2 * options.min_area_ratio * target_area[f] || area2 <= 0) return false;
    return n.dot(target_face_normal.row(f).transpose()) / area2 >= options.min_normal_cos;
  };
  // Nearest point of the target faces in the two-ring of v.
  auto project = [&](int v, const Vec3& p) {
    Vec3 best = p;
    double best_d = std::numeric_limits<double>::infinity();
    auto try_faces = [&](int u) {
      for (int f : t.vertex_faces(u)) {
        const Vec3 q = closest_point_on_triangle(p, target.vertex(target.F(f, 0)), target.vertex(target.F(f, 1)),
                                                 target.vertex(target.F(f, 2)));
        const double d = (q - p).squaredNorm();
        if (d < best_d) {
          best_d = d;
          best = q;
        }
      }
    };
    try_faces(v);
    for (int u : t.neighbors(v)) try_faces(u);
    return best;
  };

  for (int it = 0; it < options.iterations; ++it) {
    for (const TracedPath& path : paths) {
      const int n = path.num_vertices();
      if (n < 3) continue;
      for (int i = 0; i < n; ++i) {
        if (!path.closed && (i == 0 || i == n - 1)) continue;
        const int v = path.vertices[i];
        if (t.boundary_vertex[v] || (!fixed_vertex.empty() && fixed_vertex[v])) continue;
        const int a = path.vertices[(i + n - 1) % n], b = path.vertices[(i + 1) % n];
        const Vec3 x = r.V.row(v);
        const Vec3 nrm = vnormal.row(v);
        Vec3 step = options.step * (0.5 * (Vec3(r.V.row(a)) + Vec3(r.V.row(b))) - x);
        step -= step.dot(nrm) * nrm;
        bool done = false;
        for (int h = 0; h <= options.max_halvings && !done; ++h, step *= 0.5) {
          if (step.norm() < 1e-14) {
            done = true;
            break;
          }
          r.V.row(v) = project(v, x + step).transpose();
          bool ok = true;
          for (int f : t.vertex_faces(v)) ok = ok && face_ok(f);
          if (ok) {
            done = true;
            moved[v] = 1;
          } else {
            r.V.row(v) = x.transpose();
          }
        }
        if (!done) ++r.rejected_steps;
      }
    }
  }
  for (int v = 0; v < nv; ++v) {
    r.moved_vertices += moved[v];
    r.max_offset = std::max(r.max_offset, (r.V.row(v) - target.V.row(v)).norm());
  }
  return r;
}

}  // namespace velum
