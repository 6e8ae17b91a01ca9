#pragma once
// The SVG export (patterns.svg) of the nested patterns; the conventions the three
// exporters share are in export.hpp.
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

}  // namespace velum
