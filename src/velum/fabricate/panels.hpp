#pragma once
// Cloth panels: a pattern wider than the roll split along the warp into
// strips that are welded together (used by make_patterns; see patterns.hpp).
#include <string>
#include <vector>

#include "velum/fabricate/patterns.hpp"

namespace velum {

/// Splits one finished pattern (sew, cut, seams, marks, labels in the frame
/// before nesting: warp along x) into panels by straight panel seams y = const.
///
/// Band height: a panel's cut line reaches at most e = max(overlap,
/// allowance, hem) beyond its band on each side (round joins; mitres are
/// caught by the check below), and the nesting needs its extent across plus
/// the spacing within the roll width W, so a band may be up to
/// h_max = W - spacing - 2 e (less 0.01 mm for Clipper's 1 um grid). The
/// sewing line's height H is cut into n = ceil(H / h_max) equal bands (no
/// sliver panel); when a panel's cut line still does not fit (a long mitre),
/// n grows by one, up to 8 times.
///
/// Each band is the Clipper intersection of the sewing line with the band's
/// rectangle; a band may give several panels (a non-convex pattern). Panel
/// vertices are snapped back to the pattern's own vertices and to the exact
/// crossings of its edges with y_k, so the panels tile the pattern exactly
/// and both sides of a panel seam share their points. A panel edge on y_k
/// with the pattern on both sides is a panel seam edge (allowance =
/// `overlap`); the others keep the seam or hem allowance of the pattern edge
/// they lie on. Panels are numbered 1.. by band (y), then by x. Each panel
/// seam gets n - 1 matching notches at x0 + i L / n (n = ceil(L /
/// mark_spacing)) on both sides, a label "W<k> (P<id>.<other panel>)" on each
/// side, corner marks at its ends; the pattern's notches and corner marks go
/// to the panel they lie on, its seam sides are split into the pieces on each
/// panel (see SeamSide). Parts under 1 mm^2 (Clipper slivers at a vertex on a
/// band line) are dropped with a warning.
///
/// Appends the panel seams to `result.panel_seams` (their index is the seam
/// of Kind::panel marks and of the panel seam sides) and counts their marks
/// in `result.num_panel_marks`; warnings go to `result.warnings`. Throws
/// InvalidInputError naming the pattern when h_max <= 0 (a roll narrower than
/// 2 e + spacing), when n > 100 (a roll barely wider than that, or a wrong
/// scale) or no band count up to n + 8 makes every panel fit.
std::vector<Pattern> split_into_panels(const Pattern& pattern, const PatternPiece& piece, const PatternOptions& options,
                                       double hem_mm, double overlap_mm, PatternsResult& result);

}  // namespace velum
