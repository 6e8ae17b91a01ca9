#include "velum/physics/smoothness.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {

constexpr double kDeg = 180.0 / kPi;

int third_vertex(const Eigen::MatrixX3i& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return -1;
}


SmoothnessStats stats_of(const std::vector<int>& edges, const Eigen::VectorXd& bend, const Eigen::VectorXd& reference,
                         const std::vector<char>& exempt, const std::vector<char>& feature,
                         const SmoothnessOptions& o) {
  SmoothnessStats s;
  s.edges = static_cast<int>(edges.size());
  if (edges.empty()) {
    s.mean_limit_deg = o.mean_slack_deg;
    return s;
  }
  std::vector<double> b, r;
  b.reserve(edges.size());
  r.reserve(edges.size());
  for (int e : edges) {
    b.push_back(bend(e));
    r.push_back(reference(e));
    if (!exempt[e] && bend(e) - reference(e) > crease_limit_deg(reference(e), o)) ++s.creased;
    s.max_deg = std::max(s.max_deg, bend(e));
    if (feature[e]) {
      ++s.feature_edges;
      continue;
    }
    s.mean_deg += bend(e);
    s.reference_mean_deg += reference(e);
  }
  const int plain = s.edges - s.feature_edges;
  if (plain > 0) {
    s.mean_deg /= plain;
    s.reference_mean_deg /= plain;
  }
  s.p99_deg = quantile(std::move(b), 0.99);
  s.reference_p99_deg = quantile(std::move(r), 0.99);
  s.crease_share = double(s.creased) / s.edges;
  s.mean_limit_deg = o.mean_factor * s.reference_mean_deg + o.mean_slack_deg;
  s.smooth = s.crease_share <= o.max_crease_share && (plain < o.min_edges_for_mean || s.mean_deg <= s.mean_limit_deg);
  return s;
}

}  // namespace

double crease_limit_deg(double reference_deg, const SmoothnessOptions& o) {
  return std::max(o.crease_allowance_deg, o.crease_ratio * reference_deg);
}

double dihedral_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 e = b - a;
  const Vec3 n1 = e.cross(c - a);   // normal of (a, b, c)
  const Vec3 n2 = (d - a).cross(e); // normal of (b, a, d)
  const double len = e.norm();
  if (len == 0) return 0;
  return std::atan2(n1.cross(n2).dot(e) / len, n1.dot(n2));
}

Eigen::VectorXd edge_bends_deg(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Topology& t) {
  if (t.num_vertices != V.rows() || t.num_faces != F.rows())
    throw InvalidInputError("edge_bends_deg: the topology (" + std::to_string(t.num_vertices) + " vertices, " +
                            std::to_string(t.num_faces) + " faces) does not match the mesh (" +
                            std::to_string(V.rows()) + ", " + std::to_string(F.rows()) + ")");
  Eigen::VectorXd bend = Eigen::VectorXd::Zero(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.edge_faces(e, 1) < 0) continue;
    const int a = t.edges(e, 0), b = t.edges(e, 1);
    const int c = third_vertex(F, t.edge_faces(e, 0), a, b), d = third_vertex(F, t.edge_faces(e, 1), a, b);
    if (c < 0 || d < 0) continue;
    bend(e) = std::abs(dihedral_angle(V.row(a), V.row(b), V.row(c), V.row(d))) * kDeg;
  }
  return bend;
}

SmoothnessResult measure_smoothness(const Eigen::MatrixX3d& V, const Eigen::MatrixX3d& target_V,
                                    const Eigen::MatrixX3i& F, const Topology& t, const Eigen::VectorXi& face_patch,
                                    const SmoothnessOptions& o, const Eigen::MatrixX3d& membrane_V) {
  if (target_V.rows() != V.rows() || (membrane_V.rows() > 0 && membrane_V.rows() != V.rows()))
    throw InvalidInputError("measure_smoothness: the target has " + std::to_string(target_V.rows()) +
                            " vertices and the membrane " + std::to_string(membrane_V.rows()) + ", the surface " +
                            std::to_string(V.rows()));
  if (face_patch.size() != 0 && face_patch.size() != F.rows())
    throw InvalidInputError("measure_smoothness: face_patch has " + std::to_string(face_patch.size()) +
                            " entries for " + std::to_string(F.rows()) + " faces");
  if (face_patch.size() != 0 && face_patch.minCoeff() < 0)
    throw InvalidInputError("measure_smoothness: a patch id is negative");
  SmoothnessResult r;
  r.bend_deg = edge_bends_deg(V, F, t);
  const Eigen::VectorXd target_bend = edge_bends_deg(target_V, F, t);
  r.reference_bend_deg = target_bend;
  if (membrane_V.rows() > 0) r.reference_bend_deg = r.reference_bend_deg.cwiseMax(edge_bends_deg(membrane_V, F, t));
  std::vector<int> interior;
  interior.reserve(t.num_edges());
  for (int e = 0; e < t.num_edges(); ++e)
    if (t.edge_faces(e, 1) >= 0) interior.push_back(e);
  // Edges near an exempt vertex (an anchor's cone point) are not counted.
  std::vector<char> near(V.rows(), 0), exempt(t.num_edges(), 0);
  for (int v : o.exempt_vertices) {
    if (v < 0 || v >= V.rows())
      throw InvalidInputError("measure_smoothness: exempt vertex " + std::to_string(v) + " is out of range");
    near[v] = 1;
    for (int w : t.neighbors(v)) near[w] = 1;
  }
  for (int e = 0; e < t.num_edges(); ++e) exempt[e] = near[t.edges(e, 0)] || near[t.edges(e, 1)];
  std::vector<char> feature(t.num_edges(), 0);
  for (int e : interior) feature[e] = target_bend(e) > o.feature_angle_deg;
  r.surface = stats_of(interior, r.bend_deg, r.reference_bend_deg, exempt, feature, o);
  if (face_patch.size() == 0) return r;
  std::vector<std::vector<int>> of_patch(face_patch.maxCoeff() + 1);
  for (int e : interior) {
    const int p = face_patch(t.edge_faces(e, 0)), q = face_patch(t.edge_faces(e, 1));
    of_patch[p].push_back(e);
    if (q != p) of_patch[q].push_back(e);  // a seam edge belongs to both patches
  }
  for (const auto& edges : of_patch)
    r.patches.push_back(stats_of(edges, r.bend_deg, r.reference_bend_deg, exempt, feature, o));
  return r;
}

}  // namespace velum
