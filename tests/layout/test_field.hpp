#pragma once
// Hand-built cross fields for the layout tests (independent of field/):
// direction 0 at each vertex = a given vector projected into the tangent
// plane of the vertex normal, theta = 0, matchings from the minimal-rotation
// transport of the frames across each edge.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "velum/core/geometry.hpp"
#include "velum/field/cross_field.hpp"

namespace velum::test {

/// label_shift (optional, #V): direction k of the result is direction
/// k + label_shift[v] of the plain field (same cross, other labels).
inline CrossField make_test_field(const TriMesh& m, const Topology& t, const std::function<Vec3(const Vec3&)>& dir,
                                  const std::vector<int>& label_shift = {}) {
  const int nv = m.num_vertices();
  CrossField f;
  f.normal = vertex_normals(m);
  f.e1.resize(nv, 3);
  f.e2.resize(nv, 3);
  f.theta = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v) {
    const Vec3 n = f.normal.row(v);
    Vec3 d = dir(m.vertex(v));
    d -= d.dot(n) * n;
    if (d.norm() < 1e-9) d = n.unitOrthogonal();
    d.normalize();
    if (!label_shift.empty()) {
      const double a = label_shift[v] * std::numbers::pi / 2;
      d = std::cos(a) * d + std::sin(a) * n.cross(d);
    }
    f.e1.row(v) = d;
    f.e2.row(v) = n.cross(d);
  }
  f.matching.resize(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e) {
    const int a = t.edges(e, 0), b = t.edges(e, 1);
    const Vec3 na = f.normal.row(a), nb = f.normal.row(b);
    const Vec3 d = Eigen::Quaterniond::FromTwoVectors(na, nb) * Vec3(f.e1.row(a));
    const double angle = std::atan2(d.dot(Vec3(f.e2.row(b))), d.dot(Vec3(f.e1.row(b))));
    f.matching[e] = ((static_cast<int>(std::lround(angle / (std::numbers::pi / 2))) % 4) + 4) % 4;
  }
  f.anisotropy = Eigen::VectorXd::Zero(nv);
  return f;
}

/// The field along the x axis (projected).
inline CrossField x_field(const TriMesh& m, const Topology& t) {
  return make_test_field(m, t, [](const Vec3&) { return Vec3(1, 0, 0); });
}

/// On a cylinder around z: direction 0 goes around, direction 1 along the axis.
inline CrossField cylinder_field(const TriMesh& m, const Topology& t) {
  return make_test_field(m, t, [](const Vec3& p) { return Vec3(-p.y(), p.x(), 0); });
}

/// Vertex nearest to p.
inline int nearest_vertex(const TriMesh& m, const Vec3& p) {
  int best = 0;
  for (int v = 1; v < m.num_vertices(); ++v)
    if ((m.vertex(v) - p).squaredNorm() < (m.vertex(best) - p).squaredNorm()) best = v;
  return best;
}

}  // namespace velum::test
