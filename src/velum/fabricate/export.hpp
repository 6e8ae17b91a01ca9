#pragma once
// Exporters of the nested patterns (DESIGN.md "Fabrication", output files
// patterns.svg, patterns.dxf, patterns.pdf). All three are true scale and
// never mirror a pattern (the roll's y axis points up in all of them).
// Contents: the cut line, the sewing (weld) line, the marks (matching notches
// and corner marks) and the labels (patch ids, seam ids with their partner).
// Throw IOError naming the file when it cannot be written.
#include <string>

#include "velum/fabricate/patterns.hpp"

namespace velum {

struct SvgOptions {
  double stroke_mm = 0.5;  ///< line width of cut and sew lines
  bool draw_roll = true;   ///< the roll edges as a rectangle in its own group
};

/// The SVG document as text: plain XML, width/height in mm and viewBox in mm
/// (1 user unit = 1 mm), one group (Inkscape layer) each for "roll", "cut",
/// "sew", "marks", "labels"; one <path> per pattern in "cut" and "sew"
/// (id="cut-P<id>", "sew-P<id>"), <text> labels.
std::string patterns_svg(const PatternsResult& patterns, const SvgOptions& options = {});
void write_patterns_svg(const PatternsResult& patterns, const std::string& path, const SvgOptions& options = {});

/// DXF R2000 through dxflib, coordinates in `patterns.units` ($INSUNITS set):
/// layers CUT, SEW, MARKS, LABELS; one closed LWPOLYLINE per pattern on CUT
/// and on SEW, a LINE per mark, a TEXT per label.
void write_patterns_dxf(const PatternsResult& patterns, const std::string& path);

struct PdfOptions {
  double page_length_mm = 2000.0;  ///< roll length shown per page; > 0
  double margin_mm = 15.0;         ///< around the roll on each page
  double legend_mm = 30.0;         ///< band under the roll for the legend and the scale bar
  double scale_bar_mm = 100.0;     ///< length of the scale bar
};

/// Number of pages write_patterns_pdf writes: ceil(roll length / page length), at least 1.
int pdf_page_count(const PatternsResult& patterns, const PdfOptions& options = {});
/// PDF through Cairo, one page per roll segment of page_length_mm, true scale
/// (points = mm x 72/25.4), with the roll edges, a scale bar and a legend.
/// Returns the number of pages.
int write_patterns_pdf(const PatternsResult& patterns, const std::string& path, const PdfOptions& options = {});

}  // namespace velum
