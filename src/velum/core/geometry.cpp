#include "velum/core/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>

namespace velum {

double bbox_diagonal(const Eigen::MatrixX3d& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

Eigen::MatrixX3d face_normals(const TriMesh& m) {
  Eigen::MatrixX3d N(m.num_faces(), 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    N.row(f) = (len > 0 ? Vec3(n / len) : Vec3::Zero()).transpose();
  }
  return N;
}

Eigen::VectorXd face_areas(const TriMesh& m) {
  Eigen::VectorXd A(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    A[f] = 0.5 * (b - a).cross(c - a).norm();
  }
  return A;
}

Eigen::MatrixX3d vertex_normals(const TriMesh& m) {
  Eigen::MatrixX3d N = Eigen::MatrixX3d::Zero(m.num_vertices(), 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    const Vec3 n = (b - a).cross(c - a);  // length = 2 * area
    for (int k = 0; k < 3; ++k) N.row(m.F(f, k)) += n.transpose();
  }
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
  }
  return N;
}

Eigen::VectorXd vertex_areas(const TriMesh& m) {
  Eigen::VectorXd A = Eigen::VectorXd::Zero(m.num_vertices());
  const Eigen::VectorXd fa = face_areas(m);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) A[m.F(f, k)] += fa[f] / 3.0;
  return A;
}

Eigen::VectorXd edge_lengths(const TriMesh& m, const Topology& t) {
  Eigen::VectorXd L(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e) L[e] = (m.V.row(t.edges(e, 0)) - m.V.row(t.edges(e, 1))).norm();
  return L;
}

double mean_edge_length(const TriMesh& m, const Topology& t) {
  return t.num_edges() ? edge_lengths(m, t).mean() : 0.0;
}

Eigen::VectorXd cotan_weights(const TriMesh& m, const Topology& t) {
  Eigen::VectorXd W = Eigen::VectorXd::Zero(t.num_edges());
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      // Corner k is opposite the edge from corner k+1 to corner k+2.
      const Vec3 p = m.vertex(m.F(f, k));
      const Vec3 a = m.vertex(m.F(f, (k + 1) % 3)) - p;
      const Vec3 b = m.vertex(m.F(f, (k + 2) % 3)) - p;
      const double s = a.cross(b).norm();
      const double cot = s > 0 ? a.dot(b) / s : 0.0;
      W[t.face_edges(f, (k + 1) % 3)] += 0.5 * cot;
    }
  }
  return W;
}

double corner_angle(const TriMesh& m, int f, int k) {
  const Vec3 p = m.vertex(m.F(f, k));
  const Vec3 a = m.vertex(m.F(f, (k + 1) % 3)) - p;
  const Vec3 b = m.vertex(m.F(f, (k + 2) % 3)) - p;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double min_angle_deg(const TriMesh& m) {
  double best = 180.0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) best = std::min(best, corner_angle(m, f, k) * 180.0 / kPi);
  return best;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(std::floor(q * (values.size() - 1) + 0.5)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

void grow_edge_distance(const Topology& t, const Eigen::VectorXd& len, int source, std::vector<double>& dist,
                        std::vector<int>* parent) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[source] = 0;
  heap.emplace(0.0, source);
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    auto nb = t.neighbors(v);
    auto ve = t.vertex_edges(v);
    for (size_t i = 0; i < nb.size(); ++i) {
      const double nd = d + len[ve[i]];
      if (nd < dist[nb[i]]) {
        dist[nb[i]] = nd;
        if (parent) (*parent)[nb[i]] = v;
        heap.emplace(nd, nb[i]);
      }
    }
  }
}

}  // namespace velum
