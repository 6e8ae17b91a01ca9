// PNG previews: decode, size, not blank; the layout's top view shows each
// patch in its colour in proportion to its projected area; the flat patterns
// in proportion to their flat areas; error and distortion colour maps on
// synthetic designs with known deviations and stretches.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "fixture.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/pattern_pieces.hpp"

using namespace velum;
using namespace velum::test;

namespace {

constexpr std::uint32_t kWhite = 0xFFFFFF;
constexpr std::uint32_t kRed = 0xD21414;

/// Pixels of each colour inside a rect.
std::map<std::uint32_t, long> histogram(const DecodedPng& img, const PixelRect& r) {
  std::map<std::uint32_t, long> h;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) ++h[img.at(x, y)];
  return h;
}

/// A flat 2 x 1 grid in two patches (x < 0: patch 0, x > 0: patch 1) with the
/// membrane equal to the target; the caller changes what it tests.
DesignResult two_patch_grid() {
  DesignResult r;
  r.target = make_grid(20, 10, 2.0, 1.0);
  r.membrane = r.target;
  r.bbox_diagonal = std::sqrt(5.0);
  r.layout.face_patch.resize(r.target.num_faces());
  for (int f = 0; f < r.target.num_faces(); ++f) {
    double cx = 0;
    for (int k = 0; k < 3; ++k) cx += r.target.V(r.target.F(f, k), 0) / 3;
    r.layout.face_patch[f] = cx < 0 ? 0 : 1;
  }
  r.summary.patches = 2;
  return r;
}

/// Flat maps of the two patches of two_patch_grid(): uv = xy * scale[patch].
void add_patterns(DesignResult& r, const double scale[2]) {
  for (int p = 0; p < 2; ++p) {
    PatchMap m;
    m.id = p;
    std::map<int, int> local;
    for (int f = 0; f < r.target.num_faces(); ++f)
      if (r.layout.face_patch[f] == p)
        for (int k = 0; k < 3; ++k) local.emplace(r.target.F(f, k), 0);
    for (auto& [g, l] : local) l = static_cast<int>(m.vertices.size()), m.vertices.push_back(g);
    for (int f = 0; f < r.target.num_faces(); ++f)
      if (r.layout.face_patch[f] == p) m.faces.push_back(f);
    m.F.resize(static_cast<int>(m.faces.size()), 3);
    for (int i = 0; i < static_cast<int>(m.faces.size()); ++i)
      for (int k = 0; k < 3; ++k) m.F(i, k) = local[r.target.F(m.faces[i], k)];
    m.uv.resize(static_cast<int>(m.vertices.size()), 2);
    for (int i = 0; i < static_cast<int>(m.vertices.size()); ++i)
      m.uv.row(i) = scale[p] * r.target.V.row(m.vertices[i]).head<2>();
    m.disk = m.bijective = true;
    r.patterns.push_back(std::move(m));
  }
}

}  // namespace

TEST(Preview, FilesDecodeWithTheExpectedSizeAndAreNotBlank) {
  const PreviewFrame fr = preview_frame();
  for (const char* name : {"preview-layout.png", "preview-error.png", "preview-distortion.png", "preview-smoothness.png",
                           "preview-patterns.png"}) {
    SCOPED_TRACE(name);
    const DecodedPng img = decode_png_file(report_dir() / name);
    ASSERT_TRUE(img.ok);
    EXPECT_EQ(img.width, 1600);
    EXPECT_EQ(img.height, 800);
    const auto all = histogram(img, {0, 0, img.width, img.height});
    EXPECT_GE(all.size(), 20u) << "distinct colours";
    // The drawing area is not just background: at least 10% of the panel(s) is covered.
    const bool single = std::string(name) == "preview-patterns.png";
    for (const PixelRect& r : single ? std::vector<PixelRect>{fr.single} : std::vector<PixelRect>{fr.three_quarter, fr.top}) {
      const auto h = histogram(img, r);
      const long total = long(r.x1 - r.x0) * (r.y1 - r.y0);
      const long bg = h.count(0xECEEF1) ? h.at(0xECEEF1) : 0;
      EXPECT_GT(total - bg, total / 10) << "panel at x " << r.x0;
      EXPECT_GE(h.size(), 5u);
    }
  }
}

TEST(Preview, LayoutTopViewShowsPatchColoursInProportionToProjectedArea) {
  const DesignResult& r = small_design();
  ASSERT_GE(r.summary.patches, 2);
  const DecodedPng img = decode_png_file(report_dir() / "preview-layout.png");
  ASSERT_TRUE(img.ok);
  const auto h = histogram(img, preview_frame().top);
  // Projected (xy) area of each patch on the membrane; the top view is unshaded.
  std::map<int, double> area;
  double total_area = 0;
  for (int f = 0; f < r.membrane.num_faces(); ++f) {
    const Eigen::RowVector3d a = r.membrane.V.row(r.membrane.F(f, 0)), b = r.membrane.V.row(r.membrane.F(f, 1)),
                             c = r.membrane.V.row(r.membrane.F(f, 2));
    const double ar = 0.5 * std::fabs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    area[r.layout.face_patch[f]] += ar;
    total_area += ar;
  }
  long total_px = 0;
  std::map<int, long> px;
  for (const auto& [p, a] : area) {
    const auto it = h.find(rgb_of(patch_color(p)));
    px[p] = it == h.end() ? 0 : it->second;
    total_px += px[p];
  }
  ASSERT_GT(total_px, 50000) << "the patches cover a good part of the top view";
  for (const auto& [p, a] : area) {
    SCOPED_TRACE("patch " + std::to_string(p));
    const double want = a / total_area, got = double(px[p]) / total_px;
    EXPECT_NEAR(got, want, 0.03) << px[p] << " pixels";
  }
  // Seams and anchors are drawn: dark pixels exist in the top view.
  long dark = 0;
  for (const auto& [c, n] : h)
    if (((c >> 16) & 255) < 60 && ((c >> 8) & 255) < 60 && (c & 255) < 60) dark += n;
  EXPECT_GT(dark, 200);
}

TEST(Preview, ThreeQuarterViewIsShaded) {
  // Lambert shading: the three-quarter view of the layout has many more
  // distinct colours than the unshaded top view's patch colours.
  const DecodedPng img = decode_png_file(report_dir() / "preview-layout.png");
  ASSERT_TRUE(img.ok);
  const auto h3 = histogram(img, preview_frame().three_quarter);
  long exact = 0, total = 0;
  for (int p = 0; p < small_design().summary.patches; ++p) {
    const auto it = h3.find(rgb_of(patch_color(p)));
    if (it != h3.end()) exact += it->second;
  }
  for (const auto& [c, n] : h3)
    if (c != 0xECEEF1) total += n;
  EXPECT_GT(h3.size(), 100u);
  EXPECT_LT(exact, total / 2) << "most surface pixels are shaded, not the flat patch colour";
}

TEST(Preview, PatternsShowEachPieceInProportionToItsFlatArea) {
  const DesignResult& r = small_design();
  const DecodedPng img = decode_png_file(report_dir() / "preview-patterns.png");
  ASSERT_TRUE(img.ok);
  const auto h = histogram(img, preview_frame().single);
  std::map<int, double> area;
  double total_area = 0;
  for (const PatchMap& p : r.patterns) {
    if (p.uv.rows() == 0) continue;
    double a = 0;
    for (int f = 0; f < p.F.rows(); ++f) {
      const Eigen::RowVector2d u = p.uv.row(p.F(f, 0)), v = p.uv.row(p.F(f, 1)), w = p.uv.row(p.F(f, 2));
      a += 0.5 * std::fabs((v - u).x() * (w - u).y() - (v - u).y() * (w - u).x());
    }
    area[p.id] = a;
    total_area += a;
  }
  ASSERT_GE(area.size(), 2u);
  long total_px = 0;
  std::map<int, long> px;
  for (const auto& [id, a] : area) {
    const auto it = h.find(rgb_of(patch_color(id)));
    px[id] = it == h.end() ? 0 : it->second;
    total_px += px[id];
  }
  ASSERT_GT(total_px, 50000);
  for (const auto& [id, a] : area) EXPECT_NEAR(double(px[id]) / total_px, a / total_area, 0.03) << "patch " << id;
}

TEST(Preview, NestedRollShowsEveryPiece) {
  const DesignResult& r = small_design();
  PatternOptions po;
  po.scale = 0.1;  // a 1:10 model: the dome's pieces fit across the 1.5 m roll
  const PatternsResult roll = make_patterns(pattern_pieces(r), po);
  ASSERT_FALSE(roll.patterns.empty());
  PreviewOptions o;
  o.width = 800;
  o.height = 400;
  const DecodedPng img = decode_png_bytes(encode_png(render_patterns_preview(r, o, &roll)));
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 800);
  const auto h = histogram(img, preview_frame(o).single);
  for (const Pattern& p : roll.patterns) {
    const auto it = h.find(rgb_of(patch_color(p.id)));
    EXPECT_TRUE(it != h.end() && it->second > 50) << "piece " << p.id;
  }
}

TEST(Preview, ErrorMapIsWhiteWhereTheMembraneFitsAndRedBeyondTheLimit) {
  DesignResult r = two_patch_grid();
  // Right half lifted by 6% of the diagonal (beyond red = 5%), left half exact.
  for (int v = 0; v < r.membrane.num_vertices(); ++v)
    if (r.membrane.V(v, 0) > 1e-9) r.membrane.V(v, 2) += 0.06 * r.bbox_diagonal;
  const Eigen::VectorXd e = vertex_deviation_pct(r);
  EXPECT_NEAR(e.maxCoeff(), 6.0, 1e-9);
  EXPECT_NEAR(e.minCoeff(), 0.0, 1e-12);
  PreviewOptions o;
  o.width = 800;
  o.height = 400;
  const DecodedPng img = decode_png_bytes(encode_png(render_error_preview(r, o)));
  ASSERT_TRUE(img.ok);
  const auto h = histogram(img, preview_frame(o).top);
  const long white = h.count(kWhite) ? h.at(kWhite) : 0, red = h.count(kRed) ? h.at(kRed) : 0;
  EXPECT_GT(white, 10000);
  EXPECT_GT(red, 10000);
  // Both halves are equal in area except the interpolated column (1/20 of the width).
  EXPECT_NEAR(double(red) / white, 0.9, 0.1);
}

TEST(Preview, DistortionMapAndStretchValues) {
  DesignResult r = two_patch_grid();
  const double scale[2] = {1.0, 1.0 / 1.02};
  add_patterns(r, scale);
  const Eigen::VectorXd d = face_stretch_pct(r);
  ASSERT_EQ(d.size(), r.membrane.num_faces());
  for (int f = 0; f < d.size(); ++f) EXPECT_NEAR(d[f], r.layout.face_patch[f] == 0 ? 0.0 : 2.0, 1e-9) << f;
  PreviewOptions o;
  o.width = 800;
  o.height = 400;
  const DecodedPng img = decode_png_bytes(encode_png(render_distortion_preview(r, o)));
  ASSERT_TRUE(img.ok);
  const auto h = histogram(img, preview_frame(o).top);
  const long white = h.count(kWhite) ? h.at(kWhite) : 0, red = h.count(kRed) ? h.at(kRed) : 0;
  EXPECT_GT(white, 10000);
  EXPECT_NEAR(double(red) / white, 1.0, 0.1);
  // A patch without a flat map is grey, not white.
  r.patterns[1].uv.resize(0, 2);
  const Eigen::VectorXd d2 = face_stretch_pct(r);
  for (int f = 0; f < d2.size(); ++f) {
    if (r.layout.face_patch[f] == 1) {
      EXPECT_TRUE(std::isnan(d2[f])) << f;
    }
  }
  EXPECT_EQ(heat_color(std::nan("")), 0xB4B4B4u);
}

TEST(Preview, StretchOfTheRealDesignMatchesTheSummary) {
  const DesignResult& r = small_design();
  const Eigen::VectorXd d = face_stretch_pct(r);
  double mx = 0, sum = 0;
  int n = 0;
  for (int f = 0; f < d.size(); ++f)
    if (!std::isnan(d[f])) mx = std::max(mx, d[f]), sum += d[f], ++n;
  ASSERT_GT(n, 0);
  EXPECT_NEAR(mx, r.summary.max_distortion_pct, 1e-6 + 1e-6 * mx);
  EXPECT_NEAR(sum / n, r.summary.avg_distortion_pct, 1e-6 + 1e-6 * mx);
}

TEST(Preview, HeatColourRunsFromWhiteToRed) {
  EXPECT_EQ(heat_color(0), kWhite);
  EXPECT_EQ(heat_color(1), kRed);
  EXPECT_EQ(heat_color(7), kRed);
  EXPECT_EQ(heat_color(-1), kWhite);
  std::uint32_t prev = heat_color(0);
  for (int i = 1; i <= 100; ++i) {
    const std::uint32_t c = heat_color(i / 100.0);
    EXPECT_LE((c >> 8) & 255, (prev >> 8) & 255) << i;  // green falls
    EXPECT_LE(c & 255, prev & 255) << i;                // blue falls
    prev = c;
  }
}

TEST(Preview, PngRoundTripIsExact) {
  RgbImage img;
  img.width = 67;
  img.height = 31;
  img.pixels.resize(67 * 31);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<std::uint32_t>((i * 2654435761u) & 0xFFFFFF);
  const DecodedPng back = decode_png_bytes(encode_png(img));
  ASSERT_TRUE(back.ok);
  ASSERT_EQ(back.width, 67);
  ASSERT_EQ(back.height, 31);
  EXPECT_EQ(back.pixels, img.pixels);
}

TEST(Preview, RejectsBadOptionsAndMismatchedResults) {
  const DesignResult& r = small_design();
  PreviewOptions o;
  o.width = 10;
  EXPECT_THROW(render_layout_preview(r, o), InvalidInputError);
  o = {};
  o.supersample = 9;
  EXPECT_THROW(render_error_preview(r, o), InvalidInputError);
  DesignResult bad = two_patch_grid();
  bad.membrane.V.conservativeResize(bad.membrane.V.rows() - 1, 3);
  EXPECT_THROW(render_layout_preview(bad), InvalidInputError);
  EXPECT_THROW(vertex_deviation_pct(bad), InvalidInputError);
  RgbImage empty;
  EXPECT_THROW(encode_png(empty), InvalidInputError);
}

TEST(Preview, SameInputGivesTheSameBytes) {
  const DesignResult& r = small_design();
  PreviewOptions o;
  o.width = 400;
  o.height = 200;
  EXPECT_EQ(encode_png(render_layout_preview(r, o)), encode_png(render_layout_preview(r, o)));
}

namespace {

// The smoothness map is zero where the membrane bends as the target does and
// picks out a crumpled spot: vertex noise of a third of an edge around one vertex.
TEST(Preview, SmoothnessMapShowsOnlyTheCrumpledSpot) {
  DesignResult r = small_design();
  r.membrane = r.target;
  EXPECT_LT(face_extra_bend_deg(r).maxCoeff(), 1e-9);
  const Topology t = build_topology(r.target);
  const Eigen::MatrixX3d N = vertex_normals(r.target);
  const double h = mean_edge_length(r.target, t);
  const Eigen::RowVector3d lo = r.target.V.row(r.target.F(0, 0));
  const double reach = 0.15 * bbox_diagonal(r.target.V);
  int moved = 0;
  for (int v = 0; v < r.target.num_vertices(); ++v)
    if ((r.target.V.row(v).head<2>() - lo.head<2>()).norm() < reach) {
      r.membrane.V.row(v) += (v % 2 ? h / 3 : -h / 3) * N.row(v);
      ++moved;
    }
  ASSERT_GT(moved, 5);
  const Eigen::VectorXd b = face_extra_bend_deg(r);
  int hot = 0, hot_far = 0;
  for (int f = 0; f < b.size(); ++f) {
    if (b[f] < 10) continue;
    ++hot;
    const Eigen::RowVector3d c = r.target.V.row(r.target.F(f, 0));
    hot_far += (c.head<2>() - lo.head<2>()).norm() > reach + 2 * h;
  }
  EXPECT_GT(hot, 5);
  EXPECT_EQ(hot_far, 0);
  // The map's colour: the share of the crease limit, over 1 (red) only at
  // the spot, 0 wherever the membrane bends as its reference.
  const Eigen::VectorXd share = face_crease_share(r);
  int creased = 0, creased_far = 0;
  for (int f = 0; f < share.size(); ++f) {
    if (b[f] == 0) {
      EXPECT_EQ(share[f], 0.0);
    }
    if (share[f] <= 1) continue;
    ++creased;
    EXPECT_GT(b[f], SmoothnessOptions{}.crease_allowance_deg);
    const Eigen::RowVector3d c = r.target.V.row(r.target.F(f, 0));
    creased_far += (c.head<2>() - lo.head<2>()).norm() > reach + 2 * h;
  }
  EXPECT_GT(creased, 0);
  EXPECT_EQ(creased_far, 0);
  const RgbImage img = render_smoothness_preview(r);
  EXPECT_EQ(img.width, 1600);
}

}  // namespace
