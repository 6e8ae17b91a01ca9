#pragma once
// Reflective symmetry of a mesh (paper Fig. 12): up to two orthogonal mirror
// planes and the group they generate, as exact vertex and face maps of one
// mesh. Every element of the group is an involution (a reflection, or the
// half-turn about the line where two orthogonal planes meet), so each map is
// its own inverse: vertex[vertex[v]] == v. Detection and the construction of
// an exactly symmetric mesh live in mesh/symmetry.hpp; the stages only read
// this plain data.
#include <algorithm>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "velum/core/mesh.hpp"

namespace velum {

/// The plane normal . x = offset (normal of unit length).
struct SymmetryPlane {
  Vec3 normal = Vec3::UnitX();
  double offset = 0;

  double signed_distance(const Vec3& p) const { return normal.dot(p) - offset; }
  Vec3 reflect(const Vec3& p) const { return p - 2.0 * signed_distance(p) * normal; }
  Vec3 reflect_direction(const Vec3& d) const { return d - 2.0 * normal.dot(d) * normal; }
  bool operator==(const SymmetryPlane& o) const { return normal == o.normal && offset == o.offset; }
};

/// One non-identity element x -> R x + t of the group, with its maps on a mesh.
struct SymmetryElement {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vec3 t = Vec3::Zero();
  /// vertex[v]: the vertex at the image of v; face[f]: the face that is the
  /// image of f (its corners are the images of f's corners, in reversed order
  /// when R is a reflection, det R = -1, so orientation is kept).
  std::vector<int> vertex, face;

  Vec3 apply(const Vec3& p) const { return R * p + t; }
  Vec3 apply_direction(const Vec3& d) const { return R * d; }
  bool reflection() const { return R.determinant() < 0; }
};

/// The planes and the non-identity elements they generate: none (no
/// symmetry), one reflection (one plane), or two reflections and their
/// half-turn (two orthogonal planes), in that order.
struct SymmetryGroup {
  std::vector<SymmetryPlane> planes;
  std::vector<SymmetryElement> elements;

  bool empty() const { return elements.empty(); }
  int order() const { return 1 + static_cast<int>(elements.size()); }

  /// v and its images, sorted, without repeats.
  std::vector<int> vertex_orbit(int v) const {
    std::vector<int> o{v};
    for (const auto& g : elements) o.push_back(g.vertex[v]);
    std::sort(o.begin(), o.end());
    o.erase(std::unique(o.begin(), o.end()), o.end());
    return o;
  }
  std::vector<int> face_orbit(int f) const {
    std::vector<int> o{f};
    for (const auto& g : elements) o.push_back(g.face[f]);
    std::sort(o.begin(), o.end());
    o.erase(std::unique(o.begin(), o.end()), o.end());
    return o;
  }
  /// The nearest symmetric positions: each vertex the mean of the images of
  /// its orbit's positions (V must have one row per vertex of the mesh the maps are for).
  Eigen::MatrixX3d symmetrize(const Eigen::MatrixX3d& V) const {
    if (empty()) return V;
    Eigen::MatrixX3d S = V;
    for (const auto& g : elements)
      for (int v = 0; v < V.rows(); ++v) S.row(v) += g.apply(V.row(g.vertex[v]).transpose()).transpose();
    return S / static_cast<double>(order());
  }
  /// Largest |V[g(v)] - g(V[v])| over elements and vertices (0 for exactly symmetric positions).
  double asymmetry(const Eigen::MatrixX3d& V) const {
    double m = 0;
    for (const auto& g : elements)
      for (int v = 0; v < V.rows(); ++v)
        m = std::max(m, (V.row(g.vertex[v]).transpose() - g.apply(V.row(v).transpose())).norm());
    return m;
  }
};

}  // namespace velum
