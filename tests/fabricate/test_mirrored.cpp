// Symmetric designs: a piece marked as the exact image of another
// (PatternPiece::mirror_of / mirrored) keeps its own part on the roll, with a
// label naming the pattern it repeats, the representative's label the number
// of copies, and the mirrored warp direction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include <unistd.h>

#include <dl_creationadapter.h>
#include <dl_dxf.h>

#include "velum/core/errors.hpp"
#include "velum/fabricate/export.hpp"
#include "velum/fabricate/patterns.hpp"

using namespace velum;
namespace fs = std::filesystem;

namespace {

// An irregular convex pentagon, counter-clockwise (model units): its minimal
// rectangle is not axis aligned, so its warp angle is neither 0 nor pi/2 and
// its mirror (pi - a) differs from it.
const double kA[5][2] = {{0.0, 0.0}, {3.0, 0.5}, {3.5, 2.0}, {1.0, 2.5}, {-0.2, 1.2}};
constexpr int kSeam = 7;

/// Piece A (id 2): rows 0..4 = kA, boundary 0..4 (global ids 0..4), edge
/// 4 -> 0 on the symmetry plane is seam 7, the others hemmed.
PatternPiece piece_a() {
  PatternPiece a;
  a.id = 2;
  a.uv.resize(5, 2);
  for (int i = 0; i < 5; ++i) a.uv.row(i) << kA[i][0], kA[i][1];
  a.boundary = {0, 1, 2, 3, 4};
  a.boundary_global = {0, 1, 2, 3, 4};
  a.edge_seam = {-1, -1, -1, -1, kSeam};
  return a;
}

/// Piece B (id 5), the image of A as the developability stage hands it over:
/// row i is the image of A's row i, uv = A's uv with u negated (mirrored) or
/// the same (a half-turn copy). Mirrored: the vertices 0 and 4 lie on the
/// plane (same global ids), the loop is reversed to stay counter-clockwise
/// and edge 0 -> 4 is the other side of seam 7. Copy (a half-turn about the
/// seam's midpoint): 0 and 4 swap global ids, the loop keeps its order.
PatternPiece piece_b(bool mirrored) {
  PatternPiece b;
  b.id = 5;
  b.uv = piece_a().uv;
  if (mirrored) {
    b.uv.col(0) = -b.uv.col(0);
    b.boundary = {4, 3, 2, 1, 0};
    b.boundary_global = {4, 13, 12, 11, 0};
  } else {
    b.boundary = {0, 1, 2, 3, 4};
    b.boundary_global = {4, 21, 22, 23, 0};
  }
  b.edge_seam = {-1, -1, -1, -1, kSeam};
  b.mirror_of = 2;
  b.mirrored = mirrored;
  return b;
}

PatternOptions options() {
  PatternOptions o;
  o.scale = 0.25;  // about 0.9 x 0.6 m
  o.units = LengthUnit::m;
  o.allowance_mm = 10;
  o.warp_shrink_percent = 3;  // unequal compensation: only a mirrored warp keeps the two congruent
  o.weft_shrink_percent = 1;
  return o;
}

const Pattern& by_name(const PatternsResult& r, const std::string& name) {
  for (const Pattern& p : r.patterns)
    if (p.name == name) return p;
  throw std::runtime_error("no part " + name);
}

std::vector<double> sorted_edges(const std::vector<Vec2>& poly) {
  std::vector<double> e;
  for (std::size_t i = 0; i < poly.size(); ++i) e.push_back((poly[(i + 1) % poly.size()] - poly[i]).norm());
  std::sort(e.begin(), e.end());
  return e;
}

/// The two outlines are mirror images of each other on the roll (areas,
/// sorted edge lengths within 1e-6 relative), reflected across the warp
/// (y -> -y, or x -> -x after a half-turn of one of them): the warp runs in
/// corresponding directions. b_of_a[j] = the vertex of a that b's vertex j images.
void expect_mirrored_on_roll(const std::vector<Vec2>& a, const std::vector<Vec2>& b, const std::vector<int>& b_of_a) {
  const double area = polygon_area(a);
  ASSERT_GT(area, 0);
  EXPECT_NEAR(polygon_area(b), area, 1e-6 * area);
  const std::vector<double> ea = sorted_edges(a), eb = sorted_edges(b);
  ASSERT_EQ(ea.size(), eb.size());
  for (std::size_t i = 0; i < ea.size(); ++i) EXPECT_NEAR(eb[i], ea[i], 1e-6 * ea.back()) << "edge " << i;
  ASSERT_EQ(b_of_a.size(), b.size());
  const Vec2 ca = polygon_centroid(a), cb = polygon_centroid(b);
  double best = 1e300;
  for (const Eigen::Matrix2d& t : {Eigen::Matrix2d(Vec2(1, -1).asDiagonal()), Eigen::Matrix2d(Vec2(-1, 1).asDiagonal())}) {
    double worst = 0;
    for (std::size_t j = 0; j < b.size(); ++j)
      worst = std::max(worst, (t * (a[b_of_a[j]] - ca) - (b[j] - cb)).norm());
    best = std::min(best, worst);
  }
  EXPECT_LT(best, 1e-6 * std::sqrt(area)) << "not reflected across the warp";
}

std::string what_of(const std::vector<PatternPiece>& pieces) {
  try {
    make_patterns(pieces, options());
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Mirrored, CountsFieldsAndLabels) {
  const PatternsResult r = make_patterns({piece_a(), piece_b(true)}, options());
  ASSERT_EQ(r.patterns.size(), 2u);
  EXPECT_EQ(r.num_patterns, 2);
  EXPECT_EQ(r.num_distinct, 1);
  EXPECT_EQ(r.num_seams, 1);
  const Pattern& a = r.patterns[0];
  const Pattern& b = r.patterns[1];
  EXPECT_EQ(a.name, "P2");
  EXPECT_EQ(b.name, "P5");
  EXPECT_EQ(a.mirror_of, -1);
  EXPECT_FALSE(a.mirrored);
  EXPECT_EQ(a.copies, 2);
  EXPECT_EQ(b.mirror_of, 2);
  EXPECT_TRUE(b.mirrored);
  EXPECT_EQ(b.mirror_panel, 0);
  EXPECT_EQ(b.copies, 1);
  ASSERT_FALSE(a.labels.empty());
  ASSERT_FALSE(b.labels.empty());
  EXPECT_EQ(a.labels[0].text, "P2 x2");
  EXPECT_EQ(b.labels[0].text, "P5 = P2 mirrored");
  EXPECT_EQ(a.labels[0].seam, -1);
  // Seam labels unchanged.
  ASSERT_EQ(a.labels.size(), 2u);
  ASSERT_EQ(b.labels.size(), 2u);
  EXPECT_EQ(a.labels[1].text, "S7 (P5)");
  EXPECT_EQ(b.labels[1].text, "S7 (P2)");
  for (const Pattern* p : {&a, &b}) {
    const PatternLabel& l = p->labels[0];
    EXPECT_TRUE(point_in_polygon(l.position, p->sew)) << l.text;
    // The longer label is kept about within the pattern (0.6 em per character).
    EXPECT_LE(0.6 * l.height_mm * static_cast<double>(l.text.size()),
              1.8 * distance_to_boundary(l.position, p->sew) + 1e-9) << l.text;
  }
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();

  // Without the mark: two patterns of their own, plain labels.
  PatternPiece plain = piece_b(true);
  plain.mirror_of = -1;
  plain.mirrored = false;
  const PatternsResult q = make_patterns({piece_a(), plain}, options());
  EXPECT_EQ(q.num_distinct, 2);
  EXPECT_EQ(q.patterns[0].labels[0].text, "P2");
  EXPECT_EQ(q.patterns[1].labels[0].text, "P5");
  EXPECT_EQ(q.patterns[0].copies, 1);
  EXPECT_EQ(q.patterns[0].labels[0].height_mm, a.labels[0].height_mm) << "\"P2 x2\" fits as \"P2\" does";
}

TEST(Mirrored, NestedOutlinesAreMirrorImagesWithMirroredWarp) {
  for (PatternOrientation mode : {PatternOrientation::min_area_rect, PatternOrientation::principal_axes}) {
    PatternOptions o = options();
    o.orientation = mode;
    // Input order must not matter: the image before its representative too.
    for (bool image_first : {false, true}) {
      const std::vector<PatternPiece> pieces =
          image_first ? std::vector<PatternPiece>{piece_b(true), piece_a()} : std::vector<PatternPiece>{piece_a(), piece_b(true)};
      const PatternsResult r = make_patterns(pieces, o);
      const Pattern& a = by_name(r, "P2");
      const Pattern& b = by_name(r, "P5");
      const double wa = a.warp_angle, wb = b.warp_angle;
      EXPECT_GT(std::abs(std::remainder(2 * wa, std::numbers::pi)), 0.05)
          << "the test needs a warp angle that differs from its mirror";
      EXPECT_NEAR(std::remainder(wb - (std::numbers::pi - wa), std::numbers::pi), 0.0, 1e-12)
          << "B's warp is not the mirror of A's: " << wa << " vs " << wb;
      // B's boundary vertex j is the image of A's boundary vertex 4 - j.
      expect_mirrored_on_roll(a.sew, b.sew, {4, 3, 2, 1, 0});
      EXPECT_NEAR(b.cut_area_mm2, a.cut_area_mm2, 1e-5 * a.cut_area_mm2);
      EXPECT_EQ(a.copies, 2);
      EXPECT_EQ(b.labels[0].text, "P5 = P2 mirrored");
    }
  }
}

TEST(Mirrored, GivenWarpAngles) {
  // The representative's given angle is mirrored onto an image without one.
  PatternPiece a = piece_a();
  a.warp_angle = 0.3;
  PatternsResult r = make_patterns({a, piece_b(true)}, options());
  EXPECT_NEAR(r.patterns[0].warp_angle, 0.3, 1e-15);
  EXPECT_NEAR(std::remainder(r.patterns[1].warp_angle - (std::numbers::pi - 0.3), std::numbers::pi), 0.0, 1e-12);
  expect_mirrored_on_roll(r.patterns[0].sew, r.patterns[1].sew, {4, 3, 2, 1, 0});
  // The image's own angle wins.
  PatternPiece b = piece_b(true);
  b.warp_angle = 1.0;
  r = make_patterns({a, b}, options());
  EXPECT_NEAR(r.patterns[1].warp_angle, 1.0, 1e-15);
  EXPECT_EQ(r.patterns[1].labels[0].text, "P5 = P2 mirrored");
}

TEST(Mirrored, CongruentCopy) {
  const PatternsResult r = make_patterns({piece_a(), piece_b(false)}, options());
  EXPECT_EQ(r.num_distinct, 1);
  const Pattern& a = r.patterns[0];
  const Pattern& b = r.patterns[1];
  EXPECT_EQ(a.labels[0].text, "P2 x2");
  EXPECT_EQ(b.labels[0].text, "P5 = P2");
  EXPECT_FALSE(b.mirrored);
  EXPECT_EQ(b.mirror_of, 2);
  EXPECT_EQ(a.copies, 2);
  // Its own automatic choice: on the same uv, the same angle.
  EXPECT_NEAR(std::remainder(b.warp_angle - a.warp_angle, std::numbers::pi), 0.0, 1e-12);
  EXPECT_NEAR(b.sew_area_mm2, a.sew_area_mm2, 1e-9 * a.sew_area_mm2);
  EXPECT_EQ(sorted_edges(a.sew).size(), sorted_edges(b.sew).size());
}

TEST(Mirrored, ThreePiecesCountDistinct) {
  PatternPiece c = piece_a();
  c.id = 9;
  c.edge_seam.assign(5, -1);
  c.boundary_global.clear();
  PatternPiece d = piece_b(false);  // a copy of P2 as well
  d.id = 11;
  d.edge_seam.assign(5, -1);
  d.boundary_global.clear();
  const PatternsResult r = make_patterns({piece_a(), piece_b(true), c, d}, options());
  EXPECT_EQ(r.num_patterns, 4);
  EXPECT_EQ(r.num_distinct, 2);
  EXPECT_EQ(by_name(r, "P2").copies, 3);
  EXPECT_EQ(by_name(r, "P2").labels[0].text, "P2 x3");
  EXPECT_EQ(by_name(r, "P9").labels[0].text, "P9");
  EXPECT_EQ(by_name(r, "P11").labels[0].text, "P11 = P2");
}

TEST(Mirrored, InvalidMirrorOfThrowsNamingThePiece) {
  PatternPiece b = piece_b(true);
  b.mirror_of = 5;
  std::string m = what_of({piece_a(), b});
  EXPECT_NE(m.find("piece P5"), std::string::npos) << m;
  EXPECT_NE(m.find("names the piece itself"), std::string::npos) << m;

  b.mirror_of = 3;
  m = what_of({piece_a(), b});
  EXPECT_NE(m.find("piece P5: mirror_of = 3 names no piece"), std::string::npos) << m;

  b.mirror_of = -7;
  m = what_of({piece_a(), b});
  EXPECT_NE(m.find("piece P5: mirror_of = -7 names no piece"), std::string::npos) << m;

  // A chain: P9 names P5, which is itself the image of P2.
  PatternPiece c = piece_a();
  c.id = 9;
  c.edge_seam.assign(5, -1);
  c.boundary_global.clear();
  c.mirror_of = 5;
  m = what_of({piece_a(), piece_b(true), c});
  EXPECT_NE(m.find("piece P9: mirror_of = 5, but P5 is itself the image of P2"), std::string::npos) << m;

  PatternPiece d = piece_b(true);
  d.mirror_of = -1;
  m = what_of({piece_a(), d});
  EXPECT_NE(m.find("piece P5: mirrored is set but mirror_of is -1"), std::string::npos) << m;

  EXPECT_THROW(make_patterns({piece_a(), b}, options()), InvalidInputError);
}

TEST(Mirrored, PanelsOfAnImageRepeatTheRepresentativesPanels) {
  PatternOptions o = options();
  o.nesting.roll_width_mm = 300;  // both patterns (about 0.9 x 0.6 m) split into cloth panels
  const PatternsResult r = make_patterns({piece_a(), piece_b(true)}, o);
  EXPECT_EQ(r.num_split, 2);
  EXPECT_EQ(r.num_distinct, 1);
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("differently"), std::string::npos) << w;
  std::vector<const Pattern*> reps, images;
  for (const Pattern& p : r.patterns) (p.id == 2 ? reps : images).push_back(&p);
  ASSERT_GE(reps.size(), 2u);
  ASSERT_EQ(images.size(), reps.size());
  std::set<int> repeated;
  for (const Pattern* p : images) {
    EXPECT_EQ(p->mirror_of, 2);
    EXPECT_TRUE(p->mirrored);
    ASSERT_GE(p->mirror_panel, 1) << p->name;
    EXPECT_TRUE(repeated.insert(p->mirror_panel).second) << "two panels repeat P2." << p->mirror_panel;
    const Pattern& src = by_name(r, "P2." + std::to_string(p->mirror_panel));
    EXPECT_EQ(p->labels[0].text, p->name + " = " + src.name + " mirrored");
    EXPECT_NEAR(p->sew_area_mm2, src.sew_area_mm2, 1e-6 * src.sew_area_mm2) << p->name;
    const std::vector<double> ea = sorted_edges(src.sew), eb = sorted_edges(p->sew);
    ASSERT_EQ(ea.size(), eb.size()) << p->name;
    for (std::size_t i = 0; i < ea.size(); ++i) EXPECT_NEAR(eb[i], ea[i], 1e-6 * ea.back()) << p->name;
  }
  for (const Pattern* p : reps) {
    EXPECT_EQ(p->copies, 2) << p->name;
    EXPECT_EQ(p->labels[0].text, p->name + " x2");
    EXPECT_EQ(p->mirror_of, -1);
  }
  // Reflected across the warp on the roll: the same extents along and across it.
  for (const Pattern* p : images) {
    const Pattern& src = by_name(r, "P2." + std::to_string(p->mirror_panel));
    Vec2 lo, hi, slo, shi;
    polygon_bounds(p->sew, lo, hi);
    polygon_bounds(src.sew, slo, shi);
    EXPECT_NEAR((hi - lo).x(), (shi - slo).x(), 1e-6 * (shi - slo).x()) << p->name;
    EXPECT_NEAR((hi - lo).y(), (shi - slo).y(), 1e-6 * (shi - slo).x()) << p->name;
  }
}

namespace {
struct TextReader : DL_CreationAdapter {
  std::vector<std::string> texts;
  void addText(const DL_TextData& d) override { texts.push_back(d.text); }
};
}  // namespace

TEST(Mirrored, ExportsCarryTheLabels) {
  const PatternsResult r = make_patterns({piece_a(), piece_b(true)}, options());
  const std::string svg = patterns_svg(r);
  EXPECT_NE(svg.find("<path id=\"cut-P5\" data-mirror-of=\"2\" data-mirrored=\"true\" d=\""), std::string::npos);
  EXPECT_NE(svg.find("<path id=\"sew-P5\" data-mirror-of=\"2\" data-mirrored=\"true\" d=\""), std::string::npos);
  EXPECT_NE(svg.find("<path id=\"cut-P2\" data-copies=\"2\" d=\""), std::string::npos);
  EXPECT_NE(svg.find(">P5 = P2 mirrored</text>"), std::string::npos);
  EXPECT_NE(svg.find(">P2 x2</text>"), std::string::npos);

  const fs::path dir = fs::temp_directory_path() / ("velum_mirrored_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string dxf_path = (dir / "patterns.dxf").string();
  write_patterns_dxf(r, dxf_path);
  TextReader reader;
  DL_Dxf dxf;
  ASSERT_TRUE(dxf.in(dxf_path, &reader));
  EXPECT_NE(std::find(reader.texts.begin(), reader.texts.end(), "P5 = P2 mirrored"), reader.texts.end());
  EXPECT_NE(std::find(reader.texts.begin(), reader.texts.end(), "P2 x2"), reader.texts.end());
  EXPECT_EQ(write_patterns_pdf(r, (dir / "patterns.pdf").string()), 1);
  fs::remove_all(dir);
}
TEST(Mirrored, TiedOrientationIsMirroredNotChosenAgain) {
  // A tilted rhombus (60 degrees): its minimal rectangles along either edge
  // direction tie, and the choice on the reflected outline alone would take
  // the other edge (60 degrees off the mirror of the representative's warp).
  const double tilt = 0.3;
  const Vec2 q[4] = {{0, 0}, {2, 0}, {3, std::sqrt(3.0)}, {1, std::sqrt(3.0)}};
  PatternPiece a;
  a.id = 2;
  a.uv.resize(4, 2);
  for (int i = 0; i < 4; ++i)
    a.uv.row(i) << std::cos(tilt) * q[i].x() - std::sin(tilt) * q[i].y(),
        std::sin(tilt) * q[i].x() + std::cos(tilt) * q[i].y();
  a.boundary = {0, 1, 2, 3};
  a.edge_seam.assign(4, -1);
  PatternPiece b = a;
  b.id = 5;
  b.uv.col(0) = -b.uv.col(0);
  b.boundary = {3, 2, 1, 0};
  b.mirror_of = 2;
  b.mirrored = true;
  const PatternsResult r = make_patterns({a, b}, options());
  const double wa = r.patterns[0].warp_angle, wb = r.patterns[1].warp_angle;
  EXPECT_NEAR(std::remainder(wb - (std::numbers::pi - wa), std::numbers::pi), 0.0, 1e-12) << wa << " vs " << wb;
  expect_mirrored_on_roll(r.patterns[0].sew, r.patterns[1].sew, {3, 2, 1, 0});
}
