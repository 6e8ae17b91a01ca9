#include <gtest/gtest.h>

#include <dl_creationadapter.h>
#include <dl_dxf.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "fabricate/pieces.hpp"
#include "velum/core/errors.hpp"
#include "velum/fabricate/export.hpp"

using namespace velum;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("velum_fabricate_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

PatternsResult dome_patterns() {
  PatternOptions o;
  o.scale = 0.3;
  return make_patterns(test::dome_pieces().pieces, o);
}

/// Reads back what the exporter wrote.
struct DxfReader : DL_CreationAdapter {
  struct Poly {
    std::string layer;
    int flags = 0;
    unsigned expected = 0;
    std::vector<Vec2> pts;
  };
  std::vector<Poly> polylines;
  std::map<std::string, int> lines, texts;
  std::vector<std::string> layers;
  std::vector<DL_TextData> text_data;
  void addLayer(const DL_LayerData& d) override { layers.push_back(d.name); }
  void addPolyline(const DL_PolylineData& d) override {
    polylines.push_back({attributes.getLayer(), d.flags, d.number, {}});
  }
  void addVertex(const DL_VertexData& d) override {
    if (!polylines.empty()) polylines.back().pts.emplace_back(d.x, d.y);
  }
  void addLine(const DL_LineData&) override { ++lines[attributes.getLayer()]; }
  void addText(const DL_TextData& d) override {
    ++texts[attributes.getLayer()];
    text_data.push_back(d);
  }
};

/// Tiny XML well-formedness check: balanced tags, quoted attributes. Returns
/// the element names in document order (empty vector on error).
std::vector<std::string> xml_elements(const std::string& s, std::string& error) {
  std::vector<std::string> stack, names;
  std::size_t i = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    const std::size_t j = s.find('>', i);
    if (j == std::string::npos) {
      error = "unterminated tag";
      return {};
    }
    std::string tag = s.substr(i + 1, j - i - 1);
    i = j + 1;
    if (tag.empty()) {
      error = "empty tag";
      return {};
    }
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (std::count(tag.begin(), tag.end(), '"') % 2) {
      error = "unbalanced quotes in <" + tag + ">";
      return {};
    }
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) {
        error = "mismatched </" + name + ">";
        return {};
      }
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    names.push_back(name);
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) {
    error = "unclosed <" + stack.back() + ">";
    return {};
  }
  return names;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

}  // namespace

TEST(Export, DxfReadsBackOneClosedPolylinePerPatternOnTheCutLayer) {
  const PatternsResult r = dome_patterns();
  const fs::path path = temp_dir() / "patterns.dxf";
  write_patterns_dxf(r, path.string());
  DxfReader reader;
  DL_Dxf dxf;
  ASSERT_TRUE(dxf.in(path.string(), &reader));
  for (const char* layer : {"CUT", "SEW", "MARKS", "WARP", "LABELS"})
    EXPECT_NE(std::find(reader.layers.begin(), reader.layers.end(), layer), reader.layers.end()) << layer;
  std::map<std::string, int> closed;
  for (const auto& p : reader.polylines) {
    EXPECT_TRUE(p.flags & 1) << "open polyline on " << p.layer;
    EXPECT_EQ(p.pts.size(), p.expected);
    closed[p.layer] += (p.flags & 1) ? 1 : 0;
  }
  EXPECT_EQ(closed["CUT"], static_cast<int>(r.patterns.size()));
  EXPECT_EQ(closed["SEW"], static_cast<int>(r.patterns.size()));
  int marks = 0, labels = 0;
  for (const Pattern& p : r.patterns) {
    marks += static_cast<int>(p.marks.size());
    labels += static_cast<int>(p.labels.size());
  }
  EXPECT_EQ(reader.lines["MARKS"], marks);
  EXPECT_EQ(reader.lines["WARP"], 5 * static_cast<int>(r.patterns.size()));  // a shaft and four barbs each
  EXPECT_EQ(reader.texts["LABELS"], labels);
  // Coordinates in the result's unit (m): the cut polylines match the patterns.
  int k = 0;
  for (const auto& p : reader.polylines) {
    if (p.layer != "CUT") continue;
    const Pattern& pat = r.patterns[k++];
    ASSERT_EQ(p.pts.size(), pat.cut.size());
    EXPECT_NEAR(polygon_area(p.pts) * 1e6, pat.cut_area_mm2, 1e-6 * pat.cut_area_mm2);
  }
  // Label text and angle survive (dxflib: radians in both directions).
  ASSERT_FALSE(reader.text_data.empty());
  EXPECT_EQ(reader.text_data[0].text, r.patterns[0].labels[0].text);
  int t = 0;
  for (const Pattern& p : r.patterns)
    for (const PatternLabel& l : p.labels) {
      EXPECT_NEAR(std::remainder(reader.text_data[t].angle - l.angle, 2 * std::numbers::pi), 0.0, 1e-6) << l.text;
      ++t;
    }
}

TEST(Export, SvgIsWellFormedWithOneCutPathPerPattern) {
  const PatternsResult r = dome_patterns();
  const std::string svg = patterns_svg(r);
  std::string error;
  const auto names = xml_elements(svg, error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names[0], "svg");
  // True scale: width and height in mm, viewBox in the same numbers.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("width=\"([0-9.]+)mm\" height=\"([0-9.]+)mm\" viewBox=\"0 0 ([0-9.]+) ([0-9.]+)\"")));
  EXPECT_EQ(m[1], m[3]);
  EXPECT_EQ(m[2], m[4]);
  EXPECT_NEAR(std::stod(m[2]), r.roll_width_mm, 1e-3);
  EXPECT_NEAR(std::stod(m[1]), r.roll_length_mm, 1e-3);
  // Layers, then one cut path per pattern inside the cut group.
  const std::size_t cut_begin = svg.find("<g id=\"cut\""), cut_end = svg.find("</g>", cut_begin);
  ASSERT_NE(cut_begin, std::string::npos);
  const std::string cut = svg.substr(cut_begin, cut_end - cut_begin);
  EXPECT_EQ(count(cut, "<path "), static_cast<int>(r.patterns.size()));
  for (const Pattern& p : r.patterns) EXPECT_EQ(count(cut, "id=\"cut-P" + std::to_string(p.id) + "\""), 1);
  for (const char* g : {"sew", "marks", "warp", "labels"}) EXPECT_EQ(count(svg, std::string("<g id=\"") + g + "\""), 1) << g;
  for (const Pattern& p : r.patterns) {  // one warp path per pattern, of five segments
    const std::size_t at = svg.find("id=\"warp-P" + std::to_string(p.id) + "\"");
    ASSERT_NE(at, std::string::npos) << p.id;
    const std::string path = svg.substr(at, svg.find("/>", at) - at);
    EXPECT_EQ(count(path, "M"), 5) << p.id;
  }
  int labels = 0;
  for (const Pattern& p : r.patterns) labels += static_cast<int>(p.labels.size());
  EXPECT_EQ(static_cast<int>(std::count(names.begin(), names.end(), "text")), labels);
  const fs::path path = temp_dir() / "patterns.svg";
  write_patterns_svg(r, path.string());
  EXPECT_EQ(slurp(path), svg);
}

TEST(Export, PdfHasOnePagePerRollSegment) {
  const PatternsResult r = dome_patterns();
  for (double page : {500.0, 2000.0}) {
    PdfOptions o;
    o.page_length_mm = page;
    const fs::path path = temp_dir() / "patterns.pdf";
    const int pages = write_patterns_pdf(r, path.string(), o);
    const int expected = std::max(1, static_cast<int>(std::ceil(r.roll_length_mm / page)));
    EXPECT_EQ(pages, expected);
    EXPECT_EQ(pdf_page_count(r, o), expected);
    const std::string pdf = slurp(path);
    ASSERT_GT(pdf.size(), 1000u);
    EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
    // "/Type /Page" also prefixes "/Type /Pages": count the page objects only.
    EXPECT_EQ(count(pdf, "/Type /Page") - count(pdf, "/Type /Pages"), expected);
  }
}

TEST(Export, UnwritablePathThrowsIOError) {
  const PatternsResult r = dome_patterns();
  const std::string bad = "/nonexistent-dir-velum/x";
  EXPECT_THROW(write_patterns_svg(r, bad + ".svg"), IOError);
  EXPECT_THROW(write_patterns_pdf(r, bad + ".pdf"), IOError);
  EXPECT_THROW(write_patterns_dxf(r, bad + ".dxf"), IOError);
}

TEST(Export, PanelsArePartsInEveryFormat) {
  // A 4 m x 3 m piece on the 1.5 m roll: three panels, each its own part.
  const TriMesh m = make_grid(8, 6, 4.0, 3.0);
  const test::TestPieces tp = test::cut_into_pieces(m, std::vector<int>(m.num_faces(), 0), m.V.leftCols(2));
  const PatternsResult r = make_patterns(tp.pieces, PatternOptions{});
  ASSERT_EQ(r.num_panels, 3);
  ASSERT_EQ(r.patterns.size(), 3u);
  const std::string svg = patterns_svg(r);
  std::string error;
  const auto names = xml_elements(svg, error);
  ASSERT_TRUE(error.empty()) << error;
  for (const Pattern& p : r.patterns) {
    for (const char* layer : {"cut-", "sew-", "marks-"})
      EXPECT_EQ(count(svg, "id=\"" + std::string(layer) + p.name + "\""), 1) << layer << p.name;
    EXPECT_EQ(count(svg, ">" + p.name + "</text>"), 1) << p.name;
  }
  int panel_labels = 0;
  for (const Pattern& p : r.patterns)
    for (const PatternLabel& l : p.labels) panel_labels += l.panel_seam >= 0;
  EXPECT_EQ(panel_labels, 2 * static_cast<int>(r.panel_seams.size()));
  EXPECT_EQ(count(svg, ">W1 ("), 2);  // one label on each side of the first panel seam
  const fs::path path = temp_dir() / "panels.dxf";
  write_patterns_dxf(r, path.string());
  DxfReader reader;
  DL_Dxf dxf;
  ASSERT_TRUE(dxf.in(path.string(), &reader));
  std::map<std::string, int> closed;
  for (const auto& p : reader.polylines) closed[p.layer] += (p.flags & 1) ? 1 : 0;
  EXPECT_EQ(closed["CUT"], 3);
  EXPECT_EQ(closed["SEW"], 3);
  int marks = 0;
  for (const Pattern& p : r.patterns) marks += static_cast<int>(p.marks.size());
  EXPECT_EQ(reader.lines["MARKS"], marks);
  EXPECT_GE(write_patterns_pdf(r, (temp_dir() / "panels.pdf").string()), 1);
}
