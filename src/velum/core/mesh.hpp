#pragma once
// The triangle mesh type every stage works on: plain arrays, no connectivity.
#include <Eigen/Core>
#include <functional>
#include <string_view>

namespace velum {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

/// A triangle mesh: V is #V by 3 positions, F is #F by 3 vertex indices
/// (counter-clockwise seen from the side the normal points to).
struct TriMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  Vec3 vertex(int v) const { return V.row(v).transpose(); }
};

/// Progress callback for long stages: stage name, fraction done in [0,1]
/// (negative when unknown) and a short message. The library never prints.
using ProgressFn = std::function<void(std::string_view stage, double fraction, std::string_view message)>;

}  // namespace velum
