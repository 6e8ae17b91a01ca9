#pragma once
// Internal: polygons in mm to and from Clipper's integer coordinates, one
// unit a micrometre (the nesting, the allowance offsets and the panel split
// share it).
#include <clipper.hpp>
#include <cmath>
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

/// Clipper units per mm (1 um).
inline constexpr double kClipperUnitsPerMm = 1000.0;

/// A length in mm as Clipper units, rounded to the nearest.
inline ClipperLib::cInt to_clipper(double mm) {
  return static_cast<ClipperLib::cInt>(std::llround(mm * kClipperUnitsPerMm));
}

inline ClipperLib::Path to_path(const std::vector<Vec2>& poly) {
  ClipperLib::Path path;
  path.reserve(poly.size());
  for (const Vec2& p : poly) path.emplace_back(to_clipper(p.x()), to_clipper(p.y()));
  return path;
}

inline std::vector<Vec2> from_path(const ClipperLib::Path& path) {
  std::vector<Vec2> poly;
  poly.reserve(path.size());
  for (const auto& p : path)
    poly.emplace_back(static_cast<double>(p.X) / kClipperUnitsPerMm, static_cast<double>(p.Y) / kClipperUnitsPerMm);
  return poly;
}

}  // namespace velum
