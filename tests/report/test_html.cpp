// report.html: self-contained (no external URL), the Table-1 numbers, the
// viewer's data arrays consistent with the design, the pictures embedded
// byte for byte, balanced markup (the viewer drawing in a real browser:
// test_browser.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>
#include <set>

#include "fixture.hpp"
#include "velum/core/topology.hpp"

using namespace velum;
using namespace velum::test;

namespace {

const std::string& html() {
  static const std::string h = read_text(report_dir() / "report.html");
  return h;
}

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

std::string between(const std::string& s, const std::string& open, const std::string& close) {
  const size_t a = s.find(open);
  if (a == std::string::npos) return {};
  const size_t b = s.find(close, a + open.size());
  if (b == std::string::npos) return {};
  return s.substr(a + open.size(), b - a - open.size());
}

nlohmann::json viewer_json() {
  return nlohmann::json::parse(between(html(), "<script type=\"application/json\" id=\"velum-data\">", "</script>"));
}

std::string fmt2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}


}  // namespace

TEST(ReportHtml, Base64MatchesRfc4648) {
  auto b = [](const std::string& s) { return base64_encode(std::vector<unsigned char>(s.begin(), s.end())); };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foob"), "Zm9vYg==");
  EXPECT_EQ(b("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
  std::vector<unsigned char> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<unsigned char>(i);
  EXPECT_EQ(base64_decode(base64_encode(all)), all);
}

TEST(ReportHtml, ContainsTheTableOneRow) {
  const DesignSummary& s = small_design().summary;
  const std::string row = between(html(), "<section id=\"velum-summary\">", "</section>");
  ASSERT_FALSE(row.empty());
  EXPECT_NE(row.find("<td>" + std::to_string(s.patches) + "</td><td>" + std::to_string(s.anchors) + "</td>"),
            std::string::npos);
  for (double v : {s.avg_error_pct, s.max_error_pct, s.avg_distortion_pct, s.max_distortion_pct, s.delta_pct,
                   s.seam_length})
    EXPECT_NE(row.find("<td>" + fmt2(v) + "</td>"), std::string::npos) << v;
  // The smoothness line gives the mean bend, its limit and the creased edges.
  const std::string smooth = between(row, "<p id=\"velum-smoothness\">", "</p>");
  ASSERT_FALSE(smooth.empty());
  EXPECT_NE(smooth.find(s.smoothness.smooth ? "smooth" : "creased"), std::string::npos);
  EXPECT_NE(smooth.find("mean bend " + fmt2(s.smoothness.mean_deg)), std::string::npos);
  EXPECT_NE(smooth.find(std::to_string(s.smoothness.creased) + " of " + std::to_string(s.smoothness.edges)),
            std::string::npos);
  EXPECT_GT(s.smoothness.edges, 0);
  // Parameters and input are listed.
  EXPECT_NE(html().find("<td class=\"l\">max_paths</td><td class=\"l\">6</td>"), std::string::npos);
  EXPECT_NE(html().find("example:dome"), std::string::npos);
  EXPECT_EQ(count(html(), "id=\"velum-valid\""), 1u);
}

TEST(ReportHtml, IsSelfContained) {
  const std::string& h = html();
  // No URL to fetch: nothing with a scheme or protocol-relative in src/href/url().
  const std::regex external(R"((src|href)\s*=\s*["']?\s*(https?:|//|file:))", std::regex::icase);
  EXPECT_FALSE(std::regex_search(h, external));
  EXPECT_FALSE(std::regex_search(h, std::regex(R"(url\(\s*["']?\s*(https?:|//))", std::regex::icase)));
  std::string rest = h;
  // XML namespace names (SVG pictures, three.js's createElementNS) are names, not addresses.
  for (const std::string ns : {"http://www.w3.org/2000/svg", "http://www.w3.org/1999/xhtml"})
    for (size_t p; (p = rest.find(ns)) != std::string::npos;) rest.erase(p, ns.size());
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
  EXPECT_EQ(count(h, "<link"), 0u);
  EXPECT_EQ(count(h, "<script src"), 0u);
  EXPECT_EQ(count(h, "import "), 0u);
}

TEST(ReportHtml, MarkupIsBalanced) {
  const std::string& h = html();
  EXPECT_EQ(h.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* tag : {"html", "head", "body", "section", "table", "tr", "script", "figure", "div", "h2", "style",
                          "main", "header", "footer", "label"}) {
    const std::string t(tag);
    const size_t open = count(h, "<" + t + ">") + count(h, "<" + t + " ");
    EXPECT_EQ(open, count(h, "</" + t + ">")) << tag;
  }
  EXPECT_EQ(count(h, "<script"), 2u);
  EXPECT_EQ(count(h, "</script"), 2u) << "no premature end of a script";
}

TEST(ReportHtml, PicturesAreEmbeddedByteForByte) {
  const std::string& h = html();
  EXPECT_EQ(count(h, "src=\"data:image/png;base64,"), 5u);
  for (const char* name : {"preview-layout.png", "preview-error.png", "preview-distortion.png", "preview-smoothness.png",
                           "preview-patterns.png"}) {
    const std::string marker = std::string("<img alt=\"") + name + "\" src=\"data:image/png;base64,";
    const size_t at = h.find(marker);
    ASSERT_NE(at, std::string::npos) << name;
    const size_t end = h.find('"', at + marker.size());
    const std::vector<unsigned char> bytes = base64_decode(h.substr(at + marker.size(), end - at - marker.size()));
    const std::string file = read_text(report_dir() / name);
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), file) << name;
  }
}

TEST(ReportHtml, ViewerDataMatchesTheDesign) {
  const DesignResult& r = small_design();
  const nlohmann::json d = viewer_json();
  const size_t nv = r.target.num_vertices(), nf = r.target.num_faces();
  ASSERT_EQ(d["target"].size(), 3 * nv);
  ASSERT_EQ(d["membrane"].size(), 3 * nv);
  ASSERT_EQ(d["faces"].size(), 3 * nf);
  ASSERT_EQ(d["face_patch"].size(), nf);
  EXPECT_EQ(d["patch_colors"].size(), size_t(r.summary.patches));
  EXPECT_EQ(d["anchor_positions"].size(), 3 * r.anchors.size());
  ASSERT_EQ(d["anchor_kind"].size(), r.anchors.size());
  for (size_t i = 0; i < r.anchors.size(); ++i)
    EXPECT_EQ(d["anchor_kind"][i].get<int>(), r.anchors[i].kind == AnchorKind::Fixed ? 1
                                               : r.anchors[i].kind == AnchorKind::Edge ? 2
                                               : r.anchors[i].kind == AnchorKind::Mast ? 3
                                                                                       : 0);
  ASSERT_EQ(d["vertex_error_pct"].size(), nv);
  ASSERT_EQ(d["face_stretch_pct"].size(), nf);
  // Coordinates come back to input units within the rounding (1e-5 of the diagonal).
  const double diag = d["diagonal"].get<double>();
  const Vec3 c(d["center"][0].get<double>(), d["center"][1].get<double>(), d["center"][2].get<double>());
  double worst = 0;
  for (size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::fabs(c[k] + diag * d["membrane"][3 * v + k].get<double>() - r.membrane.V(v, k)));
      worst = std::max(worst, std::fabs(c[k] + diag * d["target"][3 * v + k].get<double>() - r.target.V(v, k)));
    }
  EXPECT_LE(worst, 1e-5 * diag);
  for (size_t f = 0; f < nf; ++f) {
    EXPECT_EQ(d["face_patch"][f].get<int>(), r.layout.face_patch[f]);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(d["faces"][3 * f + k].get<int>(), r.target.F(f, k));
  }
  // Seams: every seam edge of the layout once, and only those.
  const Topology t = build_topology(r.target);
  std::set<std::pair<int, int>> want, got;
  for (int e = 0; e < t.num_edges(); ++e)
    if (r.layout.seam_edge[e] && !t.is_boundary_edge(e)) want.insert({t.edges(e, 0), t.edges(e, 1)});
  for (size_t i = 0; i + 1 < d["seams"].size(); i += 2) got.insert({d["seams"][i].get<int>(), d["seams"][i + 1].get<int>()});
  EXPECT_FALSE(want.empty());
  EXPECT_EQ(got, want);
  EXPECT_EQ(d["seams"].size(), 2 * want.size());
  // Error and stretch values are the previews' ones (rounded to 1e-4).
  const Eigen::VectorXd e = vertex_deviation_pct(r), s = face_stretch_pct(r);
  for (size_t v = 0; v < nv; ++v) EXPECT_NEAR(d["vertex_error_pct"][v].get<double>(), e[v], 1e-4);
  for (size_t f = 0; f < nf; ++f)
    if (std::isnan(s[f]))
      EXPECT_TRUE(d["face_stretch_pct"][f].is_null());
    else
      EXPECT_NEAR(d["face_stretch_pct"][f].get<double>(), s[f], 1e-4);
  EXPECT_EQ(d["summary"], summary_json(r.summary));
}

TEST(ReportHtml, SupportsAreCarriedToTheViewer) {
  const DesignResult& r = small_design();
  PreviewSupports sup;
  const Vec3 base = r.target.vertex(0) - Vec3(0, 0, 1), top = r.target.vertex(0) + Vec3(0, 0, 1);
  sup.poles.push_back({base, top});
  sup.ropes.push_back({r.target.vertex(1), top});
  const nlohmann::json d = viewer_data(r, {}, sup);
  EXPECT_EQ(d["poles"].size(), 6u);
  EXPECT_EQ(d["ropes"].size(), 6u);
  EXPECT_TRUE(viewer_data(r)["poles"].empty());
  // The layout preview with supports differs from the one without.
  PreviewOptions o;
  o.width = 400;
  o.height = 200;
  EXPECT_NE(encode_png(render_layout_preview(r, o, sup)), encode_png(render_layout_preview(r, o)));
}

TEST(ReportHtml, SupportsComeFromDesignJson) {
  const DesignResult& r = small_design();
  ASSERT_GE(r.anchors.size(), 2u);
  nlohmann::json doc = small_doc();
  doc["supports"] = {{"poles", {{{"foot", {1.0, 2.0, 0.0}}, {"height", 3.0}}, {{"foot", "bad"}, {"height", 1.0}}}},
                     {"ropes", {{{"anchor", 0}, {"pole", 0}, {"height", 2.5}},
                                {{"anchor", 1}, {"pole", 1}, {"height", 1.0}},     // pole 1 is malformed
                                {{"anchor", 999}, {"pole", 0}, {"height", 1.0}}}}};  // no such anchor
  const PreviewSupports s = supports_from_design_json(doc, r);
  ASSERT_EQ(s.poles.size(), 1u);
  EXPECT_TRUE(s.poles[0][0].isApprox(Vec3(1, 2, 0)));
  EXPECT_TRUE(s.poles[0][1].isApprox(Vec3(1, 2, 3)));
  ASSERT_EQ(s.ropes.size(), 1u);
  EXPECT_TRUE(s.ropes[0][0].isApprox(r.anchors[0].position));
  EXPECT_TRUE(s.ropes[0][1].isApprox(Vec3(1, 2, 2.5)));
  EXPECT_TRUE(supports_from_design_json(small_doc(), r).poles.empty());
  // write_report draws them.
  const TempDir dir("velum_test_report_supports");
  write_report(dir.path.string(), r, doc);
  const std::string h = read_text(dir.path / "report.html");
  const nlohmann::json d =
      nlohmann::json::parse(between(h, "<script type=\"application/json\" id=\"velum-data\">", "</script>"));
  EXPECT_EQ(d["poles"].size(), 6u);
  EXPECT_EQ(d["ropes"].size(), 6u);
}

TEST(ReportHtml, EscapesTextFromTheInput) {
  const DesignResult& r = small_design();
  nlohmann::json doc = small_doc();
  doc["input"]["path"] = "a<b>&\"</script>.obj";
  const std::string h = report_html(r, doc, {});
  EXPECT_EQ(count(h, "</script"), 2u);
  EXPECT_EQ(h.find("a<b>"), std::string::npos);
  EXPECT_NE(h.find("a&lt;b&gt;&amp;&quot;"), std::string::npos);
  // The data block still parses and keeps the string.
  const nlohmann::json d =
      nlohmann::json::parse(between(h, "<script type=\"application/json\" id=\"velum-data\">", "</script>"));
  EXPECT_TRUE(d.contains("faces"));
}


TEST(ReportHtml, EmptyResultStillGivesAPage) {
  // A design that stopped before it had any geometry: pictures and page are
  // still written (blank views), nothing throws.
  DesignResult r;
  r.valid = false;
  r.reason = "test: nothing computed";
  const TempDir dir("velum_test_report_empty");
  ASSERT_NO_THROW(write_report(dir.path.string(), r, nlohmann::json::object()));
  const std::string h = read_text(dir.path / "report.html");
  EXPECT_NE(h.find("no valid design"), std::string::npos);
  EXPECT_NE(h.find("test: nothing computed"), std::string::npos);
  const DecodedPng img = decode_png_file(dir.path / "preview-layout.png");
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 1600);
}
