// Cloth panels: patterns wider than the roll split along the warp.
#include <gtest/gtest.h>

#include <clipper.hpp>

#include <Eigen/LU>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "fabricate/layout_check.hpp"
#include "fabricate/pieces.hpp"
#include "velum/core/errors.hpp"
#include "velum/fabricate/patterns.hpp"

using namespace velum;
using velum::test::TestPieces;

namespace {

/// One piece: a flat w x h grid (model units = m at scale 1).
TestPieces rectangle(double w, double h, int nx, int ny) {
  const TriMesh m = make_grid(nx, ny, w, h);
  return test::cut_into_pieces(m, std::vector<int>(m.num_faces(), 0), m.V.leftCols(2));
}

/// A flat w x h grid (centred) cut into a non-convex piece and the rest:
/// "L": the L of three quadrants and the upper right quadrant;
/// "U": a U (the grid less a slot |x| < slot/2, y > 0) and the slot.
TestPieces non_convex(const std::string& shape, double w = 5.0, double h = 4.0, int nx = 10, int ny = 8,
                      double slot = 2.0) {
  const TriMesh m = make_grid(nx, ny, w, h);
  std::vector<int> label(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3;
    label[f] = shape == "L" ? (c.x() > 0 && c.y() > 0) : (std::abs(c.x()) < 0.5 * slot && c.y() > 0);
  }
  return test::cut_into_pieces(m, label, m.V.leftCols(2));
}

/// Roll point back to the piece's uv.
Vec2 to_uv(const Pattern& p, const Vec2& x) { return p.linear.inverse() * (x - p.offset); }
/// Roll point back to the frame before nesting (warp along x), where the panels were cut.
Vec2 unplaced(const Pattern& p, const Vec2& x) {
  const double c = std::cos(p.roll_rotation), s = std::sin(p.roll_rotation);
  const Vec2 d = x - p.offset;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

constexpr double kFine = 1e6;  // Clipper units per mm here (1 nm): rounding far below 1e-6 of the areas
ClipperLib::Path fine(const std::vector<Vec2>& poly) {
  ClipperLib::Path p;
  for (const Vec2& v : poly) p.emplace_back(std::llround(v.x() * kFine), std::llround(v.y() * kFine));
  if (!ClipperLib::Orientation(p)) ClipperLib::ReversePath(p);
  return p;
}
double area_mm2(const ClipperLib::Paths& paths) {
  double a = 0;
  for (const auto& p : paths) a += ClipperLib::Area(p);
  return a / (kFine * kFine);
}

/// Union area of the panels' sewing lines and its xor with the piece's own
/// outline, both in uv scaled to mm (the panels mapped back through their own
/// placement, so this also checks linear/offset).
std::pair<double, double> union_and_xor(const std::vector<const Pattern*>& panels, const PatternPiece& piece,
                                        double to_mm) {
  ClipperLib::Paths parts, outline;
  for (const Pattern* p : panels) {
    std::vector<Vec2> uv;
    for (const Vec2& x : p->sew) uv.push_back(to_mm * to_uv(*p, x));
    parts.push_back(fine(uv));
  }
  std::vector<Vec2> own;
  for (int v : piece.boundary) own.push_back(to_mm * Vec2(piece.uv.row(v).transpose()));
  outline.push_back(fine(own));
  ClipperLib::Paths u, x;
  ClipperLib::Clipper c;
  c.AddPaths(parts, ClipperLib::ptSubject, true);
  c.Execute(ClipperLib::ctUnion, u, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  ClipperLib::Clipper d;
  d.AddPaths(u, ClipperLib::ptSubject, true);
  d.AddPaths(outline, ClipperLib::ptClip, true);
  d.Execute(ClipperLib::ctXor, x, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return {area_mm2(u), std::abs(area_mm2(x))};
}

std::vector<std::vector<Vec2>> placed_cuts(const PatternsResult& r) {
  std::vector<std::vector<Vec2>> out;
  for (const Pattern& p : r.patterns) out.push_back(p.cut);
  return out;
}

/// The checks every split must pass: panels tile their pattern, all parts on
/// the roll without overlap, marks of both kinds in equal numbers and at the
/// same uv points on both sides of their seam, labels inside.
void expect_sound_panels(const PatternsResult& r, const TestPieces& tp, const PatternOptions& o) {
  const double to_mm = o.scale * 1000.0;
  EXPECT_EQ(r.num_patterns, static_cast<int>(tp.pieces.size()));
  int panels = 0;
  for (std::size_t k = 0; k < tp.pieces.size(); ++k) {
    std::vector<const Pattern*> mine;
    for (const Pattern& p : r.patterns)
      if (p.piece == static_cast<int>(k)) mine.push_back(&p);
    ASSERT_FALSE(mine.empty());
    const double expected = tp.uv_area[k] * to_mm * to_mm;
    const auto [uni, xr] = union_and_xor(mine, tp.pieces[k], to_mm);
    EXPECT_NEAR(uni, expected, 1e-6 * expected) << "P" << tp.pieces[k].id;
    EXPECT_LT(xr, 1e-6 * expected) << "P" << tp.pieces[k].id;
    double sum = 0;
    for (const Pattern* p : mine) sum += p->sew_area_mm2;
    EXPECT_NEAR(sum, expected, 1e-6 * expected) << "panels do not overlap each other";
    if (mine.size() > 1) {
      panels += static_cast<int>(mine.size());
      for (std::size_t i = 0; i < mine.size(); ++i) {
        const Pattern& p = *mine[i];
        EXPECT_EQ(p.panel, static_cast<int>(i) + 1);
        EXPECT_EQ(p.num_panels, static_cast<int>(mine.size()));
        EXPECT_EQ(p.name, "P" + std::to_string(p.id) + "." + std::to_string(p.panel));
        EXPECT_FALSE(p.panel_seams.empty()) << p.name;
      }
    } else {
      EXPECT_EQ(mine[0]->panel, 0);
    }
  }
  EXPECT_EQ(r.num_panels, panels);
  test::expect_valid_layout(placed_cuts(r), o.nesting.roll_width_mm, o.nesting.spacing_mm, r.roll_length_mm);
  EXPECT_EQ(r.roll_width_mm, o.nesting.roll_width_mm) << "no wider sheet";

  // Seams between patches: per seam, the same notches (by index, at the same
  // uv point: the grids are flat) on the panels of both patterns.
  std::map<std::pair<int, int>, std::vector<Vec2>> notch_uv;  // (seam, index)
  std::map<int, std::map<int, int>> notches_of;                // seam -> pattern id -> count
  std::map<int, std::map<int, int>> side_marks;                // seam -> pattern id -> sum of SeamSide::num_marks
  int total = 0;
  // Panel seams: per seam, marks on the lower and the upper panel.
  std::map<std::pair<int, int>, std::vector<Vec2>> panel_uv;
  std::map<int, std::map<int, int>> panel_notches;  // panel seam -> panel -> count
  for (const Pattern& p : r.patterns) {
    for (const MarkSegment& m : p.marks) {
      if (m.kind == MarkSegment::Kind::notch) {
        notch_uv[{m.seam, m.index}].push_back(to_uv(p, m.a));
        ++notches_of[m.seam][p.id];
      } else if (m.kind == MarkSegment::Kind::panel) {
        ASSERT_GE(m.seam, 0);
        ASSERT_LT(m.seam, static_cast<int>(r.panel_seams.size()));
        panel_uv[{m.seam, m.index}].push_back(to_uv(p, m.a));
        ++panel_notches[m.seam][p.panel];
        // Into the overlap, out of the sewing line.
        EXPECT_FALSE(point_in_polygon(m.b, p.sew)) << p.name;
        EXPECT_TRUE(point_in_polygon(m.b, p.cut)) << p.name;
      }
    }
    for (const SeamSide& s : p.seams) side_marks[s.seam][p.id] += s.num_marks, total += s.num_marks;
    for (const SeamSide& s : p.panel_seams) {
      EXPECT_EQ(s.partner, p.id);
      EXPECT_EQ(s.num_marks, r.panel_seams[s.seam].num_marks);
    }
    ASSERT_FALSE(p.labels.empty());
    EXPECT_EQ(p.labels[0].text, p.name);
    EXPECT_TRUE(point_in_polygon(p.labels[0].position, p.sew)) << p.name;
  }
  EXPECT_EQ(total, r.num_marks);
  EXPECT_EQ(static_cast<int>(notches_of.size()), tp.num_seams);
  for (const auto& [seam, per] : notches_of) {
    ASSERT_EQ(per.size(), 2u) << "seam " << seam;
    EXPECT_EQ(per.begin()->second, std::next(per.begin())->second) << "seam " << seam;
    EXPECT_EQ(side_marks[seam], per) << "seam " << seam;
  }
  for (const auto& [key, pts] : notch_uv) {
    ASSERT_EQ(pts.size(), 2u) << "seam " << key.first << " notch " << key.second;
    EXPECT_LT((pts[0] - pts[1]).norm(), 1e-9);
  }
  int panel_total = 0;
  for (int s = 0; s < static_cast<int>(r.panel_seams.size()); ++s) {
    const PanelSeam& ps = r.panel_seams[s];
    EXPECT_GT(ps.length_mm, 0);
    EXPECT_EQ(ps.num_marks, std::max(1, static_cast<int>(std::ceil(ps.length_mm / o.mark_spacing_mm - 1e-9))) - 1);
    EXPECT_EQ(panel_notches[s][ps.lower], ps.num_marks) << ps.name;
    EXPECT_EQ(panel_notches[s][ps.upper], ps.num_marks) << ps.name;
    panel_total += 2 * ps.num_marks;
  }
  EXPECT_EQ(panel_total, r.num_panel_marks);
  for (const auto& [key, pts] : panel_uv) {
    ASSERT_EQ(pts.size(), 2u) << "panel seam " << key.first << " notch " << key.second;
    EXPECT_LT((pts[0] - pts[1]).norm(), 1e-9);
  }
}

}  // namespace

TEST(Panels, WideRectangleBecomesEqualStripsWithWeldOverlap) {
  const TestPieces tp = rectangle(5.0, 3.0, 10, 6);  // 5 m x 3 m, free edges only
  PatternOptions o;
  o.allowance_mm = 10;
  o.panel_overlap_mm = 25;
  const PatternsResult r = make_patterns(tp.pieces, o);
  // Bands of at most 1500 - 5 - 2 x 25 = 1445 mm: three equal strips of 1000 mm.
  ASSERT_EQ(r.patterns.size(), 3u);
  EXPECT_EQ(r.num_split, 1);
  EXPECT_EQ(r.num_panels, 3);
  ASSERT_EQ(r.panel_seams.size(), 2u);
  EXPECT_EQ(r.panel_overlap_mm, 25);
  double last_y = -1e300;
  for (const Pattern& p : r.patterns) {
    Vec2 lo, hi, clo, chi;
    polygon_bounds(p.sew, lo, hi);
    polygon_bounds(p.cut, clo, chi);
    EXPECT_NEAR(hi.x() - lo.x(), 5000.0, 1e-9) << p.name;  // the strips run along the warp
    EXPECT_NEAR(hi.y() - lo.y(), 1000.0, 1e-9) << p.name;
    EXPECT_NEAR(chi.x() - clo.x(), 5020.0, 1e-3) << p.name;
    const bool middle = p.panel == 2;
    // Overlap 25 at each panel seam, hem 10 at the roll's ends; mitred 25 x 10
    // where a seam meets a hem, round 10 mm corners between hems.
    EXPECT_NEAR(chi.y() - clo.y(), middle ? 1050.0 : 1035.0, 1e-3) << p.name;
    const double grown = middle ? 2 * 5000 * 25 + 2 * 1000 * 10 + 4 * 25 * 10
                                : 5000 * (25 + 10) + 2 * 1000 * 10 + 2 * 25 * 10 + 0.5 * std::numbers::pi * 100;
    EXPECT_NEAR(p.cut_area_mm2 - p.sew_area_mm2, grown, 1.0) << p.name;
    EXPECT_EQ(p.panel_seams.size(), middle ? 2u : 1u) << p.name;
    const double y = unplaced(p, polygon_centroid(p.sew)).y();
    EXPECT_GT(y, last_y + 999) << "panels numbered by y";
    last_y = y;
  }
  for (const PanelSeam& ps : r.panel_seams) {
    EXPECT_NEAR(ps.length_mm, 5000.0, 1e-9);
    EXPECT_EQ(ps.num_marks, 9);  // 10 intervals of 500 mm
    EXPECT_EQ(ps.upper, ps.lower + 1);
  }
  EXPECT_EQ(r.num_panel_marks, 2 * 2 * 9);
  expect_sound_panels(r, tp, o);
}

TEST(Panels, NonConvexPatternsGiveSeveralPanelsPerBand) {
  for (const std::string shape : {"L", "U"}) {
    SCOPED_TRACE(shape);
    const TestPieces tp = non_convex(shape);
    ASSERT_EQ(tp.pieces.size(), 2u);
    PatternOptions o;
    o.allowance_mm = 15;
    o.hem_mm = 30;  // mitres where seams meet hems
    o.mark_spacing_mm = 300;
    const PatternsResult r = make_patterns(tp.pieces, o);
    EXPECT_EQ(r.num_split, 2) << "both pieces are wider than the roll";
    expect_sound_panels(r, tp, o);
    // Band height: at most 1500 - 5 - 2 x 30.
    for (const Pattern& p : r.patterns) {
      Vec2 lo, hi;
      polygon_bounds(p.sew, lo, hi);
      EXPECT_LE(hi.y() - lo.y(), 1435.0) << p.name;
    }
    // The U's arms: two panels of the same pattern side by side in one band.
    int side_by_side = 0;
    for (const Pattern& p : r.patterns)
      for (const Pattern& q : r.patterns) {
        if (p.piece != 0 || q.piece != 0 || p.panel >= q.panel) continue;
        Vec2 plo, phi, qlo, qhi, a, b;
        polygon_bounds(p.sew, a, b);
        plo = unplaced(p, a), phi = unplaced(p, b);
        polygon_bounds(q.sew, a, b);
        qlo = unplaced(q, a), qhi = unplaced(q, b);
        const double y0 = std::max(std::min(plo.y(), phi.y()), std::min(qlo.y(), qhi.y()));
        const double y1 = std::min(std::max(plo.y(), phi.y()), std::max(qlo.y(), qhi.y()));
        side_by_side += y1 - y0 > 100;
      }
    if (shape == "U") {
      EXPECT_GE(side_by_side, 1);
    }
    // 4 m high, bands of at most 1435 mm: three of 1333 mm, cut at y = -667
    // (across the whole 5 m) and y = +667 (across the L's 2.5 m arm, the U's
    // two 1.5 m arms).
    std::vector<double> lengths;
    for (const PanelSeam& ps : r.panel_seams)
      if (ps.patch == tp.pieces[0].id) lengths.push_back(ps.length_mm);
    std::sort(lengths.begin(), lengths.end());
    const std::vector<double> expected = shape == "L" ? std::vector<double>{2500, 5000} : std::vector<double>{1500, 1500, 5000};
    ASSERT_EQ(lengths.size(), expected.size());
    for (std::size_t i = 0; i < lengths.size(); ++i) EXPECT_NEAR(lengths[i], expected[i], 1e-6);
    EXPECT_EQ(r.patterns[0].num_panels, shape == "L" ? 3 : 4);
  }
}

TEST(Panels, NarrowPatternsAreNotSplit) {
  const TestPieces tp = test::grid_quadrants(8, 8, 2.0, 2.0);  // 1 m quadrants
  PatternOptions o;
  const PatternsResult r = make_patterns(tp.pieces, o);
  ASSERT_EQ(r.patterns.size(), 4u);
  EXPECT_EQ(r.num_split, 0);
  EXPECT_EQ(r.num_panels, 0);
  EXPECT_TRUE(r.panel_seams.empty());
  EXPECT_EQ(r.num_panel_marks, 0);
  o.panels = false;
  const PatternsResult whole = make_patterns(tp.pieces, o);
  for (std::size_t i = 0; i < r.patterns.size(); ++i) {
    EXPECT_EQ(r.patterns[i].panel, 0);
    EXPECT_EQ(r.patterns[i].name, "P" + std::to_string(r.patterns[i].id));
    EXPECT_TRUE(r.patterns[i].panel_seams.empty());
    EXPECT_EQ(r.patterns[i].cut, whole.patterns[i].cut);
  }
  // Wide patterns are kept whole with panels off only when the roll is wide enough.
  const TestPieces wide = rectangle(5.0, 3.0, 10, 6);
  EXPECT_THROW(make_patterns(wide.pieces, o), InvalidInputError);
  o.nesting.roll_width_mm = 3100;
  const PatternsResult one = make_patterns(wide.pieces, o);
  EXPECT_EQ(one.patterns.size(), 1u);
}

TEST(Panels, Deterministic) {
  const TestPieces tp = non_convex("U");
  PatternOptions o;
  o.warp_shrink_percent = 1;
  o.weft_shrink_percent = 0.5;
  const PatternsResult a = make_patterns(tp.pieces, o), b = make_patterns(tp.pieces, o);
  ASSERT_EQ(a.patterns.size(), b.patterns.size());
  EXPECT_EQ(a.roll_length_mm, b.roll_length_mm);
  for (std::size_t i = 0; i < a.patterns.size(); ++i) {
    EXPECT_EQ(a.patterns[i].name, b.patterns[i].name);
    EXPECT_EQ(a.patterns[i].cut, b.patterns[i].cut);
    EXPECT_EQ(a.patterns[i].sew, b.patterns[i].sew);
    ASSERT_EQ(a.patterns[i].marks.size(), b.patterns[i].marks.size());
    for (std::size_t j = 0; j < a.patterns[i].marks.size(); ++j) EXPECT_EQ(a.patterns[i].marks[j].a, b.patterns[i].marks[j].a);
  }
}

TEST(Panels, RollTooNarrowForAnyPanelIsAClearError) {
  const TestPieces tp = rectangle(5.0, 3.0, 10, 6);
  PatternOptions o;
  o.allowance_mm = 10;
  // 20 mm: less than 2 x 10 mm allowance + 5 mm spacing; 40 mm: 14.99 mm strips, 201 of them.
  for (auto [roll, why] : {std::pair{20.0, "cannot be split into panels"}, std::pair{40.0, "201 panels"}}) {
    o.nesting.roll_width_mm = roll;
    try {
      make_patterns(tp.pieces, o);
      ADD_FAILURE() << "no sensible panels on a " << roll << " mm roll";
    } catch (const InvalidInputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("P10"), std::string::npos) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
      EXPECT_EQ(what.find("does not fit across the roll"), std::string::npos) << "not the nesting's message: " << what;
    }
  }
  o = {};
  o.panel_overlap_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_patterns(tp.pieces, o), InvalidInputError);
}
