#pragma once
// Narrow, dependency-free interface to libnest2d (DESIGN.md "Fabrication").
// libnest2d does not compile as C++20 (DEPENDENCIES.md pitfall 1), so its only
// translation unit, nest.cpp, is built as C++17 in the static target
// velum_nesting. This header uses std types only and compiles in both modes.
// Callers use velum/fabricate/nesting.hpp, which adds verification and a
// fallback packer; this is the raw call.
#include <string>
#include <vector>

namespace velum::nesting {

/// Integer point (Clipper coordinates: the caller chooses the scale).
struct IPoint {
  long long x = 0, y = 0;
};
/// A convex polygon, counter-clockwise, not closed (first != last).
using IPolygon = std::vector<IPoint>;

struct Libnest2dOptions {
  long long bin_length = 0;       ///< bin extent along x (the roll length), > 0
  long long bin_width = 0;        ///< bin extent along y (the roll width), > 0
  std::vector<double> rotations;  ///< rotations (radians) libnest2d may try, e.g. {0, pi}
  double accuracy = 0.65;         ///< libnest2d NfpPlacer accuracy in [0,1]
};

/// One placed part: a point p of the part goes to R(rotation) p + (dx, dy) in bin `bin`.
struct Placement {
  double rotation = 0;
  long long dx = 0, dy = 0;
  int bin = -1;  ///< -1 when libnest2d did not place it
};

/// Nests the parts into the bin [0,bin_length] x [0,bin_width] with the NFP
/// placer and first-fit selection, minimizing the used length along x. Parts
/// must be convex (libnest2d's Clipper backend has a convex-only no-fit
/// polygon); keep them apart by inflating them beforehand. Single-threaded,
/// deterministic. Returns false and a message when libnest2d throws.
bool nest_with_libnest2d(const std::vector<IPolygon>& parts, const Libnest2dOptions& options,
                         std::vector<Placement>& placements, std::string& message);

}  // namespace velum::nesting
