#pragma once
// Matched seams (issue 24): two cloths welded along a seam must have the same
// length there in the flat, edge by edge, or the welder gets puckers. Each
// patch is flattened on its own, so the two sides of a seam differ a little
// (typically 0.1-1%). The matching marks sit at equal fractions of each
// side's length (fabricate/patterns.hpp), so the seam welds true when both
// sides have one length. This final pass gives each side of every seam (the
// edges two patterns share) the mean of the two lengths: every seam edge's
// target is its flat length scaled by mean / its side's length, and each
// pattern is moved to its targets by the least squares fit of its edge
// vectors, the seam edges at their target length (weight seam_weight) and
// every other edge at its current vector (weight 1), a few rounds (the seam
// edges' directions follow the fit). A pattern whose fit would flip a
// triangle or leave the stretch limits takes it part of the way (3/4 down to
// 1/8), or keeps its map; a second pass sends the partners of such patterns
// the rest of the way (both half way again when both are stuck). Mirrored patterns (PatchMap::mirror_of) are re-made as
// the images of their matched originals, so they stay exact mirror images.
#include <vector>

#include <Eigen/Core>

#include "velum/develop/develop.hpp"

namespace velum {

struct SeamMatchOptions {
  double seam_weight = 1e4;     ///< weight of a seam edge's target length against the other edges' vectors
  int rounds = 12;              ///< fits (the seam edges' directions updated between them)
  double max_avg_stretch = 1;   ///< stretch limits (fractions) a matched pattern must keep...
  double max_max_stretch = 1;   ///< ...unless its map already broke them
};

/// The edges two patterns share, and how well their two flat lengths agree.
struct SeamMatch {
  int patch_a = -1, patch_b = -1;  ///< patch ids, a < b
  int edges = 0;
  double length = 0;               ///< sum of the target (mean) lengths, mesh units
  /// The whole seam's length on the two cloths, |L_a - L_b| / mean (percent;
  /// what the welder sees between matching marks), and the max over its
  /// edges of |l_a - l_b| / mean (how the flattenings spread it), before and
  /// after the pass.
  double edge_mismatch_before_pct = 0, edge_mismatch_after_pct = 0;
  double length_mismatch_before_pct = 0, length_mismatch_after_pct = 0;
};

struct SeamMatchResult {
  std::vector<SeamMatch> seams;        ///< by (patch_a, patch_b)
  double worst_before_pct = 0;         ///< max length mismatch over all seams, before
  double worst_after_pct = 0;          ///< and after
  int patterns_matched = 0;            ///< patterns on a seam that moved (mirrored copies included)
  int patterns_kept = 0;               ///< patterns on a seam left as they were (a flip or the stretch limits)
};

/// Matches the seams of `patterns` (a design's flat maps, uv in the units
/// of V) in place, updating each moved pattern's uv, avg_d, max_d,
/// avg_d_area_weighted, area_2d and within_limit. V: #V by 3 positions of
/// the surface the patterns are maps of (the stretch is measured against
/// it). Patterns without a map (empty uv) are left alone.
SeamMatchResult match_seams(const Eigen::MatrixX3d& V, std::vector<PatchMap>& patterns,
                            const SeamMatchOptions& options = {});

}  // namespace velum
