#include "velum/run/fabrication.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/fabricate/export.hpp"
#include "velum/report/design_files.hpp"

namespace velum {

namespace {

std::string mm_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// design.json "fabrication" of the nested patterns pr of pieces.
nlohmann::json fabrication_summary(const Fabrication& f, const FabricationOptions& o, int pdf_pages) {
  const PatternsResult& pr = f.patterns;
  const PatternOptions& po = o.patterns;
  int along_curvature = 0;
  if (o.warp == "curvature")
    for (const PatternPiece& p : f.pieces) along_curvature += std::isfinite(p.warp_angle);
  nlohmann::json warp_angles = nlohmann::json::array();  // [patch, degrees] of each pattern's warp in uv
  for (const Pattern& p : pr.patterns)
    if (p.panel <= 1) warp_angles.push_back({p.id, p.warp_angle * 180 / kPi});
  nlohmann::json mirrored_pairs = nlohmann::json::array();  // [representative, image, mirrored] by image id
  {
    std::vector<std::tuple<int, int, bool>> pairs;
    for (const PatternPiece& p : f.pieces)
      if (p.mirror_of >= 0) pairs.emplace_back(p.mirror_of, p.id, p.mirrored);
    std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<1>(a) < std::get<1>(b); });
    for (const auto& [rep, image, mirrored] : pairs) mirrored_pairs.push_back({rep, image, mirrored});
  }
  nlohmann::json panels = nlohmann::json::array();  // patch -> its panels
  for (const Pattern& p : pr.patterns)
    if (p.panel == 1) {
      std::vector<std::string> names;
      for (const Pattern& q : pr.patterns)
        if (q.piece == p.piece) names.push_back(q.name);
      panels.push_back({{"patch", p.id}, {"panels", names}});
    }
  return {{"patterns", pr.num_patterns},
          {"distinct_patterns", pr.num_distinct},
          {"mirrored_pairs", mirrored_pairs},
          {"parts", static_cast<int>(pr.patterns.size())},
          {"split_patterns", pr.num_split},
          {"panels", pr.num_panels},
          {"panel_seams", static_cast<int>(pr.panel_seams.size())},
          {"panel_marks", pr.num_panel_marks},
          {"panel_overlap_mm", pr.panel_overlap_mm},
          {"panels_of", panels},
          {"units", std::string(to_string(pr.units))},
          {"scale", pr.scale},
          {"roll_width_mm", pr.roll_width_mm},
          {"roll_length_mm", pr.roll_length_mm},
          {"utilization", pr.utilization},
          {"nesting", pr.nesting_method},
          {"nesting_fallback", pr.nesting_fallback},
          {"seams", pr.num_seams},
          {"marks", pr.num_marks},
          {"seam_mismatch_mm", pr.worst_seam_mismatch_mm},
          {"seam_mismatch_pct", pr.worst_seam_mismatch_pct},
          {"keder_length_mm", pr.keder_length_mm},
          {"pdf_pages", pdf_pages},
          {"allowance_mm", po.allowance_mm},
          {"compensation_percent", {po.warp_shrink_percent, po.weft_shrink_percent}},
          {"warp_angles_deg", warp_angles},
          {"warp", o.warp},
          {"warp_along_curvature", along_curvature},
          {"requested_roll_width_mm", po.nesting.roll_width_mm},
          {"notes", f.notes},
          {"warnings", pr.warnings}};
}

}  // namespace

void validate(const FabricationOptions& o) {
  const PatternOptions& p = o.patterns;
  if (o.warp != "curvature" && o.warp != "outline" && o.warp != "u")
    throw InvalidInputError("--warp " + o.warp + ": expected curvature, outline or u");
  if (!(p.scale > 0)) throw InvalidInputError("--scale must be > 0");
  if (!(p.allowance_mm >= 0)) throw InvalidInputError("--allowance must be >= 0");
  if (!(p.warp_shrink_percent >= 0 && p.warp_shrink_percent < 50 && p.weft_shrink_percent >= 0 &&
        p.weft_shrink_percent < 50))
    throw InvalidInputError("--compensation: both percentages must be in [0, 50)");
  if (!(p.mark_spacing_mm > 0)) throw InvalidInputError("--mark-spacing must be > 0");
  if (!(p.nesting.roll_width_mm > 0)) throw InvalidInputError("--roll-width must be > 0");
  if (!(o.page_length_mm > 0)) throw InvalidInputError("--page-length must be > 0");
  if (p.panel_overlap_mm != -1.0 && !(p.panel_overlap_mm >= 0))
    throw InvalidInputError("--panel-overlap must be >= 0 mm");
}

Fabrication make_fabrication(const std::vector<PatternPiece>& given, const FabricationOptions& o) {
  validate(o);
  Fabrication f;
  f.pieces = given;
  PatternOptions po = o.patterns;
  po.orientation = o.warp == "u" ? PatternOrientation::as_given : PatternOrientation::min_area_rect;
  std::vector<PatternPiece> pieces = given;
  if (o.warp != "curvature")
    for (PatternPiece& p : pieces) p.warp_angle = std::numeric_limits<double>::quiet_NaN();
  // A patch wider than the roll is split into cloth panels (make_patterns).
  // Without panels it cannot be cut in one piece: widen the sheet until every
  // pattern fits, and say so.
  for (int attempt = 0;; ++attempt) {
    try {
      f.patterns = make_patterns(pieces, po);
      break;
    } catch (const InvalidInputError& e) {
      if (po.panels || attempt >= 12 || std::string(e.what()).find("does not fit across the roll") == std::string::npos)
        throw;
      po.nesting.roll_width_mm *= 1.5;
    }
  }
  const double requested = o.patterns.nesting.roll_width_mm;
  if (po.nesting.roll_width_mm > requested)
    f.notes.push_back("some patterns are wider than the " + std::to_string(requested) + " mm roll: nested on a " +
                      std::to_string(po.nesting.roll_width_mm) +
                      " mm wide sheet instead (--no-panels); without it they are split into cloth panels");
  if (f.patterns.num_split > 0)
    f.notes.push_back(std::to_string(f.patterns.num_split) + " pattern(s) wider than the roll split into " +
                      std::to_string(f.patterns.num_panels) + " cloth panels, welded with " +
                      mm_text(f.patterns.panel_overlap_mm) + " mm overlap");
  f.pdf.page_length_mm = o.page_length_mm;
  f.summary = fabrication_summary(f, o, pdf_page_count(f.patterns, f.pdf));
  return f;
}

void write_fabrication_files(const std::string& dir, const Fabrication& f) {
  write_patterns_svg(f.patterns, dir + "/patterns.svg");
  write_patterns_dxf(f.patterns, dir + "/patterns.dxf");
  write_patterns_pdf(f.patterns, dir + "/patterns.pdf", f.pdf);
  write_json(dir + "/pieces.json", pieces_json(f.pieces));
}

nlohmann::json pieces_json(const std::vector<PatternPiece>& pieces) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& p : pieces) {
    nlohmann::json uv = nlohmann::json::array();
    for (int i = 0; i < p.uv.rows(); ++i) uv.push_back({p.uv(i, 0), p.uv(i, 1)});
    std::vector<int> corner(p.corner.begin(), p.corner.end()), rigid(p.edge_rigid.begin(), p.edge_rigid.end());
    arr.push_back({{"id", p.id},
                   {"uv", uv},
                   {"boundary", p.boundary},
                   {"boundary_global", p.boundary_global},
                   {"edge_seam", p.edge_seam},
                   {"corner", corner},
                   {"edge_rigid", rigid},
                   {"mirror_of", p.mirror_of},
                   {"mirrored", p.mirrored},
                   {"warp_angle", std::isfinite(p.warp_angle) ? nlohmann::json(p.warp_angle) : nlohmann::json()}});
  }
  return {{"schema", 1}, {"pieces", arr}};
}

std::vector<PatternPiece> pieces_from_json(const nlohmann::json& j, const std::string& source) {
  std::vector<PatternPiece> pieces;
  try {
    for (const auto& jp : j.at("pieces")) {
      PatternPiece p;
      p.id = jp.at("id").get<int>();
      const auto& uv = jp.at("uv");
      p.uv.resize(static_cast<int>(uv.size()), 2);
      for (size_t i = 0; i < uv.size(); ++i) {
        p.uv(i, 0) = uv[i].at(0).get<double>();
        p.uv(i, 1) = uv[i].at(1).get<double>();
      }
      p.boundary = jp.at("boundary").get<std::vector<int>>();
      p.boundary_global = jp.at("boundary_global").get<std::vector<int>>();
      p.edge_seam = jp.at("edge_seam").get<std::vector<int>>();
      for (int c : jp.at("corner").get<std::vector<int>>()) p.corner.push_back(static_cast<char>(c != 0));
      // Rigid edges (absent in older design folders: none).
      for (int c : jp.value("edge_rigid", std::vector<int>{})) p.edge_rigid.push_back(static_cast<char>(c != 0));
      // Symmetry (absent in older design folders: every piece its own pattern).
      p.mirror_of = jp.value("mirror_of", -1);
      p.mirrored = jp.value("mirrored", false);
      // The warp along the curvature (absent in older folders, null where the outline chooses).
      if (jp.contains("warp_angle") && !jp.at("warp_angle").is_null()) p.warp_angle = jp.at("warp_angle").get<double>();
      pieces.push_back(std::move(p));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInputError(source + ": not a pieces file of velum (" + std::string(e.what()) + ")");
  }
  return pieces;
}

}  // namespace velum
