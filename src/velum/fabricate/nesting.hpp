#pragma once
// Nesting of closed outlines on a fabric roll (DESIGN.md "Fabrication").
// libnest2d's no-fit-polygon placer on the convex hulls of the parts (its
// Clipper backend has a convex-only NFP), minimizing the roll length; the
// result is verified (no two parts closer than the spacing, all inside the
// roll width) and replaced by a deterministic shelf packer when libnest2d
// throws or its result fails the check.
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

struct NestOptions {
  double roll_width_mm = 1500.0;  ///< fabric roll width; > 0
  double spacing_mm = 5.0;        ///< minimum gap between two parts (and to the roll edges: half of it); >= 0
  /// Rotations are limited to 0 and 180 degrees so the warp stays along the
  /// roll; free_rotation allows every multiple of 360/rotation_steps degrees.
  bool free_rotation = false;
  int rotation_steps = 8;
  bool use_libnest2d = true;      ///< false: shelf packer only
  /// More parts than this go to the shelf packer: libnest2d's placement
  /// grows faster than quadratically with the parts (172 cloth panels of a
  /// 60 m roof: over a minute), while the shelf packer is near-instant and,
  /// on long cloth panels, about as tight. 0 = no limit.
  int libnest2d_max_parts = 60;
  double accuracy = 0.65;         ///< libnest2d placer accuracy in [0,1] (speed vs quality)
};

/// Where a part goes: a point p of the input outline lands at R(rotation) p + translation.
struct RollPlacement {
  double rotation = 0;
  Vec2 translation = Vec2::Zero();
  Vec2 apply(const Vec2& p) const;
};

struct NestResult {
  std::vector<RollPlacement> placements;  ///< one per input outline
  double roll_length_mm = 0;  ///< max x over the placed outlines (the roll starts at x = 0)
  double utilization = 0;     ///< sum of outline areas / (roll_width x roll_length)
  std::string method;         ///< "libnest2d" or "shelf"
  bool fallback = false;      ///< libnest2d was asked for but its result was not used
  std::string message;        ///< the reason for the fallback
};

/// Places the outlines (each closed, counter-clockwise, mm) on the roll
/// [0, inf) x [0, roll_width]. Throws InvalidInputError (naming the part) for
/// an empty or non-finite outline or one that cannot fit across the roll at
/// any allowed rotation, and for bad options. Deterministic.
NestResult nest_on_roll(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& options = {});

/// True when the outline fits across the roll (its extent across plus the
/// spacing within the roll width) at one of the allowed rotations: the test
/// nest_on_roll applies before it throws.
bool fits_across_roll(const std::vector<Vec2>& outline, const NestOptions& options = {});

/// Shelf packer alone (columns across the roll, first fit by decreasing
/// length along the roll, the first allowed rotation that fits across): the
/// fallback of nest_on_roll, exposed for tests.
NestResult shelf_pack(const std::vector<std::vector<Vec2>>& outlines, const NestOptions& options = {});

}  // namespace velum
