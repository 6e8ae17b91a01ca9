#pragma once
// From a design to the fabrication stage's input: every flat patch as a
// PatternPiece with its boundary loop, the seam id of each boundary edge and
// its corners (fabricate/patterns.hpp).
#include <vector>

#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/design.hpp"

namespace velum {

struct PatternPiecesOptions {
  /// Lay each pattern's warp along its patch's principal curvature direction
  /// of the larger |curvature| (as membrane engineers lay it along the main
  /// stress): the mean over the patch's triangles of that direction of the
  /// target, mapped into uv by each triangle's flattening, weighted by area x
  /// |k1| - |k2| (directions as axes: doubled angles). PatternPiece::warp_angle
  /// stays NaN (PatternOptions::orientation chooses from the outline) when the
  /// patch is nearly isotropic (mean |k1| - |k2| under min_anisotropy / the
  /// bbox diagonal) or its directions disagree (coherence, the length of the
  /// mean of unit axes, under min_coherence), and on a mirrored image (it
  /// follows its representative's, reflected).
  bool warp_along_curvature = true;
  double min_anisotropy = 0.05;
  double min_coherence = 0.3;
};

/// One piece per flattened patch of r (r.patterns with a uv map), uv in input
/// units. A seam id stands for the pair of patches it joins (ids in the order
/// the pairs are first met), so both sides of a seam carry the same id; free
/// mesh boundary edges get -1. Symmetry: PatchMap::mirror_of / mirrored are
/// copied when the representative patch is a piece too (else -1 / false).
/// Throws InvalidInputError when a patch's boundary is not one closed loop.
std::vector<PatternPiece> pattern_pieces(const DesignResult& r, const PatternPiecesOptions& options = {});

}  // namespace velum
