#include "velum/report/preview.hpp"

#include "velum/core/geometry.hpp"
#include "velum/core/text.hpp"
#include "velum/physics/smoothness.hpp"

#include <numbers>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"
#include "velum/fabricate/polygon2d.hpp"
#include "velum/report/design_files.hpp"

namespace velum {

namespace {

constexpr std::uint32_t kBackground = 0xECEEF1;
constexpr std::uint32_t kNoMap = 0xB4B4B4;   // faces without a flat map
constexpr std::uint32_t kText = 0x202428;

std::uint32_t rgb(int r, int g, int b) {
  auto c = [](int v) { return static_cast<std::uint32_t>(std::clamp(v, 0, 255)); };
  return (c(r) << 16) | (c(g) << 8) | c(b);
}
std::uint32_t rgb(const Eigen::Vector3i& c) { return rgb(c.x(), c.y(), c.z()); }
std::uint32_t scaled(std::uint32_t c, double s) {
  return rgb(int(std::lround(((c >> 16) & 255) * s)), int(std::lround(((c >> 8) & 255) * s)),
             int(std::lround((c & 255) * s)));
}
std::uint32_t mixed(std::uint32_t a, std::uint32_t b, double t) {
  auto ch = [&](int sh) { return int(std::lround(((a >> sh) & 255) * (1 - t) + ((b >> sh) & 255) * t)); };
  return rgb(ch(16), ch(8), ch(0));
}
void set_source(cairo_t* cr, std::uint32_t c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, ((c >> 16) & 255) / 255.0, ((c >> 8) & 255) / 255.0, (c & 255) / 255.0, alpha);
}

void check_options(const PreviewOptions& o, const char* fn) {
  if (o.width < 64 || o.height < 64 || o.width > 16384 || o.height > 16384)
    throw InvalidInputError(std::string(fn) + ": image size " + std::to_string(o.width) + "x" +
                            std::to_string(o.height) + " outside [64, 16384]");
  if (o.supersample < 1 || o.supersample > 4)
    throw InvalidInputError(std::string(fn) + ": supersample " + std::to_string(o.supersample) +
                            " outside [1, 4]");
  if (!(o.error_red_pct > 0) || !(o.distortion_red_pct > 0))
    throw InvalidInputError(std::string(fn) + ": error_red_pct and distortion_red_pct must be > 0");
  if (!std::isfinite(o.azimuth_deg) || !(std::fabs(o.elevation_deg) < 90))
    throw InvalidInputError(std::string(fn) + ": elevation_deg must be in (-90, 90)");
}

void check_result(const DesignResult& r, const char* fn) {
  if (r.membrane.num_vertices() != r.target.num_vertices() || r.membrane.num_faces() != r.target.num_faces())
    throw InvalidInputError(std::string(fn) + ": membrane (" + std::to_string(r.membrane.num_vertices()) + " V, " +
                            std::to_string(r.membrane.num_faces()) + " F) and target (" +
                            std::to_string(r.target.num_vertices()) + " V, " +
                            std::to_string(r.target.num_faces()) + " F) differ");
  if (r.layout.face_patch.size() != 0 && r.layout.face_patch.size() != r.target.num_faces())
    throw InvalidInputError(std::string(fn) + ": face_patch has " + std::to_string(r.layout.face_patch.size()) +
                            " entries for " + std::to_string(r.target.num_faces()) + " faces");
  const int nv = r.target.num_vertices();
  for (int f = 0; f < r.target.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (r.target.F(f, k) < 0 || r.target.F(f, k) >= nv)
        throw InvalidInputError(std::string(fn) + ": face " + std::to_string(f) + " has vertex " +
                                std::to_string(r.target.F(f, k)) + " out of range");
}

// ---------------------------------------------------------------- views

/// Orthographic camera: rows of R are the camera's right, up and back axes
/// (back points to the viewer, so a larger camera z is nearer).
struct View {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double scale = 1, cx = 0, cy = 0;
  Vec3 camera(const Vec3& p) const { return R * p; }
  /// Pixel x, pixel y (down), depth (larger = nearer).
  Vec3 project(const Vec3& p) const {
    const Vec3 c = R * p;
    return {cx + scale * c.x(), cy - scale * c.y(), c.z()};
  }
};

Eigen::Matrix3d three_quarter_axes(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kPi / 180, el = elevation_deg * kPi / 180;
  const Vec3 back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Vec3 right = Vec3::UnitZ().cross(back).normalized();
  const Vec3 up = back.cross(right);
  Eigen::Matrix3d R;
  R.row(0) = right.transpose();
  R.row(1) = up.transpose();
  R.row(2) = back.transpose();
  return R;
}

/// Fits the points (seen through R) into rect with a relative margin.
View fit_view(const Eigen::Matrix3d& R, const std::vector<Vec3>& points, const PixelRect& rect, double margin = 0.06) {
  View v;
  v.R = R;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Vec3& p : points) {
    const Vec3 c = R * p;
    lo = lo.cwiseMin(c.head<2>());
    hi = hi.cwiseMax(c.head<2>());
  }
  if (points.empty()) lo.setZero(), hi.setOnes();
  const double w = rect.x1 - rect.x0, h = rect.y1 - rect.y0;
  const Eigen::Vector2d ext = (hi - lo).cwiseMax(1e-12);
  v.scale = std::min(w * (1 - 2 * margin) / ext.x(), h * (1 - 2 * margin) / ext.y());
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  v.cx = 0.5 * (rect.x0 + rect.x1) - v.scale * mid.x();
  v.cy = 0.5 * (rect.y0 + rect.y1) + v.scale * mid.y();
  return v;
}

// ---------------------------------------------------------------- rasterizer

/// Z-buffer rasterizer at `ss` samples per pixel and axis; coordinates are
/// given in final pixels.
class Raster {
public:
  Raster(int w, int h, int ss, std::uint32_t bg)
      : w_(w), h_(h), ss_(ss), W_(w * ss), H_(h * ss),
        color_(static_cast<size_t>(W_) * H_, bg),
        depth_(static_cast<size_t>(W_) * H_, -std::numeric_limits<float>::infinity()) {}

  /// Fills a triangle (pixel x, pixel y, depth) with per-vertex colours
  /// (interpolated) and the depth test, clipped to the rect.
  void triangle(const Vec3 p[3], const std::uint32_t c[3], const PixelRect& clip) {
    const double s = ss_;
    const double x0 = p[0].x() * s, y0 = p[0].y() * s, x1 = p[1].x() * s, y1 = p[1].y() * s, x2 = p[2].x() * s,
                 y2 = p[2].y() * s;
    const double area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (!(std::fabs(area) > 1e-12)) return;
    const int bx0 = std::max(clip.x0 * ss_, int(std::floor(std::min({x0, x1, x2}))));
    const int bx1 = std::min(clip.x1 * ss_ - 1, int(std::ceil(std::max({x0, x1, x2}))));
    const int by0 = std::max(clip.y0 * ss_, int(std::floor(std::min({y0, y1, y2}))));
    const int by1 = std::min(clip.y1 * ss_ - 1, int(std::ceil(std::max({y0, y1, y2}))));
    if (bx0 > bx1 || by0 > by1) return;
    const bool flat = c[0] == c[1] && c[1] == c[2];
    const double inv = 1.0 / area;
    for (int y = by0; y <= by1; ++y) {
      const double py = y + 0.5;
      for (int x = bx0; x <= bx1; ++x) {
        const double px = x + 0.5;
        const double w0 = ((x2 - x1) * (py - y1) - (y2 - y1) * (px - x1)) * inv;
        const double w1 = ((x0 - x2) * (py - y2) - (y0 - y2) * (px - x2)) * inv;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float z = float(w0 * p[0].z() + w1 * p[1].z() + w2 * p[2].z());
        const size_t i = static_cast<size_t>(y) * W_ + x;
        if (z <= depth_[i]) continue;
        depth_[i] = z;
        if (flat) {
          color_[i] = c[0];
        } else {
          auto ch = [&](int sh) {
            return int(std::lround(w0 * ((c[0] >> sh) & 255) + w1 * ((c[1] >> sh) & 255) + w2 * ((c[2] >> sh) & 255)));
          };
          color_[i] = rgb(ch(16), ch(8), ch(0));
        }
      }
    }
  }

  /// Depth of the nearest surface at final pixel coordinates (-inf when none).
  float depth_at(double x, double y) const {
    const int X = std::clamp(int(x * ss_), 0, W_ - 1), Y = std::clamp(int(y * ss_), 0, H_ - 1);
    return depth_[static_cast<size_t>(Y) * W_ + X];
  }

  /// Box-filtered image at the final size.
  RgbImage resolve() const {
    RgbImage img;
    img.width = w_;
    img.height = h_;
    img.pixels.resize(static_cast<size_t>(w_) * h_);
    const int n = ss_ * ss_;
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        int r = 0, g = 0, b = 0;
        for (int dy = 0; dy < ss_; ++dy)
          for (int dx = 0; dx < ss_; ++dx) {
            const std::uint32_t c = color_[static_cast<size_t>(y * ss_ + dy) * W_ + x * ss_ + dx];
            r += (c >> 16) & 255, g += (c >> 8) & 255, b += c & 255;
          }
        img.pixels[static_cast<size_t>(y) * w_ + x] = rgb((r + n / 2) / n, (g + n / 2) / n, (b + n / 2) / n);
      }
    return img;
  }

private:
  int w_, h_, ss_, W_, H_;
  std::vector<std::uint32_t> color_;
  std::vector<float> depth_;
};

/// Ridge and valley cables (seam cables) in the previews.
constexpr std::uint32_t kCableColor = 0x9B1B30;

/// What a 3D preview draws.
struct Scene {
  const TriMesh* mesh = nullptr;
  std::vector<std::uint32_t> face_colors;    ///< #F, or empty when vertex_colors is used
  std::vector<std::uint32_t> vertex_colors;  ///< #V (interpolated)
  std::vector<std::array<int, 2>> seams;     ///< vertex pairs
  std::vector<std::array<int, 2>> boundary;  ///< vertex pairs
  std::vector<std::array<int, 2>> cables;    ///< vertex pairs of the ridge and valley cables (drawn over the seams)
  double seam_width = 2.0;                   ///< pixels at height 800
  std::uint32_t seam_color = 0x1E1E1E;
  const std::vector<Anchor>* anchors = nullptr;
  double mast_foot_z = 0;                    ///< masts (AnchorKind::Mast) drawn down to this height
  const PreviewSupports* supports = nullptr;
  /// Mirror planes, each as its section with the mesh's bounding box (drawn dashed, never hidden).
  std::vector<std::vector<Vec3>> mirror_planes;
};

}  // namespace

std::vector<std::array<int, 2>> seam_cable_pairs(const DesignResult& r) {
  std::vector<std::array<int, 2>> out;
  for (const CableSpan& c : r.cables)
    if (c.seam_cable >= 0)
      for (size_t i = 0; i + 1 < c.vertices.size(); ++i) out.push_back({c.vertices[i], c.vertices[i + 1]});
  return out;
}

std::vector<Vec3> plane_section(const TriMesh& m, const SymmetryPlane& plane) {
  const Vec3 lo = m.V.colwise().minCoeff().transpose(), hi = m.V.colwise().maxCoeff().transpose();
  std::vector<Vec3> pts;
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 4; ++c) {  // the 4 box edges along `axis`
      Vec3 a = lo, b = lo;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      a[u] = b[u] = (c & 1) ? hi[u] : lo[u];
      a[w] = b[w] = (c & 2) ? hi[w] : lo[w];
      b[axis] = hi[axis];
      const double da = plane.signed_distance(a), db = plane.signed_distance(b);
      if ((da < 0) != (db < 0) && da != db) pts.push_back(a + (da / (da - db)) * (b - a));
    }
  if (pts.size() < 3) return {};
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : pts) centre += p;
  centre /= static_cast<double>(pts.size());
  const Vec3 e1 = (pts[0] - centre).normalized(), e2 = plane.normal.cross(e1);
  std::sort(pts.begin(), pts.end(), [&](const Vec3& a, const Vec3& b) {
    return std::atan2((a - centre).dot(e2), (a - centre).dot(e1)) < std::atan2((b - centre).dot(e2), (b - centre).dot(e1));
  });
  return pts;
}

namespace {

/// Lambert factor of a face seen through R (two-sided, light from the upper left front).
double lambert(const Eigen::Matrix3d& R, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = R * (b - a).cross(c - a);
  const double len = n.norm();
  if (!(len > 0)) return 0.6;
  static const Vec3 light = Vec3(-0.35, 0.55, 1.0).normalized();
  return 0.32 + 0.68 * std::fabs(n.dot(light)) / len;
}

void rasterize_scene(Raster& raster, const View& view, const Scene& s, const PixelRect& clip, bool shade) {
  const TriMesh& m = *s.mesh;
  std::vector<Vec3> P(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) P[v] = view.project(m.vertex(v));
  for (int f = 0; f < m.num_faces(); ++f) {
    const int i = m.F(f, 0), j = m.F(f, 1), k = m.F(f, 2);
    const Vec3 p[3] = {P[i], P[j], P[k]};
    const double l = shade ? lambert(view.R, m.vertex(i), m.vertex(j), m.vertex(k)) : 1.0;
    std::uint32_t c[3];
    if (!s.vertex_colors.empty()) {
      c[0] = scaled(s.vertex_colors[i], l), c[1] = scaled(s.vertex_colors[j], l), c[2] = scaled(s.vertex_colors[k], l);
    } else {
      c[0] = c[1] = c[2] = scaled(s.face_colors[f], l);
    }
    raster.triangle(p, c, clip);
  }
}

/// Appends the visible pieces of segment a-b (world) to the current Cairo path.
void visible_segment(cairo_t* cr, const Raster& raster, const View& view, const Vec3& a, const Vec3& b, double tol) {
  const Vec3 pa = view.project(a), pb = view.project(b);
  const double len = (pb - pa).head<2>().norm();
  const int n = std::clamp(int(len / 5.0) + 1, 1, 400);
  for (int i = 0; i < n; ++i) {
    const Vec3 q0 = pa + (pb - pa) * (double(i) / n), q1 = pa + (pb - pa) * (double(i + 1) / n);
    const Vec3 mid = 0.5 * (q0 + q1);
    if (mid.z() + tol < raster.depth_at(mid.x(), mid.y())) continue;
    cairo_move_to(cr, q0.x(), q0.y());
    cairo_line_to(cr, q1.x(), q1.y());
  }
}

void overlay_scene(cairo_t* cr, const Raster& raster, const View& view, const Scene& s, double unit, double tol,
                   const PixelRect& clip) {
  const TriMesh& m = *s.mesh;
  cairo_save(cr);
  cairo_rectangle(cr, clip.x0, clip.y0, clip.x1 - clip.x0, clip.y1 - clip.y0);
  cairo_clip(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  // Mesh boundary: thin outline.
  for (const auto& e : s.boundary) visible_segment(cr, raster, view, m.vertex(e[0]), m.vertex(e[1]), tol);
  set_source(cr, 0x505458);
  cairo_set_line_width(cr, 1.0 * unit);
  cairo_stroke(cr);
  for (const auto& e : s.seams) visible_segment(cr, raster, view, m.vertex(e[0]), m.vertex(e[1]), tol);
  set_source(cr, s.seam_color);
  cairo_set_line_width(cr, s.seam_width * unit);
  cairo_stroke(cr);
  for (const auto& e : s.cables) visible_segment(cr, raster, view, m.vertex(e[0]), m.vertex(e[1]), tol);
  set_source(cr, kCableColor);
  cairo_set_line_width(cr, 2.0 * s.seam_width * unit);
  cairo_stroke(cr);
  if (s.supports) {
    for (const auto& p : s.supports->poles) visible_segment(cr, raster, view, p[0], p[1], tol);
    set_source(cr, 0x3A3A3A);
    cairo_set_line_width(cr, 4.0 * unit);
    cairo_stroke(cr);
    for (const auto& p : s.supports->ropes) visible_segment(cr, raster, view, p[0], p[1], tol);
    set_source(cr, 0x1F4E9A);
    cairo_set_line_width(cr, 1.5 * unit);
    cairo_stroke(cr);
  }
  if (!s.mirror_planes.empty()) {
    const double dash[2] = {8.0 * unit, 5.0 * unit};
    cairo_set_dash(cr, dash, 2, 0);
    for (const auto& poly : s.mirror_planes) {
      for (size_t i = 0; i < poly.size(); ++i) {
        const Vec3 p = view.project(poly[i]);
        i == 0 ? cairo_move_to(cr, p.x(), p.y()) : cairo_line_to(cr, p.x(), p.y());
      }
      cairo_close_path(cr);
    }
    set_source(cr, 0xC0392B);
    cairo_set_line_width(cr, 1.5 * unit);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (s.anchors) {
    const double rad = 5.0 * unit;
    for (const Anchor& a : *s.anchors) {
      const Vec3 p = view.project(a.position);
      const bool visible = p.z() + tol >= raster.depth_at(p.x(), p.y());
      if (a.kind == AnchorKind::Mast) {  // a mast: a line down to its foot, a triangle at the head
        const Vec3 foot = view.project(Vec3(a.position.x(), a.position.y(), s.mast_foot_z));
        set_source(cr, 0x6E4B1F);
        cairo_set_line_width(cr, 3.0 * unit);
        cairo_move_to(cr, foot.x(), foot.y());
        cairo_line_to(cr, p.x(), p.y());
        cairo_stroke(cr);
        cairo_move_to(cr, p.x(), p.y() - 1.3 * rad);
        cairo_line_to(cr, p.x() + 1.2 * rad, p.y() + 0.8 * rad);
        cairo_line_to(cr, p.x() - 1.2 * rad, p.y() + 0.8 * rad);
        cairo_close_path(cr);
        set_source(cr, 0x6E4B1F);
        cairo_fill_preserve(cr);
        set_source(cr, 0xFFFFFF);
        cairo_set_line_width(cr, 1.5 * unit);
        cairo_stroke(cr);
        continue;
      }
      if (a.kind == AnchorKind::Edge) {  // a rigid edge or mast ring: a row of small blue dots
        cairo_arc(cr, p.x(), p.y(), 0.45 * rad, 0, 2 * kPi);
        set_source(cr, 0x1F4E9A, visible ? 1.0 : 0.45);
        cairo_fill(cr);
        continue;
      }
      if (a.kind == AnchorKind::Fixed)
        cairo_rectangle(cr, p.x() - rad, p.y() - rad, 2 * rad, 2 * rad);
      else
        cairo_arc(cr, p.x(), p.y(), rad, 0, 2 * kPi);
      set_source(cr, visible ? 0x101010 : 0xFFFFFF, visible ? 1.0 : 0.7);
      cairo_fill_preserve(cr);
      set_source(cr, visible ? 0xFFFFFF : 0x101010);
      cairo_set_line_width(cr, 1.5 * unit);
      cairo_stroke(cr);
    }
  }
  cairo_restore(cr);
}

// ---------------------------------------------------------------- cairo helpers

/// A Cairo context drawing on an RgbImage in place (RGB24 has the same layout).
class Canvas {
public:
  explicit Canvas(RgbImage& img) {
    const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, img.width);
    if (stride != img.width * 4) throw IOError("preview: unexpected Cairo stride");
    surface_ = cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(img.pixels.data()),
                                                   CAIRO_FORMAT_RGB24, img.width, img.height, stride);
    cr_ = cairo_create(surface_);
    // No hinting: with it, Cairo's glyphs depend on the sizes the process drew
    // text at before (the FreeType face is shared), so one preview's bytes
    // would depend on what was drawn earlier (another design, a PDF).
    cairo_font_options_t* fo = cairo_font_options_create();
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
    cairo_set_font_options(cr_, fo);
    cairo_font_options_destroy(fo);
    cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~Canvas() {
    cairo_destroy(cr_);
    cairo_surface_flush(surface_);
    cairo_surface_destroy(surface_);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  cairo_t* get() const { return cr_; }

private:
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

void text(cairo_t* cr, double x, double y, double size, const std::string& s, std::uint32_t color = kText,
          bool bold = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  set_source(cr, color);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

double text_width(cairo_t* cr, double size, const std::string& s) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

std::string patch_label(int id) {
  std::string s = "P";  // (not "P" + to_string: GCC 12 -Wrestrict false positive)
  s += std::to_string(id);
  return s;
}

std::string plural(int n, const std::string& noun) {
  std::string s = std::to_string(n);
  s += ' ';
  s += noun;
  if (n != 1) s += noun.back() == 'h' ? "es" : "s";
  return s;
}

void draw_header(cairo_t* cr, const PreviewFrame& fr, double unit, const std::string& title, bool two_panels) {
  const double y = fr.header.y0 + 0.68 * (fr.header.y1 - fr.header.y0);
  text(cr, fr.header.x0 + 16 * unit, y, 18 * unit, title, kText, true);
  if (two_panels) {
    text(cr, fr.three_quarter.x0 + 16 * unit, fr.three_quarter.y0 + 16 * unit, 13 * unit, "three-quarter view",
         0x60646A);
    text(cr, fr.top.x0 + 16 * unit, fr.top.y0 + 16 * unit, 13 * unit, "top view", 0x60646A);
    set_source(cr, 0xC8CCD2);
    cairo_set_line_width(cr, 1.0);
    cairo_move_to(cr, fr.top.x0 + 0.5, fr.top.y0 + 8 * unit);
    cairo_line_to(cr, fr.top.x0 + 0.5, fr.top.y1 - 8 * unit);
    cairo_stroke(cr);
  }
}

/// Heat colour bar in the footer from 0 to red_value, ticks every `step`,
/// labelled in tick_unit.
void draw_heat_legend(cairo_t* cr, const PreviewFrame& fr, double unit, double red_value, double step,
                      const std::string& caption, const std::string& stats, const std::string& tick_unit = "%") {
  const double x0 = fr.footer.x0 + 24 * unit, y0 = fr.footer.y0 + 26 * unit;
  const double w = 420 * unit, h = 16 * unit;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    set_source(cr, heat_color((i + 0.5) / n));
    cairo_rectangle(cr, x0 + w * i / n, y0, w / n + 0.6, h);
    cairo_fill(cr);
  }
  set_source(cr, 0x505458);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, x0, y0, w, h);
  cairo_stroke(cr);
  text(cr, x0, y0 - 8 * unit, 13 * unit, caption);
  const int ticks = int(std::lround(red_value / step));
  for (int i = 0; i <= ticks; ++i) {
    const double v = i * step, x = x0 + w * v / red_value;
    cairo_move_to(cr, x, y0 + h);
    cairo_line_to(cr, x, y0 + h + 4 * unit);
    cairo_stroke(cr);
    const std::string label = (step < 1 ? format_double("%.1f", v) : format_double("%.0f", v)) + tick_unit + (i == ticks ? "+" : "");
    text(cr, x - 0.5 * text_width(cr, 12 * unit, label), y0 + h + 17 * unit, 12 * unit, label);
  }
  text(cr, x0 + w + 40 * unit, y0 + 0.8 * h, 14 * unit, stats);
}

std::vector<std::array<int, 2>> boundary_pairs(const Topology& t) {
  std::vector<std::array<int, 2>> out;
  for (int e = 0; e < t.num_edges(); ++e)
    if (t.is_boundary_edge(e)) out.push_back({t.edges(e, 0), t.edges(e, 1)});
  return out;
}

std::vector<std::array<int, 2>> seam_pairs(const DesignResult& r, const Topology& t) {
  std::vector<std::array<int, 2>> out;
  if (static_cast<int>(r.layout.seam_edge.size()) == t.num_edges()) {
    for (int e = 0; e < t.num_edges(); ++e)
      if (r.layout.seam_edge[e] && !t.is_boundary_edge(e)) out.push_back({t.edges(e, 0), t.edges(e, 1)});
    return out;
  }
  const int nv = r.target.num_vertices();
  for (const auto& p : r.paths) {
    for (size_t i = 0; i + 1 < p.vertices.size(); ++i) {
      const int a = p.vertices[i], b = p.vertices[i + 1];
      if (a >= 0 && b >= 0 && a < nv && b < nv) out.push_back({a, b});
    }
    if (p.closed && p.vertices.size() > 2) out.push_back({p.vertices.back(), p.vertices.front()});
  }
  return out;
}

/// Renders both views of a scene and calls `legend` to draw the footer.
RgbImage render_scene(const Scene& s, const PreviewOptions& o, const std::string& title,
                      const std::function<void(cairo_t*, const PreviewFrame&, double)>& legend) {
  const PreviewFrame fr = preview_frame(o);
  const double unit = o.height / 800.0;
  std::vector<Vec3> pts;
  pts.reserve(s.mesh->num_vertices() + 16);
  for (int v = 0; v < s.mesh->num_vertices(); ++v) pts.push_back(s.mesh->vertex(v));
  if (s.anchors)
    for (const Anchor& a : *s.anchors) {
      pts.push_back(a.position);
      if (a.kind == AnchorKind::Mast) pts.emplace_back(a.position.x(), a.position.y(), s.mast_foot_z);
    }
  if (s.supports)
    for (const auto* segs : {&s.supports->poles, &s.supports->ropes})
      for (const auto& seg : *segs) pts.push_back(seg[0]), pts.push_back(seg[1]);
  double diag = 0;
  if (!pts.empty()) {
    Vec3 lo = pts[0], hi = pts[0];
    for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    diag = (hi - lo).norm();
  }
  const double tol = 0.01 * std::max(diag, 1e-12);
  Eigen::Matrix3d top = Eigen::Matrix3d::Identity();
  const View v3 = fit_view(three_quarter_axes(o.azimuth_deg, o.elevation_deg), pts, fr.three_quarter);
  const View vt = fit_view(top, pts, fr.top);
  Raster raster(o.width, o.height, o.supersample, kBackground);
  rasterize_scene(raster, v3, s, fr.three_quarter, true);
  rasterize_scene(raster, vt, s, fr.top, false);
  RgbImage img = raster.resolve();
  {
    Canvas canvas(img);
    cairo_t* cr = canvas.get();
    overlay_scene(cr, raster, v3, s, unit, tol, fr.three_quarter);
    overlay_scene(cr, raster, vt, s, unit, tol, fr.top);
    draw_header(cr, fr, unit, title, true);
    if (legend) legend(cr, fr, unit);
  }
  return img;
}

std::vector<std::uint32_t> layout_face_colors(const DesignResult& r) {
  std::vector<std::uint32_t> c(r.target.num_faces());
  for (int f = 0; f < r.target.num_faces(); ++f)
    c[f] = rgb(patch_color(r.layout.face_patch.size() ? r.layout.face_patch[f] : 0));
  return c;
}

int count_patches(const DesignResult& r) {
  int n = 0;
  for (int f = 0; f < r.layout.face_patch.size(); ++f) n = std::max(n, r.layout.face_patch[f] + 1);
  return n;
}

// ---------------------------------------------------------------- patterns

struct PlacedPattern {
  const PatchMap* map = nullptr;
  Eigen::Vector2d lo, hi;   ///< uv bbox
  Eigen::Vector2d shift;    ///< added to uv - lo
};

/// Shelf layout of the pattern boxes (in id order) with the aspect ratio that
/// fits rect best; returns the overall extent.
Eigen::Vector2d shelf_layout(std::vector<PlacedPattern>& ps, double rect_w, double rect_h) {
  if (ps.empty()) return {1, 1};
  double max_w = 0, sum_w = 0, area = 0;
  for (const auto& p : ps) {
    const Eigen::Vector2d e = p.hi - p.lo;
    max_w = std::max(max_w, e.x()), sum_w += e.x(), area += e.x() * e.y();
  }
  const double gap = 0.04 * std::sqrt(area / ps.size());
  auto pack = [&](double row_w, bool apply) {
    double x = 0, y = 0, row_h = 0, width = 0;
    for (auto& p : ps) {
      const Eigen::Vector2d e = p.hi - p.lo;
      if (x > 0 && x + e.x() > row_w) y += row_h + gap, x = 0, row_h = 0;
      if (apply) p.shift = {x, y};
      x += e.x() + gap;
      width = std::max(width, x - gap);
      row_h = std::max(row_h, e.y());
    }
    return Eigen::Vector2d(width, y + row_h);
  };
  double best_w = sum_w + gap * ps.size(), best_scale = -1;
  for (int i = 0; i <= 60; ++i) {
    const double row_w = max_w + (sum_w + gap * ps.size() - max_w) * i / 60.0;
    const Eigen::Vector2d ext = pack(row_w, false).cwiseMax(1e-12);
    const double sc = std::min(rect_w / ext.x(), rect_h / ext.y());
    if (sc > best_scale * (1 + 1e-9)) best_scale = sc, best_w = row_w;
  }
  // Rows were laid out upwards in y; flip so the first row is at the top.
  const Eigen::Vector2d ext = pack(best_w, true);
  for (auto& p : ps) p.shift.y() = ext.y() - p.shift.y() - (p.hi - p.lo).y();
  return ext;
}

double nice_length(double target) {
  if (!(target > 0)) return 1;
  const double e = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * e <= target) return m * e;
  return e;
}

void draw_scale_bar(cairo_t* cr, const PreviewFrame& fr, double unit, double pixels_per_unit,
                    const std::string& units) {
  const double len = nice_length(200 * unit / std::max(pixels_per_unit, 1e-300));
  const double x0 = fr.footer.x1 - 24 * unit - len * pixels_per_unit, y0 = fr.footer.y0 + 40 * unit;
  set_source(cr, kText);
  cairo_set_line_width(cr, 3 * unit);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x0 + len * pixels_per_unit, y0);
  cairo_stroke(cr);
  const std::string label = format_double("%g", len) + " " + units;
  text(cr, x0, y0 - 8 * unit, 13 * unit, label);
}

void draw_pattern_overlay(RgbImage& img, const std::vector<PlacedPattern>& ps,
                          const std::function<Vec3(const PlacedPattern&, const Eigen::Vector2d&)>& pix,
                          const PreviewFrame& fr, double unit, double sc, const DesignResult& r);

RgbImage render_flat_patterns(const DesignResult& r, const PreviewOptions& o) {
  const PreviewFrame fr = preview_frame(o);
  const double unit = o.height / 800.0;
  std::vector<PlacedPattern> ps;
  for (const PatchMap& p : r.patterns) {
    if (p.uv.rows() == 0 || p.F.rows() == 0) continue;
    PlacedPattern q;
    q.map = &p;
    q.lo = p.uv.colwise().minCoeff().transpose();
    q.hi = p.uv.colwise().maxCoeff().transpose();
    ps.push_back(q);
  }
  const PixelRect& rect = fr.single;
  const double margin = 0.05;
  const double rw = (rect.x1 - rect.x0) * (1 - 2 * margin), rh = (rect.y1 - rect.y0) * (1 - 2 * margin);
  const Eigen::Vector2d ext = shelf_layout(ps, rw, rh).cwiseMax(1e-12);
  const double sc = std::min(rw / ext.x(), rh / ext.y());
  const double ox = 0.5 * (rect.x0 + rect.x1) - 0.5 * sc * ext.x(), oy = 0.5 * (rect.y0 + rect.y1) + 0.5 * sc * ext.y();
  auto pix = [&](const PlacedPattern& q, const Eigen::Vector2d& uv) {
    const Eigen::Vector2d w = uv - q.lo + q.shift;
    return Vec3(ox + sc * w.x(), oy - sc * w.y(), 0.0);
  };
  Raster raster(o.width, o.height, o.supersample, kBackground);
  for (const auto& q : ps) {
    const std::uint32_t c = rgb(patch_color(q.map->id));
    const std::uint32_t cc[3] = {c, c, c};
    for (int f = 0; f < q.map->F.rows(); ++f) {
      const Vec3 p[3] = {pix(q, q.map->uv.row(q.map->F(f, 0)).transpose()),
                         pix(q, q.map->uv.row(q.map->F(f, 1)).transpose()),
                         pix(q, q.map->uv.row(q.map->F(f, 2)).transpose())};
      raster.triangle(p, cc, rect);
    }
  }
  RgbImage img = raster.resolve();
  draw_pattern_overlay(img, ps, pix, fr, unit, sc, r);
  return img;
}

void draw_pattern_overlay(RgbImage& img, const std::vector<PlacedPattern>& ps,
                          const std::function<Vec3(const PlacedPattern&, const Eigen::Vector2d&)>& pix,
                          const PreviewFrame& fr, double unit, double sc, const DesignResult& r) {
  Canvas canvas(img);
  cairo_t* cr = canvas.get();
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (const auto& q : ps) {
    std::map<std::pair<int, int>, int> count;
    for (int f = 0; f < q.map->F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = q.map->F(f, k), b = q.map->F(f, (k + 1) % 3);
        ++count[{std::min(a, b), std::max(a, b)}];
      }
    for (const auto& [e, n] : count) {
      if (n != 1) continue;
      const Vec3 a = pix(q, q.map->uv.row(e.first).transpose()), b = pix(q, q.map->uv.row(e.second).transpose());
      cairo_move_to(cr, a.x(), a.y());
      cairo_line_to(cr, b.x(), b.y());
    }
    set_source(cr, 0x1E1E1E);
    cairo_set_line_width(cr, 1.5 * unit);
    cairo_stroke(cr);
    // Label at the area-weighted centroid of the pattern.
    Eigen::Vector2d cen = Eigen::Vector2d::Zero();
    double area = 0;
    for (int f = 0; f < q.map->F.rows(); ++f) {
      const Eigen::Vector2d a = q.map->uv.row(q.map->F(f, 0)), b = q.map->uv.row(q.map->F(f, 1)),
                            c = q.map->uv.row(q.map->F(f, 2));
      const double ar = 0.5 * std::fabs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
      cen += ar * (a + b + c) / 3, area += ar;
    }
    cen = area > 0 ? Eigen::Vector2d(cen / area) : Eigen::Vector2d(0.5 * (q.lo + q.hi));
    const Vec3 c = pix(q, cen);
    const std::string label = patch_label(q.map->id);
    const double size = std::clamp(0.25 * sc * std::min((q.hi - q.lo).x(), (q.hi - q.lo).y()), 9 * unit, 20 * unit);
    text(cr, c.x() - 0.5 * text_width(cr, size, label), c.y() + 0.35 * size, size, label);
  }
  draw_header(cr, fr, unit, "flat patterns: " + plural(static_cast<int>(ps.size()), "piece") + " (model units)", false);
  double area2 = 0;  // from uv (input units)
  for (const auto& q : ps)
    for (int f = 0; f < q.map->F.rows(); ++f) {
      const Eigen::Vector2d a = q.map->uv.row(q.map->F(f, 0)), b = q.map->uv.row(q.map->F(f, 1)),
                            c = q.map->uv.row(q.map->F(f, 2));
      area2 += 0.5 * std::fabs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    }
  text(cr, fr.footer.x0 + 24 * unit, fr.footer.y0 + 40 * unit, 14 * unit,
       "flat area " + format_double("%.4g", area2) + "   Avg D " + format_double("%.2f%%", r.summary.avg_distortion_pct) + "   Max D " +
           format_double("%.2f%%", r.summary.max_distortion_pct) + "   colours = patches, outlines = sewing lines");
  draw_scale_bar(cr, fr, unit, sc, "units");
}

void polygon_path(cairo_t* cr, const std::vector<Vec2>& poly, const std::function<Eigen::Vector2d(const Vec2&)>& pix) {
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d p = pix(poly[i]);
    if (i == 0)
      cairo_move_to(cr, p.x(), p.y());
    else
      cairo_line_to(cr, p.x(), p.y());
  }
  cairo_close_path(cr);
}

/// The roll in rows: a long roll is cut into n equal stretches drawn one
/// below the other (row k holds roll x in [k L / n, (k + 1) L / n]), n chosen
/// for the largest scale in the frame, at most 12 rows.
RgbImage render_roll(const PatternsResult& roll, const PreviewOptions& o) {
  const PreviewFrame fr = preview_frame(o);
  const double unit = o.height / 800.0;
  RgbImage img;
  img.width = o.width;
  img.height = o.height;
  img.pixels.assign(static_cast<size_t>(o.width) * o.height, kBackground);
  {
  Canvas canvas(img);
  cairo_t* cr = canvas.get();
  double len = roll.roll_length_mm, width = roll.roll_width_mm;
  for (const auto& p : roll.patterns)
    for (const Vec2& q : p.cut) len = std::max(len, q.x()), width = std::max(width, q.y());
  len = std::max(len, 1e-9), width = std::max(width, 1e-9);
  const PixelRect& rect = fr.single;
  const double margin = 0.04, gap = 0.25;  // between rows, in roll widths
  const double rw = (rect.x1 - rect.x0) * (1 - 2 * margin), rh = (rect.y1 - rect.y0) * (1 - 2 * margin);
  int rows = 1;
  double sc = 0;
  for (int n = 1; n <= 12; ++n) {
    const double s = std::min(rw / (len / n), rh / (n * width + (n - 1) * gap * width));
    if (s > sc * 1.05) sc = s, rows = n;
  }
  const double stretch = len / rows;
  const double block = rows * width + (rows - 1) * gap * width;
  const double ox = 0.5 * (rect.x0 + rect.x1) - 0.5 * sc * stretch;
  const double top = 0.5 * (rect.y0 + rect.y1) - 0.5 * sc * block;
  for (int row = 0; row < rows; ++row) {
    const double x0 = row * stretch, oy = top + sc * (row * (1 + gap) * width + width);
    auto pix = [&](const Vec2& p) { return Eigen::Vector2d(ox + sc * (p.x() - x0), oy - sc * p.y()); };
    set_source(cr, 0xFFFFFF);
    cairo_rectangle(cr, ox, oy - sc * roll.roll_width_mm, sc * stretch, sc * roll.roll_width_mm);
    cairo_fill_preserve(cr);
    set_source(cr, 0x808488);
    cairo_set_line_width(cr, 1.0 * unit);
    cairo_stroke(cr);
    if (rows > 1)
      text(cr, ox - 4 * unit - text_width(cr, 11 * unit, format_double("%.0f m", x0 / 1000)), oy - 0.5 * sc * width + 4 * unit,
           11 * unit, format_double("%.0f m", x0 / 1000));
    cairo_save(cr);
    cairo_rectangle(cr, ox, oy - sc * width - 2, sc * stretch, sc * width + 4);
    cairo_clip(cr);
    for (const Pattern& p : roll.patterns) {
      Vec2 lo, hi;
      polygon_bounds(p.cut, lo, hi);
      if (hi.x() < x0 || lo.x() > x0 + stretch) continue;
      const std::uint32_t c = rgb(patch_color(p.id));
      polygon_path(cr, p.cut, pix);
      set_source(cr, mixed(c, 0xFFFFFF, 0.55));
      cairo_fill_preserve(cr);
      set_source(cr, 0x505458);
      cairo_set_line_width(cr, 1.0 * unit);
      cairo_stroke(cr);
      polygon_path(cr, p.sew, pix);
      set_source(cr, c);
      cairo_fill_preserve(cr);
      set_source(cr, 0x1E1E1E);
      cairo_set_line_width(cr, 1.5 * unit);
      cairo_stroke(cr);
      set_source(cr, 0x990099);
      cairo_set_line_width(cr, 1.2 * unit);
      for (const auto& [a, b] : p.warp_arrow) {
        const Eigen::Vector2d pa = pix(a), pb = pix(b);
        cairo_move_to(cr, pa.x(), pa.y());
        cairo_line_to(cr, pb.x(), pb.y());
      }
      cairo_stroke(cr);
      Eigen::Vector2d cen = Eigen::Vector2d::Zero();
      for (const Vec2& q : p.sew) cen += q;
      if (!p.sew.empty()) cen /= double(p.sew.size());
      if (!p.labels.empty()) cen = p.labels[0].position;
      const Eigen::Vector2d at = pix(cen);
      const std::string label = p.name.empty() ? patch_label(p.id) : p.name;  // "P3.2" for a cloth panel
      const double size = std::clamp(0.25 * sc * width, 7 * unit, 13 * unit);
      text(cr, at.x() - 0.5 * text_width(cr, size, label), at.y() + 0.4 * size, size, label);
    }
    cairo_restore(cr);
  }
  draw_header(cr, fr, unit,
              "nested on the roll: " + plural(static_cast<int>(roll.patterns.size()), "piece") + ", roll " +
                  format_double("%.0f", roll.roll_width_mm) + " mm wide, " + format_double("%.0f", roll.roll_length_mm) + " mm used" +
                  (rows > 1 ? " (in " + std::to_string(rows) + " rows)" : ""),
              false);
  text(cr, fr.footer.x0 + 24 * unit, fr.footer.y0 + 40 * unit, 14 * unit,
       "utilization " + format_double("%.1f%%", 100 * roll.utilization) + "   method " + roll.nesting_method +
           "   light = cut line (with allowance), dark = sewing line, purple arrow = warp");
  draw_scale_bar(cr, fr, unit, sc, "mm");
  }
  return img;
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<unsigned char>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

PreviewFrame preview_frame(const PreviewOptions& o) {
  PreviewFrame fr;
  const int header = int(std::lround(0.05 * o.height)), footer = int(std::lround(0.1 * o.height));
  const int mid = o.width / 2;
  fr.header = {0, 0, o.width, header};
  fr.three_quarter = {0, header, mid, o.height - footer};
  fr.top = {mid, header, o.width, o.height - footer};
  fr.single = {0, header, o.width, o.height - footer};
  fr.footer = {0, o.height - footer, o.width, o.height};
  return fr;
}

std::uint32_t heat_color(double t) {
  if (!(t == t)) return kNoMap;
  t = std::clamp(t, 0.0, 1.0);
  static const double stops[][3] = {
      {255, 255, 255}, {255, 236, 150}, {253, 180, 80}, {240, 100, 45}, {210, 20, 20}};
  const double s = t * 4;
  const int i = std::min(int(s), 3);
  const double u = s - i;
  return rgb(int(std::lround(stops[i][0] * (1 - u) + stops[i + 1][0] * u)),
             int(std::lround(stops[i][1] * (1 - u) + stops[i + 1][1] * u)),
             int(std::lround(stops[i][2] * (1 - u) + stops[i + 1][2] * u)));
}

Eigen::VectorXd vertex_deviation_pct(const DesignResult& r) {
  if (r.membrane.num_vertices() != r.target.num_vertices())
    throw InvalidInputError("vertex_deviation_pct: membrane has " + std::to_string(r.membrane.num_vertices()) +
                            " vertices, target " + std::to_string(r.target.num_vertices()));
  const double diag = r.bbox_diagonal > 0 ? r.bbox_diagonal : 1.0;
  return 100.0 * (r.membrane.V - r.target.V).rowwise().norm() / diag;
}

Eigen::VectorXd face_stretch_pct(const DesignResult& r) {
  const int nf = r.membrane.num_faces(), nv = r.membrane.num_vertices();
  Eigen::VectorXd s = Eigen::VectorXd::Constant(nf, std::numeric_limits<double>::quiet_NaN());
  for (const PatchMap& p : r.patterns) {
    if (p.uv.rows() == 0) continue;
    const int nl = static_cast<int>(p.vertices.size());
    if (p.uv.rows() != nl || p.F.rows() != static_cast<int>(p.faces.size()))
      throw InvalidInputError("face_stretch_pct: patch " + std::to_string(p.id) + " has mismatched uv/F sizes");
    for (int f = 0; f < p.F.rows(); ++f) {
      const int gf = p.faces[f];
      if (gf < 0 || gf >= nf)
        throw InvalidInputError("face_stretch_pct: patch " + std::to_string(p.id) + " face " + std::to_string(gf) +
                                " out of range");
      double worst = 0;
      for (int k = 0; k < 3; ++k) {
        const int a = p.F(f, k), b = p.F(f, (k + 1) % 3);
        if (a < 0 || b < 0 || a >= nl || b >= nl || p.vertices[a] < 0 || p.vertices[a] >= nv ||
            p.vertices[b] < 0 || p.vertices[b] >= nv)
          throw InvalidInputError("face_stretch_pct: patch " + std::to_string(p.id) + " local face " +
                                  std::to_string(f) + " has a vertex out of range");
        const double l3 = (r.membrane.V.row(p.vertices[a]) - r.membrane.V.row(p.vertices[b])).norm();
        const double l2 = (p.uv.row(a) - p.uv.row(b)).norm();
        worst = std::max(worst, l2 > 0 ? std::fabs(l3 / l2 - 1) : std::numeric_limits<double>::infinity());
      }
      s[gf] = 100.0 * worst;
    }
  }
  return s;
}

RgbImage render_layout_preview(const DesignResult& r, const PreviewOptions& o, const PreviewSupports& supports) {
  check_options(o, "render_layout_preview");
  check_result(r, "render_layout_preview");
  const Topology t = build_topology(r.target);
  Scene s;
  s.mesh = &r.membrane;
  s.face_colors = layout_face_colors(r);
  s.seams = seam_pairs(r, t);
  s.cables = seam_cable_pairs(r);
  s.boundary = boundary_pairs(t);
  s.anchors = &r.anchors;
  s.mast_foot_z = r.ground_z;
  s.supports = &supports;
  for (const SymmetryPlane& pl : r.symmetry.planes) s.mirror_planes.push_back(plane_section(r.membrane, pl));
  const int np = count_patches(r);
  int fixed = 0, edge = 0;
  for (const Anchor& a : r.anchors) fixed += a.kind == AnchorKind::Fixed, edge += a.kind == AnchorKind::Edge;
  const int point_anchors = static_cast<int>(r.anchors.size()) - edge;
  std::string title = "layout: " + plural(np, "patch") + ", " + plural(point_anchors, "anchor");
  if (r.summary.masts > 0) title += " (" + plural(r.summary.masts, "mast") + ")";
  if (edge > 0) title += ", " + std::to_string(edge) + " held by rigid edges";
  if (!r.symmetry.planes.empty())
    title += ", " + plural(static_cast<int>(r.symmetry.planes.size()), "mirror plane") + " (dashed), " +
             plural(r.summary.distinct_patterns, "distinct pattern");
  if (!supports.poles.empty() || !supports.ropes.empty())
    title += ", " + plural(static_cast<int>(supports.poles.size()), "pole") + ", " +
             plural(static_cast<int>(supports.ropes.size()), "rope");
  if (!r.valid) title += "  (no valid design: " + r.reason + ")";
  return render_scene(s, o, title, [&](cairo_t* cr, const PreviewFrame& fr, double unit) {
    double x = fr.footer.x0 + 24 * unit;
    const double y = fr.footer.y0 + 22 * unit, sw = 16 * unit;
    const int shown = std::min(np, 24);
    for (int i = 0; i < shown; ++i) {
      set_source(cr, rgb(patch_color(i)));
      cairo_rectangle(cr, x, y, sw, sw);
      cairo_fill_preserve(cr);
      set_source(cr, 0x505458);
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
      const std::string label = patch_label(i);
      text(cr, x + sw + 4 * unit, y + 0.8 * sw, 12 * unit, label);
      x += sw + 10 * unit + text_width(cr, 12 * unit, label);
    }
    if (np > shown) text(cr, x, y + 0.8 * sw, 12 * unit, "+" + std::to_string(np - shown) + " more");
    // Symbols.
    const double y2 = y + 36 * unit;
    double x2 = fr.footer.x0 + 24 * unit;
    set_source(cr, 0x1E1E1E);
    cairo_set_line_width(cr, 2 * unit);
    cairo_move_to(cr, x2, y2 - 4 * unit);
    cairo_line_to(cr, x2 + 28 * unit, y2 - 4 * unit);
    cairo_stroke(cr);
    text(cr, x2 + 34 * unit, y2, 12 * unit, "seams (" + format_double("%.2f", r.summary.seam_length) + " diagonals)");
    x2 += 240 * unit;
    if (r.summary.seam_cables > 0) {
      set_source(cr, kCableColor);
      cairo_set_line_width(cr, 4 * unit);
      cairo_move_to(cr, x2, y2 - 4 * unit);
      cairo_line_to(cr, x2 + 28 * unit, y2 - 4 * unit);
      cairo_stroke(cr);
      text(cr, x2 + 34 * unit, y2, 12 * unit, "ridge/valley cable (" + std::to_string(r.summary.seam_cables) + ")");
      x2 += 220 * unit;
    }
    cairo_arc(cr, x2 + 5 * unit, y2 - 4 * unit, 5 * unit, 0, 2 * kPi);
    set_source(cr, 0x101010);
    cairo_fill(cr);
    text(cr, x2 + 16 * unit, y2, 12 * unit, "anchor (" + std::to_string(point_anchors - fixed - r.summary.masts) + ")");
    x2 += 130 * unit;
    // Ground anchors always; masts and rigid edges when there are any.
    if (fixed > 0 || (r.summary.masts == 0 && edge == 0)) {
      cairo_rectangle(cr, x2, y2 - 9 * unit, 10 * unit, 10 * unit);
      set_source(cr, 0x101010);
      cairo_fill(cr);
      text(cr, x2 + 16 * unit, y2, 12 * unit, "ground anchor (" + std::to_string(fixed) + ")");
      x2 += 170 * unit;
    }
    if (r.summary.masts > 0) {
      cairo_move_to(cr, x2 + 5 * unit, y2 - 11 * unit);
      cairo_line_to(cr, x2 + 11 * unit, y2 + 1 * unit);
      cairo_line_to(cr, x2 - 1 * unit, y2 + 1 * unit);
      cairo_close_path(cr);
      set_source(cr, 0x6E4B1F);
      cairo_fill(cr);
      text(cr, x2 + 16 * unit, y2, 12 * unit, "mast (" + std::to_string(r.summary.masts) + ")");
      x2 += 100 * unit;
    }
    if (edge > 0) {
      for (int k = 0; k < 3; ++k) cairo_arc(cr, x2 + (2 + 4 * k) * unit, y2 - 4 * unit, 2 * unit, 0, 2 * kPi);
      set_source(cr, 0x1F4E9A);
      cairo_fill(cr);
      text(cr, x2 + 16 * unit, y2, 12 * unit, "rigid edge (" + std::to_string(edge) + " vertices)");
      x2 += 190 * unit;
    }
    text(cr, x2, y2, 12 * unit, "hollow = hidden behind the surface");
    x2 += 260 * unit;
    text(cr, x2, y2, 12 * unit,
         "Avg E " + format_double("%.2f%%", r.summary.avg_error_pct) + "  Max E " + format_double("%.2f%%", r.summary.max_error_pct) +
             "  Avg D " + format_double("%.2f%%", r.summary.avg_distortion_pct) + "  Max D " +
             format_double("%.2f%%", r.summary.max_distortion_pct));
  });
}

// The membrane with thin grey seams and boundary, for the heat-map previews.
Scene heat_scene(const DesignResult& r) {
  const Topology t = build_topology(r.target);
  Scene s;
  s.mesh = &r.membrane;
  s.seams = seam_pairs(r, t);
  s.boundary = boundary_pairs(t);
  s.seam_width = 1.2;
  s.seam_color = 0x404448;
  return s;
}

RgbImage render_error_preview(const DesignResult& r, const PreviewOptions& o) {
  check_options(o, "render_error_preview");
  check_result(r, "render_error_preview");
  const Eigen::VectorXd e = vertex_deviation_pct(r);
  Scene s = heat_scene(r);
  s.vertex_colors.resize(e.size());
  for (int v = 0; v < e.size(); ++v) s.vertex_colors[v] = heat_color(e[v] / o.error_red_pct);
  const double mx = e.size() ? e.maxCoeff() : 0, mean = e.size() ? e.mean() : 0;
  return render_scene(s, o, "deviation from the target |membrane - target| per vertex",
                      [&](cairo_t* cr, const PreviewFrame& fr, double unit) {
                        draw_heat_legend(cr, fr, unit, o.error_red_pct, o.error_red_pct >= 2 ? 1.0 : 0.5,
                                         "% of the bbox diagonal (red = " + format_double("%g", o.error_red_pct) + "%)",
                                         "vertices: max " + format_double("%.2f%%", mx) + "  mean " + format_double("%.2f%%", mean) +
                                             "    two-sided: Avg E " + format_double("%.2f%%", r.summary.avg_error_pct) +
                                             "  Max E " + format_double("%.2f%%", r.summary.max_error_pct));
                      });
}

RgbImage render_distortion_preview(const DesignResult& r, const PreviewOptions& o) {
  check_options(o, "render_distortion_preview");
  check_result(r, "render_distortion_preview");
  const Eigen::VectorXd d = face_stretch_pct(r);
  Scene s = heat_scene(r);
  s.face_colors.resize(d.size());
  double mx = 0, sum = 0;
  int n = 0;
  for (int f = 0; f < d.size(); ++f) {
    s.face_colors[f] = heat_color(d[f] / o.distortion_red_pct);
    if (d[f] == d[f]) mx = std::max(mx, d[f]), sum += d[f], ++n;
  }
  const int unmapped = static_cast<int>(d.size()) - n;
  return render_scene(s, o, "distortion of the flat patterns: edge stretch max |l3D/l2D - 1| per triangle",
                      [&](cairo_t* cr, const PreviewFrame& fr, double unit) {
                        std::string stats = "triangles: max " + format_double("%.2f%%", mx) + "  mean " +
                                            format_double("%.2f%%", n ? sum / n : 0.0);
                        if (unmapped) stats += "   grey: " + std::to_string(unmapped) + " faces without a flat map";
                        draw_heat_legend(cr, fr, unit, o.distortion_red_pct, o.distortion_red_pct >= 2 ? 1.0 : 0.2,
                                         "edge stretch in % (red = " + format_double("%g", o.distortion_red_pct) + "%)", stats);
                      });
}

namespace {

// Max over each face's edges of the extra bend (share = false: degrees) or of
// its share of the edge's crease limit (share = true).
Eigen::VectorXd face_max_extra_bend(const DesignResult& r, bool share, const char* fn) {
  check_result(r, fn);
  const Topology t = build_topology(r.target);
  // The smoothness rule's own bends and reference (physics/smoothness.hpp).
  const bool equilibrium = r.equilibrium.num_vertices() == r.target.num_vertices();
  const SmoothnessResult sm = measure_smoothness(r.membrane.V, r.target.V, r.target.F, t, {}, {},
                                                 equilibrium ? r.equilibrium.V : Eigen::MatrixX3d());
  const SmoothnessOptions rule;
  Eigen::VectorXd face = Eigen::VectorXd::Zero(r.membrane.num_faces());
  for (int e = 0; e < t.num_edges(); ++e) {
    const double ref = sm.reference_bend_deg(e);
    double v = std::max(0.0, sm.bend_deg(e) - ref);
    if (share) v /= crease_limit_deg(ref, rule);
    for (int k = 0; k < 2; ++k)
      if (t.edge_faces(e, k) >= 0) face(t.edge_faces(e, k)) = std::max(face(t.edge_faces(e, k)), v);
  }
  return face;
}

}  // namespace

Eigen::VectorXd face_extra_bend_deg(const DesignResult& r) { return face_max_extra_bend(r, false, "face_extra_bend_deg"); }

Eigen::VectorXd face_crease_share(const DesignResult& r) { return face_max_extra_bend(r, true, "face_crease_share"); }

RgbImage render_smoothness_preview(const DesignResult& r, const PreviewOptions& o) {
  check_options(o, "render_smoothness_preview");
  const Eigen::VectorXd b = face_crease_share(r);
  Scene s = heat_scene(r);
  s.face_colors.resize(b.size());
  for (int f = 0; f < b.size(); ++f) s.face_colors[f] = heat_color(b[f]);
  const SmoothnessStats& sm = r.summary.smoothness;
  return render_scene(s, o, "smoothness: extra bend of the membrane over the target or the equilibrium membrane",
                      [&](cairo_t* cr, const PreviewFrame& fr, double unit) {
                        const SmoothnessOptions rule;
                        draw_heat_legend(cr, fr, unit, 100.0, 25.0,
                                         "% of the crease limit, max(" + format_double("%g", rule.crease_allowance_deg) +
                                             " deg, the reference bend) over the reference (red = creased)",
                                         std::string(sm.smooth ? "smooth" : "CREASED") + ": mean bend " +
                                             format_double("%.2f", sm.mean_deg) + " (reference " +
                                             format_double("%.2f", sm.reference_mean_deg) + ", limit " +
                                             format_double("%.2f", sm.mean_limit_deg) + ")  creased edges " +
                                             std::to_string(sm.creased) + " of " + std::to_string(sm.edges),
                                         "%");
                      });
}

RgbImage render_face_map(const TriMesh& m, const std::vector<std::uint32_t>& face_colors, const FaceMapLegend& legend,
                         const PreviewOptions& o) {
  check_options(o, "render_face_map");
  if (static_cast<int>(face_colors.size()) != m.num_faces())
    throw InvalidInputError("render_face_map: one colour per face expected");
  const Topology t = build_topology(m);
  Scene s;
  s.mesh = &m;
  s.face_colors = face_colors;
  s.boundary = boundary_pairs(t);
  return render_scene(s, o, legend.title, [&](cairo_t* cr, const PreviewFrame& fr, double unit) {
    draw_heat_legend(cr, fr, unit, legend.red_value, legend.step, legend.caption, legend.stats, legend.tick_unit);
  });
}

RgbImage render_patterns_preview(const DesignResult& r, const PreviewOptions& o, const PatternsResult* roll) {
  check_options(o, "render_patterns_preview");
  if (roll && !roll->patterns.empty()) return render_roll(*roll, o);
  return render_flat_patterns(r, o);
}

std::vector<unsigned char> encode_png(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height)
    throw InvalidInputError("encode_png: image of " + std::to_string(image.width) + "x" +
                            std::to_string(image.height) + " has " + std::to_string(image.pixels.size()) + " pixels");
  RgbImage copy = image;  // Cairo wants mutable data
  cairo_surface_t* surface =
      cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(copy.pixels.data()), CAIRO_FORMAT_RGB24,
                                          copy.width, copy.height, copy.width * 4);
  std::vector<unsigned char> out;
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface, append_bytes, &out);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) throw IOError(std::string("encode_png: ") + cairo_status_to_string(st));
  return out;
}

std::vector<PreviewFile> write_previews(const std::string& dir, const DesignResult& r, const PreviewOptions& o,
                                        const PreviewSupports& supports, const PatternsResult* roll) {
  std::vector<PreviewFile> files;
  files.push_back({"preview-layout.png", "Patch layout, seams and anchors",
                   encode_png(render_layout_preview(r, o, supports))});
  files.push_back({"preview-error.png", "Deviation from the target (% of the diagonal, red = " +
                                            format_double("%g", o.error_red_pct) + "%)",
                   encode_png(render_error_preview(r, o))});
  files.push_back({"preview-distortion.png",
                   "Edge stretch of the flat patterns (red = " + format_double("%g", o.distortion_red_pct) + "%)",
                   encode_png(render_distortion_preview(r, o))});
  files.push_back({"preview-smoothness.png",
                   "Extra bend of the membrane over the target or the membrane in equilibrium, as a share of "
                   "the crease limit (red = creased)",
                   encode_png(render_smoothness_preview(r, o))});
  files.push_back({"preview-patterns.png", roll ? "Patterns nested on the roll" : "Flat patterns",
                   encode_png(render_patterns_preview(r, o, roll))});
  for (const auto& f : files) write_preview_file(dir, f);
  return files;
}

void write_preview_file(const std::string& dir, const PreviewFile& preview) {
  const std::string path = dir + "/" + preview.name;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(preview.png.data()), static_cast<std::streamsize>(preview.png.size()));
  out.flush();
  if (!out) throw IOError("cannot write " + path);
}

}  // namespace velum
