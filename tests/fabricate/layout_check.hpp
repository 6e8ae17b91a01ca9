#pragma once
// Layout check shared by the fabricate tests: parts on the roll do not
// overlap, keep the spacing and stay within the roll.
#include <gtest/gtest.h>

#include <clipper.hpp>

#include <cmath>
#include <vector>

#include "velum/fabricate/polygon2d.hpp"

namespace velum::test {

inline ClipperLib::Path to_path(const std::vector<Vec2>& poly) {
  ClipperLib::Path p;
  for (const Vec2& v : poly) p.emplace_back(std::llround(v.x() * 1000), std::llround(v.y() * 1000));
  return p;
}

/// Area (mm^2) of the intersection of two polygons, each grown by `grow` mm first.
inline double overlap_area(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double grow) {
  auto grown = [grow](const std::vector<Vec2>& poly) {
    ClipperLib::ClipperOffset off;
    off.ArcTolerance = 1;
    off.AddPath(to_path(poly), ClipperLib::jtRound, ClipperLib::etClosedPolygon);
    ClipperLib::Paths out;
    off.Execute(out, grow * 1000);
    return out;
  };
  ClipperLib::Clipper c;
  c.AddPaths(grown(a), ClipperLib::ptSubject, true);
  c.AddPaths(grown(b), ClipperLib::ptClip, true);
  ClipperLib::Paths common;
  c.Execute(ClipperLib::ctIntersection, common, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  double area = 0;
  for (const auto& p : common) area += std::abs(ClipperLib::Area(p));
  return area / 1e6;
}

/// No two parts overlap (or come closer than spacing, up to 0.02 mm), all within the roll.
inline void expect_valid_layout(const std::vector<std::vector<Vec2>>& placed, double roll_width, double spacing,
                         double roll_length) {
  double area = 0;
  for (std::size_t i = 0; i < placed.size(); ++i) {
    Vec2 lo, hi;
    polygon_bounds(placed[i], lo, hi);
    EXPECT_GE(lo.y(), -1e-6) << "part " << i;
    EXPECT_LE(hi.y(), roll_width + 1e-6) << "part " << i;
    EXPECT_GE(lo.x(), -1e-6) << "part " << i;
    EXPECT_LE(hi.x(), roll_length + 1e-6) << "part " << i;
    area += std::abs(polygon_area(placed[i]));
    for (std::size_t j = i + 1; j < placed.size(); ++j) {
      EXPECT_EQ(overlap_area(placed[i], placed[j], 0.0), 0.0) << i << " and " << j << " overlap";
      if (spacing > 0) {
        EXPECT_EQ(overlap_area(placed[i], placed[j], 0.5 * spacing - 0.02), 0.0) << i << " and " << j << " too close";
      }
    }
  }
  // The roll can never be shorter than the total area divided by its width.
  EXPECT_GE(roll_length * roll_width, area * (1 - 1e-9));
}

}  // namespace velum::test
