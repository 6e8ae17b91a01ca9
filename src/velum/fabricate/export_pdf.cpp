// PDF exporter through Cairo: the roll cut into pages of a fixed length.
#include "velum/fabricate/export_pdf.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "velum/core/errors.hpp"

namespace velum {
namespace {

constexpr double kPtPerMm = 72.0 / 25.4;

std::string fmt_mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

void centred_text(cairo_t* cr, double x, double y, double angle, double height, const std::string& text) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_set_font_size(cr, height);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_move_to(cr, -(e.x_bearing + 0.5 * e.width), -(e.y_bearing + 0.5 * e.height));
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

void check_options(const PdfOptions& o) {
  if (!(o.page_length_mm > 0) || !(o.margin_mm >= 0) || !(o.legend_mm >= 0) || !(o.scale_bar_mm > 0))
    throw InvalidInputError("write_patterns_pdf: page length and scale bar must be positive, margins >= 0");
}

}  // namespace

int pdf_page_count(const PatternsResult& r, const PdfOptions& o) {
  check_options(o);
  return std::max(1, static_cast<int>(std::ceil(r.roll_length_mm / o.page_length_mm - 1e-9)));
}

int write_patterns_pdf(const PatternsResult& r, const std::string& path, const PdfOptions& o) {
  const int pages = pdf_page_count(r, o);
  const double W = r.roll_width_mm, P = o.page_length_mm, m = o.margin_mm;
  const double page_w = P + 2 * m, page_h = W + 2 * m + o.legend_mm;
  cairo_surface_t* surface = cairo_pdf_surface_create(path.c_str(), page_w * kPtPerMm, page_h * kPtPerMm);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw IOError("write_patterns_pdf: cannot open '" + path + "' for writing");
  }
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE, "Velum patterns");
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "velum");
  cairo_t* cr = cairo_create(surface);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const double line = 0.4;  // mm
  const double dash[] = {4.0, 2.0};

  for (int page = 0; page < pages; ++page) {
    const double x0 = page * P, x1 = x0 + P;
    cairo_save(cr);
    cairo_scale(cr, kPtPerMm, kPtPerMm);  // user units: mm, y down
    cairo_set_line_width(cr, line);
    // Roll frame: X = m + (x - x0), Y = m + (W - y).
    auto to_page = [&](const Vec2& p) { return Vec2(m + (p.x() - x0), m + (W - p.y())); };
    auto polygon = [&](const std::vector<Vec2>& poly) {
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 q = to_page(poly[i]);
        if (i == 0) cairo_move_to(cr, q.x(), q.y());
        else cairo_line_to(cr, q.x(), q.y());
      }
      cairo_close_path(cr);
    };
    // Roll edges.
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_rectangle(cr, m, m, P, W);
    cairo_stroke(cr);
    // Contents, clipped to this segment of the roll.
    cairo_save(cr);
    cairo_rectangle(cr, m, m, P, W);
    cairo_clip(cr);
    for (const Pattern& pat : r.patterns) {
      Vec2 lo, hi;
      polygon_bounds(pat.cut, lo, hi);
      if (hi.x() < x0 - 200 || lo.x() > x1 + 200) continue;  // labels may stick out a little
      cairo_set_source_rgb(cr, 0.85, 0, 0);
      cairo_set_dash(cr, nullptr, 0, 0);
      polygon(pat.cut);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0.25, 0.75);
      cairo_set_dash(cr, dash, 2, 0);
      polygon(pat.sew);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
      cairo_set_source_rgb(cr, 0, 0.5, 0);
      for (const MarkSegment& mk : pat.marks) {
        const Vec2 a = to_page(mk.a), b = to_page(mk.b);
        cairo_move_to(cr, a.x(), a.y());
        cairo_line_to(cr, b.x(), b.y());
      }
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0.6, 0, 0.6);
      for (const auto& [a0, b0] : pat.warp_arrow) {
        const Vec2 a = to_page(a0), b = to_page(b0);
        cairo_move_to(cr, a.x(), a.y());
        cairo_line_to(cr, b.x(), b.y());
      }
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      for (const PatternLabel& l : pat.labels) {
        const Vec2 q = to_page(l.position);
        centred_text(cr, q.x(), q.y(), -l.angle, l.height_mm, l.text);
      }
    }
    cairo_restore(cr);

    // Legend band: line samples, a caption, the scale bar.
    const double ly = m + W + 0.5 * std::max(o.legend_mm, 10.0);
    const double th = std::clamp(0.25 * o.legend_mm, 3.0, 8.0);
    struct Entry {
      const char* name;
      double r, g, b;
      bool dashed;
    };
    const Entry entries[] = {{"cut", 0.85, 0, 0, false}, {"sew / weld", 0, 0.25, 0.75, true}, {"marks", 0, 0.5, 0, false},
                             {"warp", 0.6, 0, 0.6, false}};
    double lx = m;
    cairo_set_font_size(cr, th);
    for (const Entry& e : entries) {
      cairo_set_source_rgb(cr, e.r, e.g, e.b);
      cairo_set_dash(cr, e.dashed ? dash : nullptr, e.dashed ? 2 : 0, 0);
      cairo_move_to(cr, lx, ly);
      cairo_line_to(cr, lx + 30, ly);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_move_to(cr, lx + 34, ly + 0.35 * th);
      cairo_show_text(cr, e.name);
      lx += 34 + 12 * th;
    }
    const std::string caption = "Velum patterns - page " + std::to_string(page + 1) + " of " + std::to_string(pages) +
                                " - roll x " + fmt_mm(x0) + " to " + fmt_mm(std::min(x1, r.roll_length_mm)) +
                                " mm of " + fmt_mm(r.roll_length_mm) + " mm, width " + fmt_mm(W) +
                                " mm - true scale 1:1 (model x " + std::to_string(r.scale) + " " +
                                std::string(to_string(r.units)) + ")";
    cairo_move_to(cr, lx, ly + 0.35 * th);
    cairo_show_text(cr, caption.c_str());
    // Scale bar at the right end: scale_bar_mm long, ticks every tenth.
    const double bar = std::min(o.scale_bar_mm, 0.4 * P);
    const double bx = m + P - bar, by = ly;
    cairo_set_line_width(cr, 0.5);
    cairo_move_to(cr, bx, by);
    cairo_line_to(cr, bx + bar, by);
    for (int t = 0; t <= 10; ++t) {
      const double tick = (t % 5 == 0) ? 0.6 * th : 0.3 * th;
      cairo_move_to(cr, bx + bar * t / 10, by);
      cairo_line_to(cr, bx + bar * t / 10, by - tick);
    }
    cairo_stroke(cr);
    centred_text(cr, bx + 0.5 * bar, by + 0.9 * th, 0, th, fmt_mm(bar) + " mm");
    cairo_restore(cr);
    cairo_show_page(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw IOError("write_patterns_pdf: writing '" + path + "' failed: " + cairo_status_to_string(status));
  return pages;
}

}  // namespace velum
