// Cloth panels of a pattern wider than the roll: Clipper bands, snapped back
// onto the pattern, panel seams with overlap, marks and labels. See panels.hpp.
#include "velum/fabricate/panels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "velum/core/errors.hpp"
#include "velum/fabricate/clipper_units.hpp"
#include "velum/fabricate/nesting.hpp"
#include "velum/fabricate/polygon2d.hpp"

namespace velum {
namespace {

constexpr double kSnap = 0.002;    // mm: Clipper rounds each coordinate to 0.5 um
constexpr double kProbe = 0.05;    // mm off a band line: is the pattern on both sides of an edge on it?
constexpr double kMinArea = 1.0;   // mm^2: smaller parts are Clipper slivers
constexpr int kExtraBands = 8;     // band counts tried beyond the first
constexpr int kMaxPanels = 100;    // band count at most (a 147 m wide pattern on a 1.5 m roll)

std::string mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Class of a panel edge sew[i] -> sew[i+1].
struct PanelEdge {
  int orig = -1;  ///< pattern edge it lies on; -1 for a panel seam edge
  int line = -1;  ///< band line k (1..n-1) of a panel seam edge
  double allowance = 0;
};

struct Part {
  int band = 0;
  std::vector<Vec2> sew;
  std::vector<PanelEdge> edge;
  std::vector<Vec2> cut;
};

struct Split {
  std::vector<double> line;  ///< y of band line k = 1..n-1 (line[0], line[n] unused)
  std::vector<Part> parts;   ///< by band, then by x
  int dropped = 0;
  double dropped_area = 0;
};

/// Cuts the sewing line S into n bands; snaps, subdivides, classifies, grows the cut lines.
Split split_bands(const std::vector<Vec2>& S, int n, const std::vector<double>& allowance, double overlap,
                  AllowanceJoin join) {
  Split sp;
  const int b = static_cast<int>(S.size());
  Vec2 lo, hi;
  polygon_bounds(S, lo, hi);
  const double H = hi.y() - lo.y();
  sp.line.assign(n + 1, 0.0);
  for (int k = 1; k < n; ++k) sp.line[k] = static_cast<double>(to_clipper(lo.y() + H * k / n)) / kClipperUnitsPerMm;

  // Back onto the pattern: its own vertices (onto the band line when within
  // rounding of it: a pattern vertex on a line is common at real sizes, and
  // 1e-9 mm off after the rotation), else the exact crossing of one of its
  // edges with a band line (the same double on both sides of the line).
  auto snap = [&](const Vec2& v) -> Vec2 {
    int best = -1;
    double d = kSnap;
    for (int i = 0; i < b; ++i) {
      const double di = (S[i] - v).norm();
      if (di <= d) d = di, best = i;
    }
    if (best >= 0) {  // a vertex within Clipper's rounding of a band line goes onto it, on both sides
      Vec2 w = S[best];
      for (int k = 1; k < n; ++k)
        if (std::abs(w.y() - sp.line[k]) <= kSnap) w.y() = sp.line[k];
      return w;
    }
    for (int k = 1; k < n; ++k) {
      const double y = sp.line[k];
      if (std::abs(v.y() - y) > kSnap) continue;
      double bx = 0, bd = 0.01;
      bool found = false;
      for (int i = 0; i < b; ++i) {
        const Vec2& a = S[i];
        const Vec2& c = S[(i + 1) % b];
        if (!((a.y() - y) * (c.y() - y) < 0)) continue;
        const double x = a.x() + (y - a.y()) * (c.x() - a.x()) / (c.y() - a.y());
        if (std::abs(x - v.x()) < bd) bd = std::abs(x - v.x()), bx = x, found = true;
      }
      return Vec2(found ? bx : v.x(), y);
    }
    return v;
  };

  const ClipperLib::Path subject = to_path(S);
  const ClipperLib::cInt x0 = to_clipper(lo.x() - 1), x1 = to_clipper(hi.x() + 1);
  for (int j = 0; j < n; ++j) {
    const ClipperLib::cInt y0 = j == 0 ? to_clipper(lo.y() - 1) : to_clipper(sp.line[j]);
    const ClipperLib::cInt y1 = j == n - 1 ? to_clipper(hi.y() + 1) : to_clipper(sp.line[j + 1]);
    const ClipperLib::Path rect{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    ClipperLib::Clipper c;
    c.PreserveCollinear(true);
    c.AddPath(subject, ClipperLib::ptSubject, true);
    c.AddPath(rect, ClipperLib::ptClip, true);
    ClipperLib::Paths out;
    c.Execute(ClipperLib::ctIntersection, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
    std::vector<Part> band;
    for (const auto& path : out) {
      if (ClipperLib::Area(path) <= 0) continue;  // no holes: the pattern is simple
      Part part;
      part.band = j;
      for (const auto& q : path) {
        const Vec2 v = snap(Vec2(static_cast<double>(q.X) / kClipperUnitsPerMm, static_cast<double>(q.Y) / kClipperUnitsPerMm));
        if (part.sew.empty() || v != part.sew.back()) part.sew.push_back(v);
      }
      while (part.sew.size() > 1 && part.sew.front() == part.sew.back()) part.sew.pop_back();
      const double a = part.sew.size() >= 3 ? polygon_area(part.sew) : 0.0;
      if (a < kMinArea) {
        ++sp.dropped;
        sp.dropped_area += std::abs(a);
        continue;
      }
      band.push_back(std::move(part));
    }
    auto min_x = [](const Part& p) {
      Vec2 l, h;
      polygon_bounds(p.sew, l, h);
      return std::pair(l.x(), l.y());
    };
    std::stable_sort(band.begin(), band.end(), [&](const Part& p, const Part& q) { return min_x(p) < min_x(q); });
    for (Part& p : band) sp.parts.push_back(std::move(p));
  }

  // Subdivide the edges on each band line at every vertex of the parts on it,
  // so both sides of a panel seam have the same edges.
  std::vector<std::vector<double>> xs(n + 1);
  for (const Part& p : sp.parts)
    for (const Vec2& v : p.sew)
      for (int k : {p.band, p.band + 1})
        if (k >= 1 && k < n && v.y() == sp.line[k]) xs[k].push_back(v.x());
  for (auto& x : xs) {
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
  }
  auto on_line = [&](const Part& p, const Vec2& a, const Vec2& c) {
    for (int k : {p.band, p.band + 1})
      if (k >= 1 && k < n && a.y() == sp.line[k] && c.y() == sp.line[k]) return k;
    return -1;
  };
  for (Part& p : sp.parts) {
    std::vector<Vec2> sub;
    const std::size_t m = p.sew.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Vec2 a = p.sew[i], c = p.sew[(i + 1) % m];
      sub.push_back(a);
      const int k = on_line(p, a, c);
      if (k < 0) continue;
      const auto& x = xs[k];
      if (a.x() < c.x()) {
        for (auto it = std::upper_bound(x.begin(), x.end(), a.x()); it != x.end() && *it < c.x(); ++it)
          sub.emplace_back(*it, a.y());
      } else {
        auto it = std::lower_bound(x.begin(), x.end(), a.x());
        while (it != x.begin() && *(--it) > c.x()) sub.emplace_back(*it, a.y());
      }
    }
    p.sew = std::move(sub);
  }

  // Classify: panel seam (pattern on both sides of an edge on a band line) or
  // the pattern edge the panel edge lies on.
  for (Part& p : sp.parts) {
    const std::size_t m = p.sew.size();
    p.edge.resize(m);
    std::vector<double> a(m);
    for (std::size_t i = 0; i < m; ++i) {
      const Vec2 u = p.sew[i], c = p.sew[(i + 1) % m];
      const Vec2 mid = 0.5 * (u + c);
      const int k = on_line(p, u, c);
      if (k >= 0 && point_in_polygon(mid + Vec2(0, kProbe), S) && point_in_polygon(mid - Vec2(0, kProbe), S)) {
        p.edge[i] = {-1, k, overlap};
      } else {
        int best = 0;
        double d = std::numeric_limits<double>::infinity();
        for (int e = 0; e < b; ++e) {
          const double de = segment_distance(mid, S[e], S[(e + 1) % b]);
          if (de < d) d = de, best = e;
        }
        p.edge[i] = {best, -1, allowance[best]};
      }
      a[i] = p.edge[i].allowance;
    }
    p.cut = grow_by_allowance(p.sew, a, join);
  }
  return sp;
}

/// Point and unit tangent at arc length s along edges first.. first+count-1 of a closed polygon.
void point_on_chain(const std::vector<Vec2>& poly, int first, int count, double s, Vec2& p, Vec2& t) {
  const int m = static_cast<int>(poly.size());
  double acc = 0;
  for (int k = 0; k < count; ++k) {
    const Vec2& a = poly[(first + k) % m];
    const Vec2& c = poly[(first + k + 1) % m];
    const double l = (c - a).norm();
    if (acc + l >= s || k == count - 1) {
      const double u = l > 0 ? std::clamp((s - acc) / l, 0.0, 1.0) : 0.0;
      p = a + u * (c - a);
      t = l > 0 ? Vec2((c - a) / l) : Vec2(1, 0);
      return;
    }
    acc += l;
  }
  p = poly[first % m];
  t = Vec2(1, 0);
}

double notch_length(const PatternOptions& o, double allowance) {
  return allowance > 0 ? std::min(o.notch_length_mm, 0.6 * allowance) : -o.notch_length_mm;
}

// The band split of a pattern too wide for the roll: the fewest bands whose
// parts all fit across it (from the height over the usable width up).
Split choose_split(const Pattern& pat, const PatternPiece& piece, const PatternOptions& o, double hem, double overlap,
                   PatternsResult& result) {
  const std::vector<Vec2>& S = pat.sew;
  const int b = static_cast<int>(S.size());
  std::vector<double> allowance(b);
  for (int i = 0; i < b; ++i) allowance[i] = piece.edge_seam[i] >= 0 ? o.allowance_mm : hem;
  Vec2 lo, hi, clo, chi;
  polygon_bounds(S, lo, hi);
  polygon_bounds(pat.cut, clo, chi);
  const double H = hi.y() - lo.y();
  const double W = o.nesting.roll_width_mm, gap = o.nesting.spacing_mm;
  const double e = std::max({overlap, o.allowance_mm, hem, 0.0});
  const double h_max = W - gap - 2 * e - 0.01;
  const std::string what = "make_patterns: pattern " + pat.name + " (" + mm(chi.x() - clo.x()) + " x " +
                           mm(chi.y() - clo.y()) + " mm with its allowance)";
  if (!(h_max > 0))
    throw InvalidInputError(what + " is wider than the " + mm(W) + " mm roll and cannot be split into panels: " +
                            "a panel needs 2 x " + mm(e) + " mm of overlap or allowance plus " + mm(gap) +
                            " mm spacing across the roll");
  const double need = std::ceil(H / h_max - 1e-9);
  if (need > kMaxPanels)
    throw InvalidInputError(what + " would need " + std::to_string(static_cast<long long>(need)) + " panels of " +
                            mm(h_max) + " mm on the " + mm(W) + " mm roll, more than " + std::to_string(kMaxPanels) +
                            " (check the roll width, --scale and --units)");
  const int n0 = std::max(2, static_cast<int>(need));
  Split sp;
  bool fits = false;
  for (int n = n0; n <= n0 + kExtraBands && !fits; ++n) {
    sp = split_bands(S, n, allowance, overlap, o.join);
    fits = !sp.parts.empty() && std::all_of(sp.parts.begin(), sp.parts.end(),
                                            [&](const Part& p) { return fits_across_roll(p.cut, o.nesting); });
  }
  if (!fits)
    throw InvalidInputError(what + ": no split into " + std::to_string(n0) + " to " +
                            std::to_string(n0 + kExtraBands) + " panels fits across the " + mm(W) + " mm roll");
  if (sp.dropped > 0)
    result.warnings.push_back("pattern " + pat.name + ": " + std::to_string(sp.dropped) +
                              " sliver(s) of " + mm(sp.dropped_area) + " mm^2 in all dropped between panels");
  return sp;
}

// A piece of one of the pattern's seam sides on a panel.
struct Chain {
  int first, count, side;  // side: index in pat.seams
  int seam_side;           // index in the panel's seams
};

// The panels of one pattern, made step by step (split_into_panels).
struct Paneling {
  const Pattern& pat;
  const PatternOptions& o;
  const Split& sp;
  const int np = static_cast<int>(sp.parts.size());
  std::vector<Pattern> panels = std::vector<Pattern>(np);
  std::vector<std::vector<Chain>> chains = std::vector<std::vector<Chain>>(np);
  std::vector<int> side_of_edge = std::vector<int>(pat.sew.size(), -1);  // pattern edge -> index in pat.seams

  Paneling(const Pattern& pat, const PatternOptions& o, const Split& sp) : pat(pat), o(o), sp(sp) {
    const int b = static_cast<int>(pat.sew.size());
    for (int s = 0; s < static_cast<int>(pat.seams.size()); ++s)
      for (int i = 0; i < pat.seams[s].num_edges; ++i) side_of_edge[(pat.seams[s].first_edge + i) % b] = s;
  }

  int owner(const Part& p, int i) const { return p.edge[i].orig >= 0 ? side_of_edge[p.edge[i].orig] : -1; }

  // Geometry and the pieces of the pattern's seam sides on each panel.
  void make_panels() {
    for (int p = 0; p < np; ++p) {
      const Part& part = sp.parts[p];
      Pattern& q = panels[p];
      q.id = pat.id;
      q.piece = pat.piece;
      q.panel = p + 1;
      q.num_panels = np;
      q.name = pat.name + "." + std::to_string(p + 1);
      q.sew = part.sew;
      q.cut = part.cut;
      q.sew_area_mm2 = polygon_area(q.sew);
      q.cut_area_mm2 = polygon_area(q.cut);
      q.sew_perimeter_mm = polygon_perimeter(q.sew);
      q.linear = pat.linear;
      q.offset = pat.offset;
      q.warp_angle = pat.warp_angle;
      const int m = static_cast<int>(q.sew.size());
      int start = 0;
      while (start < m && owner(part, start) == owner(part, (start + m - 1) % m)) ++start;
      if (start == m) start = 0;
      for (int k = 0; k < m;) {
        const int i0 = (start + k) % m, ow = owner(part, i0);
        int len = 0;
        while (k + len < m && owner(part, (start + k + len) % m) == ow) ++len;
        k += len;
        if (ow < 0) continue;
        SeamSide ss = pat.seams[ow];
        ss.first_edge = i0;
        ss.num_edges = len;
        ss.length_mm = 0;
        for (int i = 0; i < len; ++i) ss.length_mm += (q.sew[(i0 + i + 1) % m] - q.sew[(i0 + i) % m]).norm();
        ss.num_marks = 0;
        chains[p].push_back({i0, len, ow, static_cast<int>(q.seams.size())});
        q.seams.push_back(ss);
      }
    }
  }

  // The pattern's marks go to the panel edge they lie on.
  void move_marks() {
    for (const MarkSegment& mk : pat.marks) {
      int bp = -1, be = -1;
      double bd = std::numeric_limits<double>::infinity();
      for (int p = 0; p < np; ++p) {
        const Part& part = sp.parts[p];
        const int m = static_cast<int>(part.sew.size());
        for (int i = 0; i < m; ++i) {
          if (part.edge[i].orig < 0) continue;
          if (mk.kind == MarkSegment::Kind::notch) {
            const int ow = owner(part, i);
            if (ow < 0 || pat.seams[ow].seam != mk.seam) continue;
          }
          const double d = segment_distance(mk.a, part.sew[i], part.sew[(i + 1) % m]);
          if (d < bd) bd = d, bp = p, be = i;
        }
      }
      if (bp < 0) continue;  // cannot happen: the panels cover the pattern's outline
      MarkSegment copy = mk;
      if (mk.kind == MarkSegment::Kind::corner) {  // index: the panel's vertex
        const auto& sew = panels[bp].sew;
        const int m = static_cast<int>(sew.size());
        copy.index = (mk.a - sew[be]).norm() <= (mk.a - sew[(be + 1) % m]).norm() ? be : (be + 1) % m;
      } else {
        for (const Chain& c : chains[bp]) {
          const int m = static_cast<int>(panels[bp].sew.size());
          if ((be - c.first + m) % m < c.count) ++panels[bp].seams[c.seam_side].num_marks;
        }
      }
      panels[bp].marks.push_back(copy);
    }
  }

  // Panel seams: the sub-edges of the parts below and above each band line pair up exactly.
  void weld_seams(double overlap, PatternsResult& result) {
    const double h = o.seam_label_height_mm;
    const double notch = notch_length(o, overlap);
    const int n = static_cast<int>(sp.line.size()) - 1;
    for (int k = 1; k < n; ++k) {
      std::map<std::pair<double, double>, std::pair<int, int>> below, above;  // (x0, x1) -> (part, edge)
      for (int p = 0; p < np; ++p) {
        const Part& part = sp.parts[p];
        if (part.band != k - 1 && part.band != k) continue;
        const int m = static_cast<int>(part.sew.size());
        for (int i = 0; i < m; ++i) {
          if (part.edge[i].line != k) continue;
          const double xa = part.sew[i].x(), xc = part.sew[(i + 1) % m].x();
          (part.band == k - 1 ? below : above)[{std::min(xa, xc), std::max(xa, xc)}] = {p, i};
        }
      }
      int matched = 0;
      struct Segment {
        double x0, x1;
        int lower, upper;
        std::vector<int> lower_edges, upper_edges;
      };
      std::vector<Segment> segments;
      for (const auto& [key, lower] : below) {
        auto it = above.find(key);
        if (it == above.end()) continue;
        ++matched;
        const auto upper = it->second;
        if (!segments.empty() && segments.back().x1 == key.first && segments.back().lower == lower.first &&
            segments.back().upper == upper.first) {
          segments.back().x1 = key.second;
        } else {
          segments.push_back({key.first, key.second, lower.first, upper.first, {}, {}});
        }
        segments.back().lower_edges.push_back(lower.second);
        segments.back().upper_edges.push_back(upper.second);
      }
      const int unmatched = static_cast<int>(below.size() + above.size()) - 2 * matched;
      if (unmatched > 0)
        result.warnings.push_back("pattern " + pat.name + ": " + std::to_string(unmatched) +
                                  " panel seam edge(s) on y = " + mm(sp.line[k]) + " mm without a partner");
      const double y = sp.line[k];
      for (const Segment& sg : segments) {
        const int index = static_cast<int>(result.panel_seams.size());
        PanelSeam ps;
        ps.name = "W";
        ps.name += std::to_string(index + 1);
        ps.patch = pat.id;
        ps.lower = sg.lower + 1;
        ps.upper = sg.upper + 1;
        ps.length_mm = sg.x1 - sg.x0;
        const int intervals = std::max(1, static_cast<int>(std::ceil(ps.length_mm / o.mark_spacing_mm - 1e-9)));
        ps.num_marks = intervals - 1;
        for (int side = 0; side < 2; ++side) {
          const bool low = side == 0;
          Pattern& q = panels[low ? sg.lower : sg.upper];
          const std::vector<int>& edges = low ? sg.lower_edges : sg.upper_edges;  // by increasing x
          SeamSide ss;
          ss.seam = index;
          ss.name = ps.name;
          ss.partner = pat.id;
          ss.partner_panel = low ? ps.upper : ps.lower;
          ss.first_edge = low ? edges.back() : edges.front();  // counter-clockwise: -x below, +x above
          ss.num_edges = static_cast<int>(edges.size());
          ss.forward = !low;  // seam direction +x
          ss.length_mm = ss.matched_length_mm = ps.length_mm;
          ss.num_marks = ps.num_marks;
          q.panel_seams.push_back(ss);
          const double out = low ? 1.0 : -1.0;  // outward normal of the panel: +y below the seam
          for (int i = 1; i < intervals; ++i) {
            const Vec2 a(sg.x0 + ps.length_mm * i / intervals, y);
            q.marks.push_back({a, a + Vec2(0, out * notch), MarkSegment::Kind::panel, index, i});
          }
          PatternLabel label;
          label.position = Vec2(0.5 * (sg.x0 + sg.x1), y - out * (0.9 * h + std::max(0.0, -notch)));
          label.height_mm = h;
          label.text = ps.name + " (" + pat.name + "." + std::to_string(ss.partner_panel) + ")";
          label.panel_seam = index;
          q.labels.push_back(label);
        }
        result.num_panel_marks += 2 * ps.num_marks;
        result.panel_seams.push_back(ps);
      }
    }
  }

  // Corner marks where a panel seam meets the outline; seam labels on the
  // pieces of the seam sides; the panel label.
  void label_panels() {
    const double h = o.seam_label_height_mm;
    for (int p = 0; p < np; ++p) {
      const Part& part = sp.parts[p];
      Pattern& q = panels[p];
      const int m = static_cast<int>(q.sew.size());
      for (int i = 0; i < m; ++i) {
        const int prev = (i + m - 1) % m;
        if ((part.edge[prev].line >= 0) == (part.edge[i].line >= 0)) continue;
        const Vec2& v = q.sew[i];
        if (std::any_of(q.marks.begin(), q.marks.end(), [&](const MarkSegment& mk) {
              return mk.kind == MarkSegment::Kind::corner && (mk.a - v).norm() < 1e-6;
            }))
          continue;
        const Vec2 t0 = (v - q.sew[prev]).normalized(), t1 = (q.sew[(i + 1) % m] - v).normalized();
        Vec2 nrm = Vec2(t0.y(), -t0.x()) + Vec2(t1.y(), -t1.x());
        if (nrm.norm() < 1e-9) nrm = Vec2(t0.y(), -t0.x());
        nrm.normalize();
        const double len = notch_length(o, std::max(part.edge[prev].allowance, part.edge[i].allowance));
        q.marks.push_back({v, v + len * nrm, MarkSegment::Kind::corner, -1, i});
      }
      std::map<int, double> longest;  // pattern seam side -> its longest piece on this panel
      for (const Chain& c : chains[p])
        longest[c.side] = std::max(longest[c.side], q.seams[c.seam_side].length_mm);
      std::vector<PatternLabel> seam_labels;
      for (const Chain& c : chains[p]) {
        const SeamSide& ss = q.seams[c.seam_side];
        if (ss.length_mm < 2 * h && ss.length_mm < longest[c.side]) continue;
        Vec2 at, tan;
        point_on_chain(q.sew, c.first, c.count, 0.5 * ss.length_mm, at, tan);
        const Vec2 in(-tan.y(), tan.x());
        PatternLabel label;
        label.position = at + (0.9 * h + std::max(0.0, -notch_length(o, o.allowance_mm))) * in;
        label.angle = std::atan2(tan.y(), tan.x());
        label.height_mm = h;
        label.text = ss.name;
        label.text.append(" (P").append(std::to_string(ss.partner)).append(")");
        label.seam = ss.seam;
        seam_labels.push_back(label);
      }
      double clearance = 0;
      PatternLabel label;
      label.position = pole_of_inaccessibility(q.sew, 0.5, &clearance);
      label.height_mm = o.patch_label_height_mm > 0 ? o.patch_label_height_mm : std::clamp(0.6 * clearance, 5.0, 100.0);
      label.text = q.name;
      seam_labels.insert(seam_labels.begin(), label);
      q.labels.insert(q.labels.begin(), seam_labels.begin(), seam_labels.end());
      // The pattern's rigid-edge labels on the panel they fall on.
      for (const PatternLabel& l : pat.labels)
        if (l.rigid_edge && point_in_polygon(l.position, q.sew))
          q.labels.push_back(l);
    }
  }
};

}  // namespace

std::vector<Pattern> split_into_panels(const Pattern& pat, const PatternPiece& piece, const PatternOptions& o,
                                       double hem, double overlap, PatternsResult& result) {
  const Split sp = choose_split(pat, piece, o, hem, overlap, result);
  Paneling pn(pat, o, sp);
  pn.make_panels();
  pn.move_marks();
  pn.weld_seams(overlap, result);
  pn.label_panels();
  return std::move(pn.panels);
}

}  // namespace velum
