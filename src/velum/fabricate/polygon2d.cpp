#include "velum/fabricate/polygon2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace velum {

double polygon_area(const std::vector<Vec2>& polygon) {
  const std::size_t n = polygon.size();
  double a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double polygon_perimeter(const std::vector<Vec2>& polygon) {
  const std::size_t n = polygon.size();
  double l = 0;
  for (std::size_t i = 0; i < n; ++i) l += (polygon[(i + 1) % n] - polygon[i]).norm();
  return l;
}

Vec2 polygon_centroid(const std::vector<Vec2>& polygon) {
  const std::size_t n = polygon.size();
  if (n == 0) return Vec2::Zero();
  // Relative to the first vertex for accuracy far from the origin.
  const Vec2 o = polygon[0];
  double a = 0;
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = polygon[i] - o, q = polygon[(i + 1) % n] - o;
    const double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
  }
  if (std::abs(a) < 1e-300) {
    Vec2 m = Vec2::Zero();
    for (const Vec2& p : polygon) m += p;
    return m / static_cast<double>(n);
  }
  return o + c / (3.0 * a);
}

void polygon_bounds(const std::vector<Vec2>& polygon, Vec2& lo, Vec2& hi) {
  lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const Vec2& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double distance_to_boundary(const Vec2& p, const std::vector<Vec2>& polygon) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2 ab = polygon[(i + 1) % n] - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).squaredNorm());
  }
  return std::sqrt(best);
}

bool horizontal_chord(const std::vector<Vec2>& polygon, const Vec2& p, double& x0, double& x1) {
  // The crossings of the line with the edges (half-open in y, as the
  // even-odd test), sorted: p lies inside between crossings 2k and 2k+1.
  std::vector<double> xs;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    if ((a.y() > p.y()) == (b.y() > p.y())) continue;
    xs.push_back(a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t k = 0; k + 1 < xs.size(); k += 2)
    if (xs[k] <= p.x() && p.x() <= xs[k + 1]) {
      x0 = xs[k];
      x1 = xs[k + 1];
      return true;
    }
  return false;
}

std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

Vec2 pole_of_inaccessibility(const std::vector<Vec2>& polygon, double precision, double* distance) {
  // Quadtree search with a priority queue on the best distance a cell could
  // still contain (its centre's distance + half its diagonal).
  auto signed_distance = [&](const Vec2& p) {
    const double d = distance_to_boundary(p, polygon);
    return point_in_polygon(p, polygon) ? d : -d;
  };
  const Vec2 centroid = polygon_centroid(polygon);
  Vec2 lo, hi;
  polygon_bounds(polygon, lo, hi);
  const double size = std::min(hi.x() - lo.x(), hi.y() - lo.y());
  if (polygon.size() < 3 || !(size > 0) || !std::isfinite(size)) {
    if (distance) *distance = 0;
    return centroid;
  }
  precision = std::max(precision, 1e-9 * size);
  struct Cell {
    Vec2 c;
    double h, d, max;
  };
  auto make_cell = [&](const Vec2& c, double h) {
    const double d = signed_distance(c);
    return Cell{c, h, d, d + h * std::sqrt(2.0)};
  };
  auto cmp = [](const Cell& a, const Cell& b) { return a.max < b.max; };
  std::priority_queue<Cell, std::vector<Cell>, decltype(cmp)> queue(cmp);
  const double h = size / 2;
  for (double x = lo.x(); x < hi.x(); x += size)
    for (double y = lo.y(); y < hi.y(); y += size) queue.push(make_cell(Vec2(x + h, y + h), h));
  Cell best = make_cell(centroid, 0);
  const Cell box_centre = make_cell(0.5 * (lo + hi), 0);
  if (box_centre.d > best.d) best = box_centre;
  for (int iter = 0; !queue.empty() && iter < 100000; ++iter) {
    const Cell cell = queue.top();
    queue.pop();
    if (cell.d > best.d) best = cell;
    if (cell.max - best.d <= precision) continue;
    const double hh = cell.h / 2;
    queue.push(make_cell(cell.c + Vec2(-hh, -hh), hh));
    queue.push(make_cell(cell.c + Vec2(hh, -hh), hh));
    queue.push(make_cell(cell.c + Vec2(-hh, hh), hh));
    queue.push(make_cell(cell.c + Vec2(hh, hh), hh));
  }
  if (distance) *distance = std::max(0.0, best.d);
  return best.c;
}

}  // namespace velum
