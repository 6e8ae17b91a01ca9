#pragma once
// The PDF export (patterns.pdf) of the nested patterns; the conventions the three
// exporters share are in export.hpp.
#include <string>

#include "velum/fabricate/patterns.hpp"

namespace velum {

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
