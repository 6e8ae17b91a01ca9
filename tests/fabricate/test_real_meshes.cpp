// Patterns of real roofs: the mesh projected onto its best-fit plane (a
// bijective embedding for these height-field-like canopies) and cut into
// quadrants, then the whole fabrication chain with its checks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <map>

#include "fabricate/layout_check.hpp"
#include "fabricate/pieces.hpp"
#include "velum/core/geometry.hpp"
#include "velum/fabricate/export.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

struct Projected {
  TriMesh mesh;
  Eigen::MatrixX2d uv;
  std::vector<int> quadrant;
};

/// Projects onto the two principal axes (orientation chosen so triangles are
/// counter-clockwise), quadrants by face centroid.
Projected project(const std::string& file) {
  const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/" + file);
  Projected p;
  p.mesh = s.mesh;
  const Eigen::RowVector3d mean = p.mesh.V.colwise().mean();
  const Eigen::MatrixX3d X = p.mesh.V.rowwise() - mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(X.transpose() * X);
  Eigen::Matrix<double, 3, 2> axes = es.eigenvectors().rightCols<2>();
  p.uv = X * axes;
  double signed_area = 0;
  for (int f = 0; f < p.mesh.num_faces(); ++f) {
    const Vec2 a = p.uv.row(p.mesh.F(f, 0)), b = p.uv.row(p.mesh.F(f, 1)), c = p.uv.row(p.mesh.F(f, 2));
    signed_area += (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  }
  if (signed_area < 0) p.uv.col(1) *= -1;
  p.quadrant.resize(p.mesh.num_faces());
  for (int f = 0; f < p.mesh.num_faces(); ++f) {
    const Vec2 c = (p.uv.row(p.mesh.F(f, 0)) + p.uv.row(p.mesh.F(f, 1)) + p.uv.row(p.mesh.F(f, 2))) / 3;
    p.quadrant[f] = (c.x() > 0 ? 1 : 0) + (c.y() > 0 ? 2 : 0);
  }
  return p;
}

}  // namespace

TEST(RealMeshes, RoofsBecomeNestedPatternsWithMatchingSeams) {
  for (const std::string file : {"station.ply", "hypar_quad.obj"}) {
    SCOPED_TRACE(file);
    const Projected pr = project(file);
    // The projection must be an embedding for the test to mean anything.
    for (int f = 0; f < pr.mesh.num_faces(); ++f) {
      const Vec2 a = pr.uv.row(pr.mesh.F(f, 0)), b = pr.uv.row(pr.mesh.F(f, 1)), c = pr.uv.row(pr.mesh.F(f, 2));
      ASSERT_GT((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(), 0) << "face " << f;
    }
    const test::TestPieces tp = test::cut_into_pieces(pr.mesh, pr.quadrant, pr.uv);
    ASSERT_EQ(tp.pieces.size(), 4u);
    // Real size: the plan's larger side becomes 2.4 m, so quadrants fit across a 1.5 m roll.
    const Eigen::Vector2d extent = pr.uv.colwise().maxCoeff() - pr.uv.colwise().minCoeff();
    PatternOptions o;
    o.units = LengthUnit::m;
    o.scale = 2.4 / extent.maxCoeff();
    o.allowance_mm = 0;
    const PatternsResult flat = make_patterns(tp.pieces, o);
    const double k = o.scale * 1000;
    for (std::size_t i = 0; i < tp.pieces.size(); ++i)
      EXPECT_NEAR(flat.patterns[i].sew_area_mm2, tp.uv_area[i] * k * k, 1e-9 * tp.uv_area[i] * k * k);

    o.allowance_mm = 15;
    o.hem_mm = 30;
    o.warp_shrink_percent = 1.5;
    o.weft_shrink_percent = 0.5;
    o.mark_spacing_mm = 200;
    const PatternsResult r = make_patterns(tp.pieces, o);
    EXPECT_EQ(r.num_seams, tp.num_seams);
    EXPECT_FALSE(r.nesting_fallback) << r.nesting_message;
    double area = 0;
    for (const Pattern& p : r.patterns) {
      EXPECT_GT(p.cut_area_mm2, p.sew_area_mm2 + 15 * p.sew_perimeter_mm * 0.9);
      Vec2 lo, hi;
      polygon_bounds(p.cut, lo, hi);
      EXPECT_GE(lo.y(), 0);
      EXPECT_LE(hi.y(), r.roll_width_mm);
      area += p.cut_area_mm2;
    }
    EXPECT_NEAR(r.utilization, area / (r.roll_width_mm * r.roll_length_mm), 1e-9);
    std::map<int, std::vector<int>> marks;
    for (const Pattern& p : r.patterns)
      for (const SeamSide& s : p.seams) marks[s.seam].push_back(s.num_marks);
    EXPECT_EQ(static_cast<int>(marks.size()), tp.num_seams);
    for (const auto& [seam, n] : marks) {
      ASSERT_EQ(n.size(), 2u);
      EXPECT_EQ(n[0], n[1]);
    }
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "velum_fabricate_real";
    std::filesystem::create_directories(dir);
    write_patterns_svg(r, (dir / "patterns.svg").string());
    write_patterns_dxf(r, (dir / "patterns.dxf").string());
    EXPECT_EQ(write_patterns_pdf(r, (dir / "patterns.pdf").string()), pdf_page_count(r));
    EXPECT_GT(std::filesystem::file_size(dir / "patterns.pdf"), 1000u);
  }
}

TEST(RealMeshes, StationAtRealSizeIsCutIntoPanelsOnTheRoll) {
  // station.ply is in metres (a ~20 m canopy): its quadrants are far wider
  // than the 1.5 m roll, so each is split into cloth panels.
  const Projected pr = project("station.ply");
  const test::TestPieces tp = test::cut_into_pieces(pr.mesh, pr.quadrant, pr.uv);
  ASSERT_EQ(tp.pieces.size(), 4u);
  PatternOptions o;
  o.units = LengthUnit::m;
  o.scale = 1.0;
  o.allowance_mm = 15;
  o.hem_mm = 30;
  o.warp_shrink_percent = 1.0;
  o.weft_shrink_percent = 0.5;
  const PatternsResult r = make_patterns(tp.pieces, o);
  EXPECT_EQ(r.num_patterns, 4);
  EXPECT_EQ(r.num_split, 4);
  EXPECT_GE(r.num_panels, 4 * 3);
  EXPECT_EQ(r.patterns.size(), static_cast<std::size_t>(r.num_panels));
  EXPECT_EQ(r.roll_width_mm, 1500.0);
  std::vector<std::vector<Vec2>> cuts;
  double area = 0;
  std::map<int, double> sew_area;
  for (const Pattern& p : r.patterns) {
    Vec2 lo, hi;
    polygon_bounds(p.cut, lo, hi);
    EXPECT_GE(lo.y(), 0) << p.name;
    EXPECT_LE(hi.y(), r.roll_width_mm) << p.name;
    cuts.push_back(p.cut);
    area += p.cut_area_mm2;
    sew_area[p.piece] += p.sew_area_mm2;
  }
  test::expect_valid_layout(cuts, r.roll_width_mm, o.nesting.spacing_mm, r.roll_length_mm);
  EXPECT_NEAR(r.utilization, area / (r.roll_width_mm * r.roll_length_mm), 1e-9);
  // The panels of a quadrant add up to its compensated flat area.
  const double shrink = (1 - 0.01) * (1 - 0.005) * 1e6;
  for (std::size_t k = 0; k < tp.pieces.size(); ++k)
    EXPECT_NEAR(sew_area[static_cast<int>(k)], tp.uv_area[k] * shrink, 1e-6 * tp.uv_area[k] * shrink);
  // Seams between quadrants: the same number of notches on both patterns.
  std::map<int, std::map<int, int>> notches;
  for (const Pattern& p : r.patterns)
    for (const MarkSegment& m : p.marks)
      if (m.kind == MarkSegment::Kind::notch) ++notches[m.seam][p.id];
  EXPECT_EQ(static_cast<int>(notches.size()), tp.num_seams);
  for (const auto& [seam, per] : notches) {
    ASSERT_EQ(per.size(), 2u);
    EXPECT_EQ(per.begin()->second, std::next(per.begin())->second);
  }
  RecordProperty("panels", r.num_panels);
  RecordProperty("roll_length_mm", static_cast<int>(r.roll_length_mm));
}
