// From a design to the fabrication pieces (pipeline/pattern_pieces.hpp): the
// warp along the patch's principal curvature direction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "velum/examples/shapes.hpp"
#include "velum/pipeline/pattern_pieces.hpp"

using namespace velum;

namespace {


/// A one-patch design on a grid bent by `bend` (x, y) -> (x, y, z): the target
/// and its flat map uv = grid coordinates turned by `turn` in the uv plane
/// (for a cylinder bent around y, the grid x is the arc length: an isometry).
template <class Bend>
DesignResult one_patch(Bend bend, double turn) {
  const TriMesh grid = make_grid(24, 12, 2.0, 1.0);
  DesignResult r;
  r.target = grid;
  for (int v = 0; v < grid.num_vertices(); ++v) r.target.V.row(v) = bend(grid.V(v, 0), grid.V(v, 1));
  r.membrane = r.target;
  r.layout.face_patch = Eigen::VectorXi::Zero(grid.num_faces());
  r.layout.corner_vertex.assign(grid.num_vertices(), 0);
  PatchMap p;
  p.id = 0;
  for (int v = 0; v < grid.num_vertices(); ++v) p.vertices.push_back(v);
  for (int f = 0; f < grid.num_faces(); ++f) p.faces.push_back(f);
  p.F = grid.F;
  Eigen::Matrix2d R;
  R << std::cos(turn), -std::sin(turn), std::sin(turn), std::cos(turn);
  p.uv = grid.V.leftCols(2) * R.transpose();
  p.disk = p.bijective = true;
  r.patterns.push_back(p);
  return r;
}

}  // namespace

// A quarter cylinder bent around the grid's y axis curves along x (k = 1/R)
// and not along y: the warp follows x, turned with the flat map; a grid
// bent the other way gets the other axis; the flat grid has no curvature
// and leaves the choice to the outline (NaN); so does the option off.
TEST(PatternPieces, WarpFollowsThePrincipalCurvature) {
  const double R = 2.0 / (kPi / 2);  // the 2-long x side is a quarter circle
  auto around_y = [R](double x, double y) { return Vec3(R * std::sin(x / R), y, R * (std::cos(x / R) - 1)); };
  auto around_x = [](double x, double y) { return Vec3(x, 0.6 * std::sin(y / 0.6), 0.6 * (std::cos(y / 0.6) - 1)); };
  for (const double turn : {0.0, 0.4, -1.1}) {
    const std::vector<PatternPiece> a = pattern_pieces(one_patch(around_y, turn));
    ASSERT_EQ(a.size(), 1u);
    ASSERT_TRUE(std::isfinite(a[0].warp_angle));
    EXPECT_NEAR(std::sin(a[0].warp_angle - turn), 0.0, 0.02) << turn;  // along the turned x, as an axis
    const std::vector<PatternPiece> b = pattern_pieces(one_patch(around_x, turn));
    ASSERT_TRUE(std::isfinite(b[0].warp_angle));
    EXPECT_NEAR(std::cos(b[0].warp_angle - turn), 0.0, 0.02) << turn;  // along the turned y
  }
  const std::vector<PatternPiece> flat = pattern_pieces(one_patch([](double x, double y) { return Vec3(x, y, 0); }, 0.3));
  EXPECT_TRUE(std::isnan(flat[0].warp_angle));
  PatternPiecesOptions off;
  off.warp_along_curvature = false;
  EXPECT_TRUE(std::isnan(pattern_pieces(one_patch(around_y, 0.0), off)[0].warp_angle));
}
