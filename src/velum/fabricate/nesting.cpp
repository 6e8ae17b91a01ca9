// Roll nesting: libnest2d on inflated convex hulls, verified with Clipper,
// with a shelf packer as the fallback. See nesting.hpp.
#include "velum/fabricate/nesting.hpp"
#include "velum/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/fabricate/clipper_units.hpp"
#include "velum/fabricate/nesting/nest.hpp"
#include "velum/fabricate/polygon2d.hpp"

namespace velum {
namespace {

Vec2 rotate(const Vec2& p, double r) {
  const double c = std::cos(r), s = std::sin(r);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

std::vector<Vec2> transformed(const std::vector<Vec2>& poly, const RollPlacement& pl) {
  std::vector<Vec2> out;
  out.reserve(poly.size());
  for (const Vec2& p : poly) out.push_back(pl.apply(p));
  return out;
}

std::vector<double> allowed_rotations(const NestOptions& o) {
  if (!o.free_rotation) return {0.0, kPi};
  std::vector<double> r;
  for (int k = 0; k < o.rotation_steps; ++k) r.push_back(2 * kPi * k / o.rotation_steps);
  return r;
}

/// Extent across the roll of the part rotated by r.
double y_extent(const std::vector<Vec2>& hull, double r) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec2& p : hull) {
    const double y = rotate(p, r).y();
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  return hi - lo;
}

void check_inputs(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& o) {
  if (!(o.roll_width_mm > 0) || !std::isfinite(o.roll_width_mm))
    throw InvalidInputError("nest_on_roll: roll width must be positive, got " + std::to_string(o.roll_width_mm));
  if (!(o.spacing_mm >= 0) || !std::isfinite(o.spacing_mm))
    throw InvalidInputError("nest_on_roll: spacing must be >= 0, got " + std::to_string(o.spacing_mm));
  if (o.free_rotation && (o.rotation_steps < 1 || o.rotation_steps > 360))
    throw InvalidInputError("nest_on_roll: rotation_steps must be in [1,360], got " +
                            std::to_string(o.rotation_steps));
  if (!(o.accuracy >= 0 && o.accuracy <= 1))
    throw InvalidInputError("nest_on_roll: accuracy must be in [0,1], got " + std::to_string(o.accuracy));
  if (o.libnest2d_max_parts < 0)
    throw InvalidInputError("nest_on_roll: libnest2d_max_parts must be >= 0, got " + std::to_string(o.libnest2d_max_parts));
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    const auto& poly = outlines[i];
    if (poly.size() < 3) throw InvalidInputError("nest_on_roll: part " + std::to_string(i) + " has fewer than 3 points");
    for (const Vec2& p : poly)
      if (!p.allFinite()) throw InvalidInputError("nest_on_roll: part " + std::to_string(i) + " has a non-finite point");
    if (!(std::abs(polygon_area(poly)) > 0))
      throw InvalidInputError("nest_on_roll: part " + std::to_string(i) + " has zero area");
  }
}

/// Rotation (among the allowed ones, 0 first) at which the part fits across the roll, or NaN.
double fitting_rotation(const std::vector<Vec2>& hull, const NestOptions& o) {
  for (double r : allowed_rotations(o))
    if (y_extent(hull, r) + o.spacing_mm <= o.roll_width_mm * (1 - 1e-9)) return r;
  return std::numeric_limits<double>::quiet_NaN();
}

void finish(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& o, NestResult& r) {
  double max_x = 0, area = 0;
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    for (const Vec2& p : outlines[i]) max_x = std::max(max_x, r.placements[i].apply(p).x());
    area += std::abs(polygon_area(outlines[i]));
  }
  r.roll_length_mm = outlines.empty() ? 0.0 : max_x + 0.5 * o.spacing_mm;
  r.utilization = r.roll_length_mm > 0 ? area / (o.roll_width_mm * r.roll_length_mm) : 0.0;
}

/// Empty string when the placement is valid: all parts inside the roll
/// (half the spacing from its edges), no two closer than the spacing.
std::string verify(const std::vector<std::vector<Vec2>>& outlines, const std::vector<RollPlacement>& pl,
                   const NestOptions& o) {
  const double tol = 0.01;  // mm: integer rounding in libnest2d and Clipper
  const std::size_t n = outlines.size();
  std::vector<ClipperLib::Paths> grown(n);
  std::vector<Vec2> lo(n), hi(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto placed = transformed(outlines[i], pl[i]);
    polygon_bounds(placed, lo[i], hi[i]);
    if (lo[i].y() < 0.5 * o.spacing_mm - tol || hi[i].y() > o.roll_width_mm - 0.5 * o.spacing_mm + tol ||
        lo[i].x() < -tol)
      return "part " + std::to_string(i) + " leaves the roll";
    ClipperLib::ClipperOffset off;
    off.ArcTolerance = 0.005 * kClipperUnitsPerMm;
    ClipperLib::Path path = to_path(placed);
    if (!ClipperLib::Orientation(path)) ClipperLib::ReversePath(path);
    off.AddPath(path, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
    off.Execute(grown[i], (0.5 * o.spacing_mm - tol) * kClipperUnitsPerMm);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (lo[i].x() > hi[j].x() + o.spacing_mm || lo[j].x() > hi[i].x() + o.spacing_mm ||
          lo[i].y() > hi[j].y() + o.spacing_mm || lo[j].y() > hi[i].y() + o.spacing_mm)
        continue;
      ClipperLib::Clipper c;
      c.AddPaths(grown[i], ClipperLib::ptSubject, true);
      c.AddPaths(grown[j], ClipperLib::ptClip, true);
      ClipperLib::Paths common;
      c.Execute(ClipperLib::ctIntersection, common, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      double a = 0;
      for (const auto& p : common) a += std::abs(ClipperLib::Area(p));
      if (a > 1.0)  // um^2
        return "parts " + std::to_string(i) + " and " + std::to_string(j) + " overlap";
    }
  return {};
}

}  // namespace

Vec2 RollPlacement::apply(const Vec2& p) const { return rotate(p, rotation) + translation; }

bool fits_across_roll(const std::vector<Vec2>& outline, const NestOptions& o) {
  return outline.size() >= 3 && !std::isnan(fitting_rotation(convex_hull(outline), o));
}

NestResult shelf_pack(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& o) {
  check_inputs(outlines, o);
  const std::size_t n = outlines.size();
  NestResult r;
  r.method = "shelf";
  r.placements.resize(n);
  std::vector<Vec2> lo(n), hi(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double rot = fitting_rotation(convex_hull(outlines[i]), o);
    if (std::isnan(rot))
      throw InvalidInputError("shelf_pack: part " + std::to_string(i) + " does not fit across the roll (" +
                              std::to_string(o.roll_width_mm) + " mm)");
    r.placements[i].rotation = rot;
    polygon_bounds(transformed(outlines[i], r.placements[i]), lo[i], hi[i]);
  }
  // Columns across the roll, parts by decreasing length along the roll, each
  // into the first column with room left ("first fit decreasing"): a column
  // is as long as its first part, so the later ones always fit its length.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return hi[a].x() - lo[a].x() > hi[b].x() - lo[b].x();
  });
  const double s = o.spacing_mm;
  struct Column {
    double x, length, y;
  };
  std::vector<Column> columns;
  for (std::size_t i : order) {
    const double w = hi[i].x() - lo[i].x(), h = hi[i].y() - lo[i].y();
    auto it = std::find_if(columns.begin(), columns.end(),
                           [&](const Column& c) { return c.y + h + 0.5 * s <= o.roll_width_mm; });
    if (it == columns.end()) {
      const double x = columns.empty() ? 0.5 * s : columns.back().x + columns.back().length + s;
      columns.push_back({x, w, 0.5 * s});
      it = columns.end() - 1;
    }
    r.placements[i].translation += Vec2(it->x - lo[i].x(), it->y - lo[i].y());
    it->y += h + s;
  }
  finish(outlines, o, r);
  return r;
}

NestResult nest_on_roll(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& o) {
  check_inputs(outlines, o);
  const std::size_t n = outlines.size();
  std::vector<std::vector<Vec2>> hulls(n);
  for (std::size_t i = 0; i < n; ++i) {
    hulls[i] = convex_hull(outlines[i]);
    if (std::isnan(fitting_rotation(hulls[i], o))) {
      Vec2 lo, hi;
      polygon_bounds(hulls[i], lo, hi);
      throw InvalidInputError("nest_on_roll: part " + std::to_string(i) + " (" + std::to_string(hi.x() - lo.x()) +
                              " x " + std::to_string(hi.y() - lo.y()) + " mm) does not fit across the roll (" +
                              std::to_string(o.roll_width_mm) + " mm wide, spacing " +
                              std::to_string(o.spacing_mm) + " mm) at any allowed rotation");
    }
  }
  if (!o.use_libnest2d || n == 0) return shelf_pack(outlines, o);
  if (o.libnest2d_max_parts > 0 && n > static_cast<std::size_t>(o.libnest2d_max_parts)) {
    NestResult s = shelf_pack(outlines, o);
    s.message = std::to_string(n) + " parts, more than the " + std::to_string(o.libnest2d_max_parts) +
                " libnest2d takes: shelf packer";
    return s;
  }

  // Inflate each hull by half the spacing (mitred: it contains the round
  // offset) plus 2 um for rounding, take the hull again in integers (exactly
  // convex) and centre it on the origin, where libnest2d rotates it.
  std::vector<nesting::IPolygon> parts(n);
  std::vector<Vec2> centre(n);
  double total_length = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ClipperLib::ClipperOffset off;
    off.MiterLimit = 2.0;
    off.AddPath(to_path(hulls[i]), ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
    ClipperLib::Paths grown;
    off.Execute(grown, 0.5 * o.spacing_mm * kClipperUnitsPerMm + 2.0);
    std::vector<Vec2> pts;
    for (const auto& path : grown)
      for (const auto& p : path) pts.emplace_back(static_cast<double>(p.X), static_cast<double>(p.Y));
    const std::vector<Vec2> h = convex_hull(pts);
    Vec2 lo, hi;
    polygon_bounds(h, lo, hi);
    centre[i] = Vec2(std::round(0.5 * (lo.x() + hi.x())), std::round(0.5 * (lo.y() + hi.y())));
    for (const Vec2& p : h)
      parts[i].push_back({static_cast<long long>(p.x() - centre[i].x()), static_cast<long long>(p.y() - centre[i].y())});
    total_length += (hi - lo).norm();
  }
  nesting::Libnest2dOptions lo;
  lo.bin_width = static_cast<long long>(std::floor(o.roll_width_mm * kClipperUnitsPerMm));
  lo.bin_length = static_cast<long long>(std::ceil(total_length + o.roll_width_mm * kClipperUnitsPerMm));
  lo.rotations = allowed_rotations(o);
  lo.accuracy = o.accuracy;
  std::vector<nesting::Placement> raw;
  std::string message;
  const bool ok = nesting::nest_with_libnest2d(parts, lo, raw, message);

  NestResult r;
  r.method = "libnest2d";
  if (ok) {
    r.placements.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (raw[i].bin != 0) {
        message = "libnest2d put part " + std::to_string(i) + " in bin " + std::to_string(raw[i].bin);
        break;
      }
      // p_scaled = p*S - c goes to R (p*S - c) + d, so p -> R p + (d - R c) / S.
      RollPlacement& pl = r.placements[i];
      pl.rotation = raw[i].rotation;
      const Vec2 d(static_cast<double>(raw[i].dx), static_cast<double>(raw[i].dy));
      pl.translation = (d - rotate(centre[i], pl.rotation)) / kClipperUnitsPerMm;
    }
    if (message.empty()) message = verify(outlines, r.placements, o);
    if (!message.empty()) message = "libnest2d result rejected: " + message;
  }
  if (!message.empty()) {
    NestResult s = shelf_pack(outlines, o);
    s.fallback = true;
    s.message = message;
    return s;
  }
  finish(outlines, o, r);
  return r;
}

}  // namespace velum
