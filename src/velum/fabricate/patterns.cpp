// Patterns from flattened pieces: outline, orientation, compensation,
// allowance (Clipper), seams, marks, labels, nesting. See patterns.hpp.
#include "velum/fabricate/patterns.hpp"
#include "velum/core/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <tuple>

#include "velum/core/errors.hpp"
#include "velum/fabricate/clipper_units.hpp"
#include "velum/fabricate/panels.hpp"

namespace velum {
namespace {

std::string piece_name(const PatternPiece& p) { return "piece P" + std::to_string(p.id); }

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

/// The outer polygon of largest area among Clipper's output, counter-clockwise.
std::vector<Vec2> largest_outer(const ClipperLib::Paths& paths) {
  const ClipperLib::Path* best = nullptr;
  double best_area = 0;
  for (const auto& p : paths) {
    const double a = ClipperLib::Area(p);
    if (a > best_area) {
      best_area = a;
      best = &p;
    }
  }
  return best ? from_path(*best) : std::vector<Vec2>{};
}

ClipperLib::JoinType join_type(AllowanceJoin j) {
  switch (j) {
    case AllowanceJoin::miter: return ClipperLib::jtMiter;
    case AllowanceJoin::square: return ClipperLib::jtSquare;
    default: return ClipperLib::jtRound;
  }
}

/// Direction (radians in the piece frame) to lay along the warp.
double choose_warp_angle(const std::vector<Vec2>& poly, PatternOrientation mode) {
  double a = 0;
  if (mode == PatternOrientation::as_given) return 0;
  if (mode == PatternOrientation::principal_axes) {
    // Second area moments about the centroid (Green's theorem).
    const Vec2 c = polygon_centroid(poly);
    double ixx = 0, iyy = 0, ixy = 0;
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 p = poly[i] - c, q = poly[(i + 1) % n] - c;
      const double w = p.x() * q.y() - q.x() * p.y();
      ixx += w * (p.y() * p.y() + p.y() * q.y() + q.y() * q.y());
      iyy += w * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x());
      ixy += w * (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y());
    }
    // Covariance-like matrix of the area: [iyy ixy/2; ixy/2 ixx] up to a common factor.
    Eigen::Matrix2d m;
    m << iyy / 12, ixy / 24, ixy / 24, ixx / 12;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m);
    const Vec2 major = es.eigenvectors().col(1);
    a = std::atan2(major.y(), major.x());
  } else {
    // Minimal-area bounding rectangle: one side lies on a hull edge.
    const std::vector<Vec2> hull = convex_hull(poly);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < hull.size(); ++i) {
      Vec2 e = hull[(i + 1) % hull.size()] - hull[i];
      if (e.norm() <= 0) continue;
      e.normalize();
      const Vec2 f(-e.y(), e.x());
      double lo_e = 1e300, hi_e = -1e300, lo_f = 1e300, hi_f = -1e300;
      for (const Vec2& p : hull) {
        lo_e = std::min(lo_e, p.dot(e));
        hi_e = std::max(hi_e, p.dot(e));
        lo_f = std::min(lo_f, p.dot(f));
        hi_f = std::max(hi_f, p.dot(f));
      }
      const double area = (hi_e - lo_e) * (hi_f - lo_f);
      if (area < best * (1 - 1e-9)) {
        best = area;
        const Vec2 longer = (hi_e - lo_e) >= (hi_f - lo_f) ? e : f;
        a = std::atan2(longer.y(), longer.x());
      }
    }
  }
  // Canonical in (-pi/2, pi/2]: the nesting may add 180 degrees anyway.
  return wrap_angle(a, kPi);
}

/// A maximal run of boundary edges with one seam id on one piece.
struct Run {
  int piece = -1;
  int seam = -1;
  int first = 0;  // first edge index
  int count = 0;  // number of edges
  bool closed = false;
  bool forward = true;
  std::tuple<int, int, int> key;  // seam, low end, high end (closed: seam, start, -1)
  double length = 0;              // mm, sewing line
};

/// Point and unit tangent at arc length s along the run (counter-clockwise).
void point_on_run(const std::vector<Vec2>& sew, const Run& run, double s, Vec2& p, Vec2& t) {
  const int b = static_cast<int>(sew.size());
  double acc = 0;
  for (int k = 0; k < run.count; ++k) {
    const Vec2& a = sew[(run.first + k) % b];
    const Vec2& c = sew[(run.first + k + 1) % b];
    const double l = (c - a).norm();
    if (acc + l >= s || k == run.count - 1) {
      const double u = l > 0 ? std::clamp((s - acc) / l, 0.0, 1.0) : 0.0;
      p = a + u * (c - a);
      t = l > 0 ? Vec2((c - a) / l) : Vec2(1, 0);
      return;
    }
    acc += l;
  }
  p = sew[run.first % b];
  t = Vec2(1, 0);
}

double edge_allowance(const PatternPiece& piece, int edge, double allowance, double hem) {
  return piece.edge_seam[edge] >= 0 ? allowance : hem;
}

/// Cut line: the sewing line grown by the per-edge allowance (seam or hem).
std::vector<Vec2> offset_outline(const std::vector<Vec2>& sew, const PatternPiece& piece, double allowance,
                                 double hem, AllowanceJoin join) {
  std::vector<double> a(sew.size());
  for (std::size_t i = 0; i < sew.size(); ++i) a[i] = edge_allowance(piece, static_cast<int>(i), allowance, hem);
  return grow_by_allowance(sew, a, join);
}

void validate(const std::vector<PatternPiece>& pieces, const PatternOptions& o) {
  auto bad = [](const std::string& m) { throw InvalidInputError("make_patterns: " + m); };
  if (!(o.scale > 0) || !std::isfinite(o.scale)) bad("scale must be positive, got " + std::to_string(o.scale));
  if (!(o.allowance_mm >= 0) || !std::isfinite(o.allowance_mm))
    bad("allowance must be >= 0 mm, got " + std::to_string(o.allowance_mm));
  if (!std::isfinite(o.hem_mm)) bad("hem allowance must be finite");
  if (!std::isfinite(o.panel_overlap_mm)) bad("panel overlap must be finite");
  if (o.nest && (!(o.nesting.roll_width_mm > 0) || !std::isfinite(o.nesting.roll_width_mm)))
    bad("roll width must be positive, got " + std::to_string(o.nesting.roll_width_mm));
  if (o.nest && (!(o.nesting.spacing_mm >= 0) || !std::isfinite(o.nesting.spacing_mm)))
    bad("spacing must be >= 0, got " + std::to_string(o.nesting.spacing_mm));
  for (double s : {o.warp_shrink_percent, o.weft_shrink_percent})
    if (!(s >= 0 && s < 50)) bad("shrink percentages must be in [0, 50), got " + std::to_string(s));
  if (!(o.mark_spacing_mm > 0)) bad("mark spacing must be positive, got " + std::to_string(o.mark_spacing_mm));
  if (!(o.notch_length_mm >= 0)) bad("notch length must be >= 0");
  if (!(o.seam_label_height_mm > 0)) bad("seam label height must be positive");
  if (!(o.patch_label_height_mm >= 0)) bad("patch label height must be >= 0");
  std::set<int> ids;
  for (const PatternPiece& p : pieces) {
    const std::string name = piece_name(p);
    if (!ids.insert(p.id).second) bad("two pieces have the id " + std::to_string(p.id));
    const std::size_t b = p.boundary.size();
    if (b < 3) bad(name + " has a boundary of " + std::to_string(b) + " vertices");
    if (p.edge_seam.size() != b)
      bad(name + ": edge_seam has " + std::to_string(p.edge_seam.size()) + " entries, boundary " + std::to_string(b));
    if (!p.corner.empty() && p.corner.size() != b)
      bad(name + ": corner has " + std::to_string(p.corner.size()) + " entries, boundary " + std::to_string(b));
    if (!p.edge_rigid.empty() && p.edge_rigid.size() != b)
      bad(name + ": edge_rigid has " + std::to_string(p.edge_rigid.size()) + " entries, boundary " + std::to_string(b));
    for (std::size_t i = 0; i < p.edge_rigid.size(); ++i)
      if (p.edge_rigid[i] && p.edge_seam[i] >= 0) bad(name + ": edge " + std::to_string(i) + " is both a seam and a rigid edge");
    const bool has_seam = std::any_of(p.edge_seam.begin(), p.edge_seam.end(), [](int s) { return s >= 0; });
    if (p.boundary_global.size() != b && (has_seam || !p.boundary_global.empty()))
      bad(name + ": boundary_global has " + std::to_string(p.boundary_global.size()) + " entries, boundary " +
          std::to_string(b) + " (needed to match seams)");
    for (std::size_t i = 0; i < b; ++i) {
      const int v = p.boundary[i];
      if (v < 0 || v >= p.uv.rows())
        bad(name + ": boundary vertex " + std::to_string(i) + " = uv row " + std::to_string(v) + " out of range");
      if (!p.uv.row(v).allFinite()) bad(name + ": uv row " + std::to_string(v) + " is not finite");
    }
  }
  // Symmetry: an image names a representative, which is not an image itself.
  std::map<int, const PatternPiece*> by_id;
  for (const PatternPiece& p : pieces) by_id[p.id] = &p;
  for (const PatternPiece& p : pieces) {
    const std::string name = piece_name(p);
    if (p.mirror_of == -1) {
      if (p.mirrored) bad(name + ": mirrored is set but mirror_of is -1 (no piece to be the mirror image of)");
      continue;
    }
    const std::string of = "mirror_of = " + std::to_string(p.mirror_of);
    if (p.mirror_of == p.id) bad(name + ": " + of + " names the piece itself");
    const auto it = by_id.find(p.mirror_of);
    if (it == by_id.end()) bad(name + ": " + of + " names no piece (-1 for a pattern of its own)");
    if (it->second->mirror_of != -1)
      bad(name + ": " + of + ", but P" + std::to_string(p.mirror_of) + " is itself the image of P" +
          std::to_string(it->second->mirror_of) + " (name the representative)");
  }
}

/// Angle in (-pi/2, pi/2], equal modulo pi.
double canonical_angle(double a) {
  a = std::remainder(a, kPi);  // [-pi/2, pi/2]
  if (a <= -kPi / 2) a += kPi;
  return a;
}

/// Outline of a piece in mm (its uv boundary scaled).
std::vector<Vec2> outline_mm(const PatternPiece& piece, double to_mm) {
  const int b = static_cast<int>(piece.boundary.size());
  std::vector<Vec2> raw(b);
  for (int i = 0; i < b; ++i) raw[i] = to_mm * piece.uv.row(piece.boundary[i]).transpose();
  return raw;
}

/// Symmetry of the parts: mirror_of / mirrored from the pieces, the part of
/// the representative each image part repeats (mirror_panel), copies, and the
/// patch labels ("P2 x2", "P5 = P2 mirrored"). Parts in the frame before
/// nesting (offset zero), so a point maps to uv by linear^-1.
void mark_symmetry(const std::vector<PatternPiece>& pieces, const PatternOptions& o, PatternsResult& result) {
  const std::size_t np = pieces.size();
  std::vector<Pattern>& parts = result.patterns;
  const int nparts = static_cast<int>(parts.size());
  std::map<int, int> index_of;
  for (std::size_t k = 0; k < np; ++k) index_of[pieces[k].id] = static_cast<int>(k);
  std::vector<std::vector<int>> parts_of(np);
  for (int i = 0; i < nparts; ++i) {
    Pattern& p = parts[i];
    const PatternPiece& piece = pieces[p.piece];
    p.mirror_of = piece.mirror_of;
    p.mirrored = piece.mirror_of >= 0 && piece.mirrored;
    p.mirror_panel = -1;
    p.copies = 1;
    parts_of[p.piece].push_back(i);
  }
  result.num_distinct = static_cast<int>(
      std::count_if(pieces.begin(), pieces.end(), [](const PatternPiece& p) { return p.mirror_of < 0; }));
  std::vector<int> source(nparts, -1);  // image part -> the representative's part it repeats
  for (std::size_t k = 0; k < np; ++k) {
    const PatternPiece& piece = pieces[k];
    if (piece.mirror_of < 0) continue;
    const int r = index_of.at(piece.mirror_of);
    const std::string what = "pattern P" + std::to_string(piece.id) + " (image of P" + std::to_string(piece.mirror_of) + ")";
    double area_k = 0, area_r = 0;
    for (int i : parts_of[k]) area_k += parts[i].sew_area_mm2;
    for (int j : parts_of[r]) area_r += parts[j].sew_area_mm2;
    if (std::abs(area_k - area_r) > 1e-6 * std::max(area_k, area_r))
      result.warnings.push_back(what + ": its area differs from P" + std::to_string(piece.mirror_of) + "'s by " +
                                std::to_string(100 * std::abs(area_k - area_r) / std::max(area_r, 1e-300)) +
                                "%: not an exact image");
    const std::vector<int>& mine = parts_of[k];
    const std::vector<int>& theirs = parts_of[r];
    std::vector<int> match(mine.size(), -1);
    if (mine.size() == 1 && theirs.size() == 1 && parts[mine[0]].panel == 0 && parts[theirs[0]].panel == 0) {
      match[0] = theirs[0];  // whole patterns: the input says they are images
    } else if (mine.size() == theirs.size()) {
      // Panels: the centroid of an image panel, mapped through uv (u negated
      // for a reflection) into the representative's frame, is the centroid of
      // the panel it repeats, which has the same area.
      std::set<int> used;
      for (std::size_t a = 0; a < mine.size(); ++a) {
        const Pattern& p = parts[mine[a]];
        Vec2 uv = p.linear.inverse() * (polygon_centroid(p.sew) - p.offset);
        if (p.mirrored) uv.x() = -uv.x();
        for (int j : theirs) {
          const Pattern& q = parts[j];
          const Vec2 x = q.linear * uv + q.offset;
          const double tol = 1e-4 * std::sqrt(std::abs(q.sew_area_mm2)) + 0.01;
          if (!used.count(j) && (x - polygon_centroid(q.sew)).norm() <= tol &&
              std::abs(p.sew_area_mm2 - q.sew_area_mm2) <= 1e-4 * std::abs(q.sew_area_mm2)) {
            match[a] = j;
            used.insert(j);
            break;
          }
        }
      }
    }
    if (std::find(match.begin(), match.end(), -1) != match.end()) {
      result.warnings.push_back(what + " was split into cloth panels differently from P" +
                                std::to_string(piece.mirror_of) + ": its panels are labelled and cut on their own");
      continue;
    }
    for (std::size_t a = 0; a < mine.size(); ++a) {
      source[mine[a]] = match[a];
      parts[mine[a]].mirror_panel = parts[match[a]].panel;
      ++parts[match[a]].copies;
    }
  }
  for (int i = 0; i < nparts; ++i) {
    Pattern& p = parts[i];
    if (p.labels.empty()) continue;
    PatternLabel& label = p.labels[0];
    if (source[i] >= 0)
      label.text = p.name + " = " + parts[source[i]].name + (p.mirrored ? " mirrored" : "");
    else if (p.copies > 1)
      label.text = p.name + " x" + std::to_string(p.copies);
    else
      continue;
    if (o.patch_label_height_mm <= 0) {
      // Keep a long label within the pattern: about 0.6 em per character,
      // at most 1.8 x the clearance wide (what the plain "P12.3" gets).
      const double clearance = distance_to_boundary(label.position, p.sew);
      const double fit = 3.0 * clearance / static_cast<double>(label.text.size());
      label.height_mm = std::min(label.height_mm, std::max(5.0, fit));
    }
  }
}

/// The warp arrow of a part before nesting (warp along +x): on the
/// horizontal chord of the sewing line a little below the patch label (within
/// the label's clearance circle, so inside the part), 60% of the chord long
/// and at most 1 m, with barbs at both ends.
std::vector<std::array<Vec2, 2>> warp_arrow(const Pattern& p) {
  if (p.sew.size() < 3 || p.labels.empty()) return {};
  const PatternLabel& label = p.labels[0];
  const double clearance = distance_to_boundary(label.position, p.sew);
  const Vec2 at = label.position - Vec2(0, std::min(0.6 * clearance, label.height_mm + 0.2 * clearance));
  double x0 = 0, x1 = 0;
  if (!(clearance > 0) || !horizontal_chord(p.sew, at, x0, x1)) return {};
  const double length = std::min(0.6 * (x1 - x0), 1000.0);
  const double mid = std::clamp(at.x(), x0 + 0.5 * length, x1 - 0.5 * length);
  const Vec2 a(mid - 0.5 * length, at.y()), b(mid + 0.5 * length, at.y());
  const double barb = std::min(0.15 * length, 50.0);
  const Vec2 back = barb * Vec2(std::cos(0.45), std::sin(0.45));  // about 26 degrees off the shaft
  return {{a, b},
          {b, b + Vec2(-back.x(), back.y())}, {b, b + Vec2(-back.x(), -back.y())},
          {a, a + Vec2(back.x(), back.y())}, {a, a + Vec2(back.x(), -back.y())}};
}

}  // namespace

double millimetres_per(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::mm: return 1.0;
    case LengthUnit::cm: return 10.0;
    case LengthUnit::m: return 1000.0;
    case LengthUnit::in: return 25.4;
  }
  return 1.0;
}

std::string_view to_string(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::mm: return "mm";
    case LengthUnit::cm: return "cm";
    case LengthUnit::m: return "m";
    case LengthUnit::in: return "in";
  }
  return "mm";
}

LengthUnit parse_length_unit(std::string_view text) {
  for (LengthUnit u : {LengthUnit::mm, LengthUnit::cm, LengthUnit::m, LengthUnit::in})
    if (text == to_string(u)) return u;
  throw InvalidInputError("parse_length_unit: unknown unit '" + std::string(text) + "' (use mm, cm, m or in)");
}

std::vector<Vec2> grow_by_allowance(const std::vector<Vec2>& sew, const std::vector<double>& edge_allowance,
                                    AllowanceJoin join) {
  if (edge_allowance.size() != sew.size())
    throw InvalidInputError("grow_by_allowance: " + std::to_string(edge_allowance.size()) + " allowances for " +
                            std::to_string(sew.size()) + " edges");
  const int b = static_cast<int>(sew.size());
  const ClipperLib::Path poly = to_path(sew);
  double amax = 0;
  bool uniform = true;
  for (int i = 0; i < b; ++i) {
    const double a = edge_allowance[i];
    amax = std::max(amax, a);
    uniform &= a == edge_allowance[0];
  }
  if (amax <= 0) return sew;
  ClipperLib::Paths out;
  if (uniform) {
    ClipperLib::ClipperOffset off;
    off.ArcTolerance = 0.001 * kClipperUnitsPerMm;
    off.MiterLimit = 3.0;
    off.AddPath(poly, join_type(join), ClipperLib::etClosedPolygon);
    off.Execute(out, amax * kClipperUnitsPerMm);
    return largest_outer(out);
  }
  // Per edge class: union of the polygon, one rectangle per edge (pushed out
  // by its own allowance) and a join polygon at each convex vertex.
  ClipperLib::Paths parts{poly};
  auto add = [&](const std::vector<Vec2>& q) {
    if (q.size() >= 3) {
      ClipperLib::Path path = to_path(q);
      if (!ClipperLib::Orientation(path)) ClipperLib::ReversePath(path);
      parts.push_back(std::move(path));
    }
  };
  auto normal = [&](int e) {
    const Vec2 t = (sew[(e + 1) % b] - sew[e]).normalized();
    return Vec2(t.y(), -t.x());  // outward for a counter-clockwise loop
  };
  for (int e = 0; e < b; ++e) {
    const double a = edge_allowance[e];
    const Vec2 p = sew[e], q = sew[(e + 1) % b];
    if (a <= 0 || (q - p).norm() <= 0) continue;
    const Vec2 n = normal(e);
    add({p, q, q + a * n, p + a * n});
  }
  for (int i = 0; i < b; ++i) {
    const int e0 = (i + b - 1) % b, e1 = i;
    const double a0 = edge_allowance[e0], a1 = edge_allowance[e1];
    const Vec2 v = sew[i];
    if ((sew[i] - sew[e0]).norm() <= 0 || (sew[(i + 1) % b] - v).norm() <= 0) continue;
    const Vec2 n0 = normal(e0), n1 = normal(e1);
    const double turn = n0.x() * n1.y() - n0.y() * n1.x();  // > 0: convex vertex
    if (turn <= 1e-12 || std::max(a0, a1) <= 0) continue;
    if (a0 == a1 && join == AllowanceJoin::round) {
      // Sector from n0 to n1; chord error below 1 um.
      const double phi = std::atan2(turn, n0.dot(n1));
      const int steps = std::max(1, static_cast<int>(std::ceil(phi / (2 * std::acos(std::max(0.0, 1 - 0.001 / a0))))));
      std::vector<Vec2> fan{v};
      for (int s = 0; s <= steps; ++s) fan.push_back(v + a0 * rotation(phi * s / steps) * n0);
      add(fan);
      continue;
    }
    // Mitre: (x - v).n0 = a0 and (x - v).n1 = a1.
    Eigen::Matrix2d m;
    m << n0.x(), n0.y(), n1.x(), n1.y();
    const Vec2 x = v + m.inverse() * Vec2(a0, a1);
    if ((x - v).norm() <= 3 * std::max(a0, a1)) add({v, v + a0 * n0, x, v + a1 * n1});
    else add({v, v + a0 * n0, v + a1 * n1});
  }
  ClipperLib::Clipper uni;
  uni.AddPaths(parts, ClipperLib::ptSubject, true);
  uni.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return largest_outer(out);
}

namespace {

// 1. Every pattern's outline in mm with the warp along x, compensated, turned
// by 90 degrees when too wide for the roll along the warp; its cut line.
// Symmetry: representatives first, so an image can follow its
// representative's warp direction (mirrored) and its quarter turn.
void outline_patterns(const std::vector<PatternPiece>& pieces, const PatternOptions& o, double hem, PatternsResult& result) {
  const double to_mm = o.scale * millimetres_per(o.units);
  const std::size_t np = pieces.size();
  std::map<int, std::size_t> index_of;
  for (std::size_t k = 0; k < np; ++k) index_of[pieces[k].id] = k;
  std::vector<std::size_t> order;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t k = 0; k < np; ++k)
      if ((pieces[k].mirror_of < 0) == (pass == 0)) order.push_back(k);
  std::vector<double> own_angle(np, std::numeric_limits<double>::quiet_NaN());  // before a quarter turn
  std::vector<char> turned(np, 0);

  // 1. Outline in mm, warp along x, compensated; cut line.
  for (const std::size_t k : order) {
    const PatternPiece& piece = pieces[k];
    Pattern& pat = result.patterns[k];
    pat.id = piece.id;
    pat.piece = static_cast<int>(k);
    pat.name = "P" + std::to_string(piece.id);
    const int b = static_cast<int>(piece.boundary.size());
    const std::vector<Vec2> raw = outline_mm(piece, to_mm);
    const double area = polygon_area(raw);
    if (!(area > 0))
      throw InvalidInputError("make_patterns: " + piece_name(piece) + ": boundary is not counter-clockwise (signed area " +
                              std::to_string(area) + " mm^2)");
    {  // Simple polygon? A self-overlapping loop changes area under a non-zero union.
      // Compare integer areas with integer areas: rounding to 1 um moves the area.
      const ClipperLib::Path path = to_path(raw);
      ClipperLib::Paths simple;
      ClipperLib::SimplifyPolygon(path, simple, ClipperLib::pftNonZero);
      double a = 0;
      for (const auto& p : simple) a += ClipperLib::Area(p);
      const double a0 = ClipperLib::Area(path);
      if (simple.size() != 1 || std::abs(a - a0) > 1e-9 * std::abs(a0))
        throw InvalidInputError("make_patterns: " + piece_name(piece) + ": boundary intersects itself");
    }
    // A reflection u -> -u maps the direction a to pi - a: the image of the
    // representative's warp. (A congruent copy's uv may be turned against its
    // representative's in general, so it gets its own automatic choice.)
    const bool follows = !std::isfinite(piece.warp_angle) && piece.mirror_of >= 0 && piece.mirrored;
    const std::size_t rep = follows ? index_of.at(piece.mirror_of) : k;
    if (std::isfinite(piece.warp_angle)) pat.warp_angle = piece.warp_angle;
    else if (follows) pat.warp_angle = canonical_angle(kPi - own_angle[rep]);
    else pat.warp_angle = choose_warp_angle(raw, o.orientation);
    own_angle[k] = pat.warp_angle;
    const Eigen::Matrix2d shrink =
        Vec2(1 - o.warp_shrink_percent / 100, 1 - o.weft_shrink_percent / 100).asDiagonal();
    pat.linear = shrink * rotation(-pat.warp_angle) * to_mm;
    pat.sew.resize(b);
    for (int i = 0; i < b; ++i) pat.sew[i] = pat.linear * piece.uv.row(piece.boundary[i]).transpose();
    // Turn by 90 degrees a pattern whose warp orientation is too wide for the roll.
    if (o.nest) {
      auto width_needed = [&](const std::vector<Vec2>& cut) -> Vec2 {
        Vec2 lo, hi;
        polygon_bounds(cut, lo, hi);
        return Vec2(hi - lo) + Vec2::Constant(o.nesting.spacing_mm);
      };
      const Vec2 need = width_needed(offset_outline(pat.sew, piece, o.allowance_mm, hem, o.join));
      // A mirrored image is its representative's outline reflected across
      // the warp: the same widths, so the same decision (taken, not re-measured).
      const bool turn = follows ? turned[rep] != 0
                                : !o.nesting.free_rotation && need.y() > o.nesting.roll_width_mm &&
                                      need.x() <= o.nesting.roll_width_mm;
      if (turn) {
        turned[k] = 1;
        const Eigen::Matrix2d quarter = rotation(kPi / 2);
        pat.linear = quarter * pat.linear;
        for (Vec2& p : pat.sew) p = quarter * p;
        pat.warp_angle += kPi / 2;
        result.warnings.push_back("pattern P" + std::to_string(piece.id) +
                                  " turned by 90 degrees: along the warp it is wider than the roll");
      }
    }
    pat.cut = offset_outline(pat.sew, piece, o.allowance_mm, hem, o.join);
    pat.sew_area_mm2 = polygon_area(pat.sew);
    pat.cut_area_mm2 = polygon_area(pat.cut);
    pat.sew_perimeter_mm = polygon_perimeter(pat.sew);
  }
}

// 2. Seam runs and their pairing: both sides of each seam, their matching
// marks, names and labels.
void mark_seams(const std::vector<PatternPiece>& pieces, const PatternOptions& o, PatternsResult& result) {
  const std::size_t np = pieces.size();
  std::vector<Run> runs;
  for (std::size_t k = 0; k < np; ++k) {
    const PatternPiece& piece = pieces[k];
    const std::vector<Vec2>& sew = result.patterns[k].sew;
    const int b = static_cast<int>(piece.boundary.size());
    int start = 0;
    while (start < b && piece.edge_seam[start] == piece.edge_seam[(start + b - 1) % b]) ++start;
    const bool one_run = start == b;
    if (one_run) start = 0;
    for (int e = 0; e < b;) {
      const int i0 = (start + e) % b;
      const int s = piece.edge_seam[i0];
      int m = 0;
      while (e + m < b && piece.edge_seam[(start + e + m) % b] == s) ++m;
      e += m;
      if (s < 0) continue;
      Run run;
      run.piece = static_cast<int>(k);
      run.seam = s;
      run.first = i0;
      run.count = m;
      run.closed = one_run;
      const auto& g = piece.boundary_global;
      if (run.closed) {
        // Start at the lowest global id, towards its lower neighbour.
        int j = 0;
        for (int i = 1; i < b; ++i)
          if (g[i] < g[j]) j = i;
        run.first = j;
        run.forward = g[(j + 1) % b] < g[(j + b - 1) % b];
        run.key = {s, g[j], -1};
      } else {
        const int g0 = g[i0], g1 = g[(i0 + m) % b];
        if (g0 == g1)
          throw InvalidInputError("make_patterns: " + piece_name(piece) + ": seam " + std::to_string(s) +
                                  " starts and ends at the same global vertex " + std::to_string(g0));
        run.forward = g0 < g1;
        run.key = {s, std::min(g0, g1), std::max(g0, g1)};
      }
      for (int i = 0; i < m; ++i) run.length += (sew[(run.first + i + 1) % b] - sew[(run.first + i) % b]).norm();
      runs.push_back(run);
    }
  }
  std::map<std::tuple<int, int, int>, std::vector<int>> sides;
  std::map<int, int> runs_of_seam;
  for (int r = 0; r < static_cast<int>(runs.size()); ++r) sides[runs[r].key].push_back(r);
  for (const auto& [key, list] : sides) ++runs_of_seam[std::get<0>(key)];
  std::map<int, int> run_index;  // running count per seam id
  for (const auto& [key, list] : sides) {
    const int seam = std::get<0>(key);
    if (list.size() != 2 || runs[list[0]].piece == runs[list[1]].piece) {
      std::string where;
      for (int r : list) where += " P" + std::to_string(pieces[runs[r].piece].id);
      throw InvalidInputError("make_patterns: seam " + std::to_string(seam) + " (global vertices " +
                              std::to_string(std::get<1>(key)) + ".." + std::to_string(std::get<2>(key)) + ") has " +
                              std::to_string(list.size()) + " side(s) on" + where +
                              "; a seam needs one side on each of two different pieces");
    }
    const int run_no = run_index[seam]++;
    const std::string name = "S" + std::to_string(seam) + (runs_of_seam[seam] > 1 ? "." + std::to_string(run_no) : "");
    const double matched = 0.5 * (runs[list[0]].length + runs[list[1]].length);
    {
      const double diff = std::abs(runs[list[0]].length - runs[list[1]].length);
      result.worst_seam_mismatch_mm = std::max(result.worst_seam_mismatch_mm, diff);
      if (matched > 0) result.worst_seam_mismatch_pct = std::max(result.worst_seam_mismatch_pct, 100.0 * diff / matched);
    }
    const int intervals = std::max(1, static_cast<int>(std::ceil(matched / o.mark_spacing_mm - 1e-9)));
    ++result.num_seams;
    for (int side = 0; side < 2; ++side) {
      const Run& run = runs[list[side]];
      const Run& other = runs[list[1 - side]];
      Pattern& pat = result.patterns[run.piece];
      SeamSide ss;
      ss.seam = seam;
      ss.run = run_no;
      ss.name = name;
      ss.partner = pieces[other.piece].id;
      ss.first_edge = run.first;
      ss.num_edges = run.count;
      ss.forward = run.forward;
      ss.length_mm = run.length;
      ss.matched_length_mm = matched;
      ss.num_marks = intervals - 1;
      const double notch = o.allowance_mm > 0 ? std::min(o.notch_length_mm, 0.6 * o.allowance_mm) : -o.notch_length_mm;
      for (int k = 1; k < intervals; ++k) {
        const double t = static_cast<double>(k) / intervals;
        Vec2 p, tan;
        point_on_run(pat.sew, run, (run.forward ? t : 1 - t) * run.length, p, tan);
        const Vec2 out(tan.y(), -tan.x());  // outward normal of a counter-clockwise loop
        pat.marks.push_back({p, p + notch * out, MarkSegment::Kind::notch, seam, k});
      }
      // Seam label at mid-length, inside the sewing line, along the seam.
      Vec2 p, tan;
      point_on_run(pat.sew, run, 0.5 * run.length, p, tan);
      const Vec2 in(-tan.y(), tan.x());
      const double h = o.seam_label_height_mm;
      PatternLabel label;
      label.position = p + (0.9 * h + std::max(0.0, -notch)) * in;
      label.angle = std::atan2(tan.y(), tan.x());
      label.height_mm = h;
      label.text = name + " (P" + std::to_string(ss.partner) + ")";
      label.seam = seam;
      pat.labels.push_back(label);
      pat.seams.push_back(ss);
      result.num_marks += ss.num_marks;
    }
  }
}

// 2b. Rigid edges: a "keder" label at the middle of each run of them.
void label_rigid_edges(const std::vector<PatternPiece>& pieces, const PatternOptions& o, PatternsResult& result) {
  const std::size_t np = pieces.size();
  for (std::size_t k = 0; k < np; ++k) {
    const PatternPiece& piece = pieces[k];
    Pattern& pat = result.patterns[k];
    const int b = static_cast<int>(pat.sew.size());
    if (piece.edge_rigid.empty()) continue;
    auto rigid = [&](int i) { return piece.edge_rigid[((i % b) + b) % b] != 0; };
    int start = 0;  // a run starts after a non-rigid edge (all rigid: at 0)
    while (start < b && !(rigid(start) && !rigid(start - 1))) ++start;
    if (start == b) start = 0;
    for (int i = 0; i < b;) {
      const int e = (start + i) % b;
      if (!rigid(e)) {
        ++i;
        continue;
      }
      Run run;
      run.first = e;
      while (i < b && rigid(start + i)) ++run.count, ++i;
      for (int j = 0; j < run.count; ++j) run.length += (pat.sew[(e + j + 1) % b] - pat.sew[(e + j) % b]).norm();
      result.keder_length_mm += run.length;
      Vec2 p, tan;
      point_on_run(pat.sew, run, 0.5 * run.length, p, tan);
      const double h = o.seam_label_height_mm;
      PatternLabel label;
      label.position = p + 0.9 * h * Vec2(-tan.y(), tan.x());
      label.angle = std::atan2(tan.y(), tan.x());
      label.height_mm = h;
      label.text = "keder " + std::to_string(std::lround(run.length)) + " mm";
      label.rigid_edge = true;
      pat.labels.push_back(label);
    }
  }
}

// 3. Corner marks and the patch label.
void mark_corners(const std::vector<PatternPiece>& pieces, const PatternOptions& o, double hem, PatternsResult& result) {
  const std::size_t np = pieces.size();
  for (std::size_t k = 0; k < np; ++k) {
    const PatternPiece& piece = pieces[k];
    Pattern& pat = result.patterns[k];
    const int b = static_cast<int>(pat.sew.size());
    for (int i = 0; i < b; ++i) {
      const int prev = (i + b - 1) % b;
      const bool rigid_change = !piece.edge_rigid.empty() && piece.edge_rigid[prev] != piece.edge_rigid[i];
      const bool is_corner =
          (!piece.corner.empty() && piece.corner[i]) || piece.edge_seam[prev] != piece.edge_seam[i] || rigid_change;
      if (!is_corner) continue;
      const Vec2 t0 = (pat.sew[i] - pat.sew[prev]).normalized(), t1 = (pat.sew[(i + 1) % b] - pat.sew[i]).normalized();
      Vec2 n = Vec2(t0.y(), -t0.x()) + Vec2(t1.y(), -t1.x());
      if (n.norm() < 1e-9) n = Vec2(t0.y(), -t0.x());
      n.normalize();
      const double a = std::max(edge_allowance(piece, prev, o.allowance_mm, hem), edge_allowance(piece, i, o.allowance_mm, hem));
      const double len = a > 0 ? std::min(o.notch_length_mm, 0.6 * a) : -o.notch_length_mm;
      pat.marks.push_back({pat.sew[i], pat.sew[i] + len * n, MarkSegment::Kind::corner, -1, i});
    }
    double clearance = 0;
    const Vec2 pole = pole_of_inaccessibility(pat.sew, 0.5, &clearance);
    PatternLabel label;
    label.position = pole;
    label.height_mm = o.patch_label_height_mm > 0 ? o.patch_label_height_mm : std::clamp(0.6 * clearance, 5.0, 100.0);
    label.text = pat.name;
    pat.labels.insert(pat.labels.begin(), label);
  }
}

// 4. Cloth panels of the patterns that do not fit across the roll; then the
// symmetry of the parts (copies, labels) and the warp arrows.
void split_wide_patterns(const std::vector<PatternPiece>& pieces, const PatternOptions& o, double hem, PatternsResult& result) {
  const std::size_t np = pieces.size();
  result.num_patterns = static_cast<int>(np);
  result.panel_overlap_mm = o.panel_overlap_mm < 0 ? o.allowance_mm : o.panel_overlap_mm;
  if (o.nest && o.panels) {
    std::vector<Pattern> parts;
    for (std::size_t k = 0; k < np; ++k) {
      Pattern& pat = result.patterns[k];
      if (fits_across_roll(pat.cut, o.nesting)) {
        parts.push_back(std::move(pat));
        continue;
      }
      std::vector<Pattern> panels = split_into_panels(pat, pieces[k], o, hem, result.panel_overlap_mm, result);
      ++result.num_split;
      result.num_panels += static_cast<int>(panels.size());
      for (Pattern& q : panels) parts.push_back(std::move(q));
    }
    result.patterns = std::move(parts);
  }
  mark_symmetry(pieces, o, result);
  for (Pattern& p : result.patterns) p.warp_arrow = warp_arrow(p);
}

// 5. Nesting on the roll, then everything moved into the roll frame.
void place_on_roll(const PatternOptions& o, PatternsResult& result) {
  const std::size_t nparts = result.patterns.size();
  std::vector<RollPlacement> placements(nparts);
  if (o.nest && nparts > 0) {
    std::vector<std::vector<Vec2>> cuts;
    for (const Pattern& p : result.patterns) cuts.push_back(p.cut);
    NestResult nr = nest_on_roll(cuts, o.nesting);
    placements = nr.placements;
    result.roll_length_mm = nr.roll_length_mm;
    result.utilization = nr.utilization;
    result.nesting_method = nr.method;
    result.nesting_fallback = nr.fallback;
    result.nesting_message = nr.message;
  } else {
    // Side by side along x, bottoms on y = 0.
    double x = 0, area = 0, ymax = 0;
    for (std::size_t k = 0; k < nparts; ++k) {
      Vec2 lo, hi;
      polygon_bounds(result.patterns[k].cut, lo, hi);
      placements[k].translation = Vec2(x - lo.x(), -lo.y());
      x += hi.x() - lo.x() + o.nesting.spacing_mm;
      ymax = std::max(ymax, hi.y() - lo.y());
      area += result.patterns[k].cut_area_mm2;
    }
    result.nesting_method = "none";
    result.roll_length_mm = nparts > 0 ? x - o.nesting.spacing_mm : 0;
    result.roll_width_mm = std::max(o.nesting.roll_width_mm, ymax);
    result.utilization = result.roll_length_mm > 0 ? area / (result.roll_width_mm * result.roll_length_mm) : 0;
  }
  for (std::size_t k = 0; k < nparts; ++k) {
    Pattern& pat = result.patterns[k];
    const RollPlacement& pl = placements[k];
    for (Vec2& p : pat.sew) p = pl.apply(p);
    for (Vec2& p : pat.cut) p = pl.apply(p);
    for (MarkSegment& m : pat.marks) {
      m.a = pl.apply(m.a);
      m.b = pl.apply(m.b);
    }
    for (auto& [a, b] : pat.warp_arrow) {
      a = pl.apply(a);
      b = pl.apply(b);
    }
    for (PatternLabel& l : pat.labels) {
      l.position = pl.apply(l.position);
      // Readable on the roll: the patch label along the roll, seam labels never upside down.
      l.angle = l.seam < 0 ? 0.0 : wrap_angle(l.angle + pl.rotation);
      if (l.angle > kPi / 2 + 1e-9) l.angle -= kPi;
      if (l.angle <= -kPi / 2 + 1e-9) l.angle += kPi;
    }
    pat.linear = rotation(pl.rotation) * pat.linear;
    pat.offset = pl.translation;
    pat.roll_rotation = pl.rotation;
  }
}

}  // namespace

PatternsResult make_patterns(const std::vector<PatternPiece>& pieces, const PatternOptions& o) {
  validate(pieces, o);
  PatternsResult result;
  result.units = o.units;
  result.scale = o.scale;
  result.roll_width_mm = o.nesting.roll_width_mm;
  const double hem = o.hem_mm < 0 ? o.allowance_mm : o.hem_mm;
  result.patterns.resize(pieces.size());
  outline_patterns(pieces, o, hem, result);
  mark_seams(pieces, o, result);
  label_rigid_edges(pieces, o, result);
  mark_corners(pieces, o, hem, result);
  split_wide_patterns(pieces, o, hem, result);
  place_on_roll(o, result);
  return result;
}

}  // namespace velum
