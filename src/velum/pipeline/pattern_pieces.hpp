#pragma once
// From a design to the fabrication stage's input: every flat patch as a
// PatternPiece with its boundary loop, the seam id of each boundary edge and
// its corners (fabricate/patterns.hpp).
#include <vector>

#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/design.hpp"

namespace velum {

/// One piece per flattened patch of r (r.patterns with a uv map), uv in input
/// units. A seam id stands for the pair of patches it joins (ids in the order
/// the pairs are first met), so both sides of a seam carry the same id; free
/// mesh boundary edges get -1. Symmetry: PatchMap::mirror_of / mirrored are
/// copied when the representative patch is a piece too (else -1 / false).
/// Throws InvalidInputError when a patch's boundary is not one closed loop.
std::vector<PatternPiece> pattern_pieces(const DesignResult& r);

}  // namespace velum
