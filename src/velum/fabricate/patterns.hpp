#pragma once
// Fabrication patterns (DESIGN.md "Fabrication", paper section 4 end: "we
// flatten each patch and pack the resulting 2D patterns"): every flattened
// patch becomes a closed sewing (weld) line in real units, a cut line offset by
// the seam allowance, prestress compensation along warp and weft, labels,
// matching marks along the seams and corner marks, nested on a fabric roll.
//
// Coordinates of the results are millimetres at real size, in the roll frame:
// x along the roll length (the warp), y across the roll width, y up, the roll
// occupies [0, roll_length_mm] x [0, roll_width_mm]. Patterns are never
// mirrored: the side facing the viewer is the side whose boundary is
// counter-clockwise in the flattening.
//
// Symmetric designs: a piece may be marked as the exact image of another
// (PatternPiece::mirror_of), a reflection (cut from the flipped cloth) or a
// congruent copy. It stays a part of its own on the roll (it has other seam
// partners), drawn as its own flattening, but its label says which pattern it
// repeats ("P5 = P2 mirrored"), the representative's label how many are cut
// ("P2 x2"), and an automatically chosen warp direction of a reflection is
// the mirror of its representative's, so both cloths have the warp in
// corresponding directions on the structure.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "velum/core/mesh.hpp"
#include "velum/fabricate/nesting.hpp"
#include "velum/fabricate/polygon2d.hpp"

namespace velum {

/// Unit of the real size (what `PatternOptions::scale` converts model units into).
enum class LengthUnit { mm, cm, m, in };
/// Millimetres in one unit (1, 10, 1000, 25.4).
double millimetres_per(LengthUnit unit);
/// "mm", "cm", "m", "in".
std::string_view to_string(LengthUnit unit);
/// Parses "mm" | "cm" | "m" | "in"; throws InvalidInputError otherwise.
LengthUnit parse_length_unit(std::string_view text);

/// One flattened patch as the developability stage hands it over.
struct PatternPiece {
  int id = -1;                       ///< patch id (printed as "P<id>"); unique over the pieces
  Eigen::MatrixX2d uv;               ///< #n by 2 flat vertex positions, model units
  std::vector<int> boundary;         ///< #b ordered boundary loop of uv rows, counter-clockwise, not closed
  /// #b global mesh vertex id of each boundary vertex: the two sides of a seam
  /// agree on them, which orients every seam (from its end with the lower id)
  /// so that matching marks land at corresponding places. Required when any
  /// edge is a seam; may be empty for a piece with free edges only.
  std::vector<int> boundary_global;
  /// #b seam id of boundary edge i (boundary[i] -> boundary[(i+1) % b]), or -1
  /// for a free mesh boundary edge (hemmed). A seam id is a curve shared by
  /// exactly two pieces; its edges form one contiguous run on each of them
  /// (a seam id with several runs on the same pair is split by end vertices).
  std::vector<int> edge_seam;
  /// #b (or empty): 1 where the boundary vertex is a layout corner. Vertices
  /// where the seam id changes are marked as corners too.
  std::vector<char> corner;
  /// #b (or empty): 1 where free boundary edge i lies on a rigid edge or mast
  /// ring (LoopSupport::Fixed): sewn to a keder or bolt rope in the beam's
  /// track instead of hemmed (the hem allowance holds the keder pocket).
  std::vector<char> edge_rigid;
  /// Optional direction in uv (radians from +u) to lay along the warp (e.g.
  /// the main stress direction); NaN lets `PatternOptions::orientation` choose.
  double warp_angle = std::numeric_limits<double>::quiet_NaN();
  /// Symmetry: the id of the piece whose pattern this piece is the exact
  /// image of (PatchMap::mirror_of), or -1 for a pattern of its own. That
  /// piece must be among the pieces and not itself an image. The uv of the
  /// image is the representative's uv with u negated (mirrored) or unchanged
  /// (a copy), vertex for vertex in the image's own vertex order.
  int mirror_of = -1;
  /// With mirror_of >= 0: true when the image is a reflection (cut from the
  /// flipped cloth), false for a congruent copy (e.g. a half-turn). Must be
  /// false when mirror_of is -1.
  bool mirrored = false;
};

/// How the warp direction of a piece is chosen when the piece does not give one.
enum class PatternOrientation {
  min_area_rect,   ///< longer side of the minimal-area bounding rectangle of the convex hull
  principal_axes,  ///< major axis of the area moments of the outline
  as_given,        ///< +u is the warp
};

/// Corner treatment of the allowance offset.
enum class AllowanceJoin { round, miter, square };

struct PatternOptions {
  LengthUnit units = LengthUnit::m;  ///< unit that `scale` converts model units into (and the DXF unit)
  double scale = 1.0;                ///< real length = model length x scale, in `units`; > 0
  double allowance_mm = 10.0;        ///< seam allowance at real size (mm); 0 cuts on the sewing line
  double hem_mm = -1.0;              ///< allowance of free (hemmed) edges, mm; negative = allowance_mm
  AllowanceJoin join = AllowanceJoin::round;
  /// Prestress compensation: the pattern is shrunk by these percentages along
  /// the warp (roll length, x) and the weft (roll width, y) so that it reaches
  /// its flattened size when tensioned. In [0, 50).
  double warp_shrink_percent = 0.0;
  double weft_shrink_percent = 0.0;
  PatternOrientation orientation = PatternOrientation::min_area_rect;
  double mark_spacing_mm = 500.0;    ///< at most this far between matching marks along a seam
  double notch_length_mm = 5.0;      ///< notch (matching/corner mark) length, capped at 60% of the allowance
  double seam_label_height_mm = 10.0;
  /// 0 = from the pattern size (60% of the label's clearance, 5..100 mm; a
  /// symmetry label such as "P5 = P2 mirrored" is made smaller, down to 5 mm,
  /// so that its estimated width stays within 1.8 x the clearance).
  double patch_label_height_mm = 0;
  bool nest = true;                  ///< false: leave patterns at their local origin, side by side along x
  NestOptions nesting;               ///< roll width, spacing between parts, rotations
  /// Split a pattern that does not fit across the roll (with its allowance,
  /// at any allowed rotation) into cloth panels along the warp (see
  /// make_patterns). false: keep whole patterns (such a pattern then throws).
  /// Only with `nest`.
  bool panels = true;
  double panel_overlap_mm = -1.0;    ///< weld overlap added at panel seams, mm; negative = allowance_mm
};

/// A short segment drawn on a pattern: a matching notch across a seam or a corner mark.
struct MarkSegment {
  /// notch: matching mark across a seam between patches; corner: corner mark;
  /// panel: matching mark across a panel seam (seam = its PatternsResult::panel_seams index).
  enum class Kind { notch, corner, panel };
  Vec2 a = Vec2::Zero();  ///< on the sewing line
  Vec2 b = Vec2::Zero();  ///< into the allowance (inwards when the allowance is 0)
  Kind kind = Kind::notch;
  int seam = -1;          ///< seam id of a notch, -1 for a corner
  int index = -1;         ///< notch number along the seam (1, 2, ... in seam direction); corner: boundary index
};

/// A text label: the patch id, or a seam id with its partner patch.
struct PatternLabel {
  Vec2 position = Vec2::Zero();  ///< centre of the text
  /// Baseline direction, radians counter-clockwise from +x, in (-pi/2, pi/2]
  /// (never upside down on the roll); the patch label runs along the roll (0).
  double angle = 0;
  double height_mm = 10;
  std::string text;
  int seam = -1;                 ///< -1 for the patch label (and for a panel seam label)
  int panel_seam = -1;           ///< index in PatternsResult::panel_seams for a panel seam label, else -1
  bool rigid_edge = false;       ///< a "keder" label of a run of rigid edges (PatternPiece::edge_rigid)
};

/// One side of a seam on a pattern. On a panel (Pattern::panel > 0) a seam
/// side is one contiguous piece of the seam run that lies on this panel: a
/// run crossed by panel seams has one side per piece, each with the notches
/// that fall on it (so the notches of a seam still add up to the same number
/// on both patterns). A panel seam side (Pattern::panel_seams) has seam = its
/// index in PatternsResult::panel_seams, partner = the same patch id and
/// partner_panel = the panel on the other side.
struct SeamSide {
  int seam = -1;             ///< seam id
  int run = 0;               ///< which run of that seam id (0 unless the seam id has several curves)
  std::string name;          ///< "S<id>" or "S<id>.<run>"
  int partner = -1;          ///< id of the piece on the other side
  int first_edge = 0;        ///< boundary edge index where the run starts (counter-clockwise)
  int num_edges = 0;
  bool forward = true;       ///< counter-clockwise order runs in seam direction (from the lower global id)
  double length_mm = 0;      ///< length of the sewing line along this side (after compensation)
  double matched_length_mm = 0;  ///< mean length of the two sides: marks are spaced on it
  int num_marks = 0;         ///< matching notches on this side (the same on the other side)
  int partner_panel = 0;     ///< panel number of the partner for a panel seam, else 0
};

/// A panel seam: a straight weld along the warp (roll x) between two panels
/// of one pattern, where the pattern was cut at y = const.
struct PanelSeam {
  std::string name;          ///< "W<index+1>"
  int patch = -1;            ///< the pattern's (piece's) id
  int lower = 0, upper = 0;  ///< panel numbers below (smaller y) and above the seam
  double length_mm = 0;      ///< length of the weld line, the same on both panels
  int num_marks = 0;         ///< matching notches on each side
};

/// One finished pattern, or one cloth panel of a pattern: a part cut from
/// the roll. All geometry in mm, roll frame.
struct Pattern {
  int id = -1;                 ///< the piece id (the same on all panels of a pattern)
  int piece = -1;              ///< index in the input vector
  /// "P<id>", or "P<id>.<panel>" for a panel: the patch label's text, which
  /// goes on with " x2" / " = P2 mirrored" under symmetry (see copies).
  std::string name;
  int panel = 0;               ///< 0: the whole pattern; k >= 1: panel k (numbered by y, then x, before nesting)
  int num_panels = 1;          ///< how many panels the pattern was split into (1: not split)
  std::vector<Vec2> sew;       ///< sewing (weld) line: the compensated flattening, closed, counter-clockwise
  std::vector<Vec2> cut;       ///< cut line: sew grown by the allowance, closed, counter-clockwise
  std::vector<MarkSegment> marks;
  /// The warp (grain) line: a double-headed arrow laid along the warp (roll x
  /// before nesting; it turns with the part only under free rotation), inside
  /// the sewing line below the patch label. Segments, the shaft first, then
  /// the two barbs at each end.
  std::vector<std::array<Vec2, 2>> warp_arrow;
  std::vector<PatternLabel> labels;  ///< labels[0] is the patch label
  std::vector<SeamSide> seams;
  std::vector<SeamSide> panel_seams;  ///< the panel seam sides of a panel (overlap edges), else empty
  double sew_area_mm2 = 0, cut_area_mm2 = 0, sew_perimeter_mm = 0;
  /// Affine map from the piece's uv (model units) to the roll: x = linear * uv + offset.
  Eigen::Matrix2d linear = Eigen::Matrix2d::Identity();
  Vec2 offset = Vec2::Zero();
  double warp_angle = 0;       ///< uv direction laid along the warp (radians)
  double roll_rotation = 0;    ///< rotation the nesting applied on top (0 or pi unless free rotation)
  /// Symmetry (PatternPiece::mirror_of / mirrored, the same on all panels of
  /// a pattern): the id of the pattern this part is the image of, -1 for a
  /// representative (a pattern of its own); mirrored: a reflection, cut from
  /// the flipped cloth, not a congruent copy.
  int mirror_of = -1;
  bool mirrored = false;
  /// On an image: the part of pattern mirror_of this part repeats, by its
  /// Pattern::panel (0: the whole pattern; k: panel k of the representative,
  /// whose panels were found to be the images of the image's panels); -1 when
  /// the two were split differently (then each panel is cut on its own, with
  /// a warning). -1 on a representative.
  int mirror_panel = -1;
  /// On a representative part: how many parts are cut to this outline, itself
  /// included (1 + the parts with mirror_of == id and mirror_panel == panel).
  /// 1 on an image. The patch label reads "P2 x2" when > 1.
  int copies = 1;
};

struct PatternsResult {
  /// The parts on the roll: in input order, a split pattern replaced by its
  /// panels (consecutive, panel 1 first).
  std::vector<Pattern> patterns;
  LengthUnit units = LengthUnit::m;
  double scale = 1.0;
  double roll_width_mm = 0;
  double roll_length_mm = 0;      ///< roll used, from x = 0 to the end of the last part
  double utilization = 0;         ///< total cut area / (roll_width x roll_length)
  std::string nesting_method;     ///< "libnest2d", "shelf" or "none"
  bool nesting_fallback = false;  ///< libnest2d failed or was rejected: the shelf packer was used
  std::string nesting_message;    ///< why, when it fell back
  std::vector<std::string> warnings;
  int num_seams = 0;              ///< seam curves (each with two sides)
  int num_marks = 0;              ///< matching notches over all patterns (seams between patches)
  /// The worst difference between the two sides' sewing-line lengths of a
  /// seam between patches, in mm and in percent of their mean (the matched
  /// seams of velum design keep it near 0; marks are spaced on the mean).
  double worst_seam_mismatch_mm = 0, worst_seam_mismatch_pct = 0;
  int num_patterns = 0;           ///< input pieces (= patterns.size() when nothing was split)
  /// Distinct patterns: pieces with mirror_of == -1 (= num_patterns without symmetry).
  int num_distinct = 0;
  int num_split = 0;              ///< patterns split into panels
  int num_panels = 0;             ///< parts that are panels (0 when nothing was split)
  double keder_length_mm = 0;     ///< sewing-line length of the rigid edges (PatternPiece::edge_rigid) over all patterns
  double panel_overlap_mm = 0;    ///< weld overlap used at panel seams
  std::vector<PanelSeam> panel_seams;
  int num_panel_marks = 0;        ///< matching notches on panel seams, both sides counted
};

/// Builds the patterns of the flattened pieces and nests them on the roll.
/// Checks: ids unique; array sizes (#b); uv rows in range and finite; the
/// boundary counter-clockwise and simple; each seam curve on exactly two
/// different pieces; mirror_of -1 or the id of another piece whose own
/// mirror_of is -1 (and mirrored only with mirror_of). Throws InvalidInputError naming the piece (and seam) for
/// a violation, or a pattern that cannot fit across the roll in any allowed
/// orientation (with `panels` off, or when it cannot be panelled). A pattern
/// whose warp orientation is too wide for the roll is turned by 90 degrees,
/// with a warning.
///
/// Cloth panels (`panels`, with `nest`): after compensation, allowance, marks
/// and labels, a pattern whose cut line still does not fit across the roll at
/// any allowed rotation is cut by straight panel seams y = const (parallel to
/// the warp) into panels that each fit with their allowances, welded with
/// `panel_overlap_mm` of overlap on each side of a panel seam (other edges
/// keep their seam or hem allowance). The panels replace the pattern in
/// `patterns` (parts "P<id>.1", "P<id>.2", ...), with matching notches
/// (Kind::panel) along each panel seam and the seam drawn on the sewing line;
/// see split_into_panels (panels.hpp) for the band height and the details.
/// When the roll is narrower than 2 x max(overlap, allowance, hem) + spacing
/// no panel fits: InvalidInputError naming the pattern (not the "does not fit
/// across the roll" of the nesting, so a caller cannot mistake it for a case
/// a wider sheet would solve).
///
/// Matching marks: each seam is directed from its end with the lower global
/// vertex id (a closed seam starts at its lowest id, towards the lower of its
/// two neighbours). Its n = ceil(L / mark_spacing) intervals are measured on
/// L = the mean of the two sides' 2D lengths after compensation, and the n-1
/// notches sit at the arc-length fractions k/n of each side, so both sides get
/// the same number at corresponding places even when the flattening stretched
/// one side a little more than the other.
///
/// Allowance: a uniform allowance is one Clipper offset of the closed outline
/// (round, mitred or squared corners). When hems differ from seams, the cut
/// line is the union of the outline, one rectangle per edge (the edge pushed
/// out by its own allowance) and, at each convex vertex, a join: a round
/// sector between two edges of equal allowance (round join), otherwise the
/// mitre where the two offset lines meet (bevelled beyond 3x the allowance).
/// So where a seam meets a hem of allowance 0, the seam allowance ends flush
/// with the hem line, as cut by hand.
///
/// Symmetry: an image piece (mirror_of >= 0) without its own warp_angle gets,
/// when mirrored, the mirror of its representative's warp angle (a -> pi - a,
/// given or chosen), so on the roll it is the representative's outline
/// reflected across the warp; a congruent copy gets the automatic choice.
/// Patch labels (labels[0]; Pattern::name stays "P<id>"): the representative
/// "P2 x2" (copies), the image "P5 = P2 mirrored" or "P5 = P2" (a copy); on
/// panels "P2.1 x2" and "P5.3 = P2.1 mirrored" (panels matched by their
/// position in the representative's uv). A warning when an image's outline
/// area differs from its representative's by more than 1e-6 relative.
PatternsResult make_patterns(const std::vector<PatternPiece>& pieces, const PatternOptions& options = {});

/// The cut line of a closed counter-clockwise sewing line (mm) grown by a
/// per-edge allowance (edge i: sew[i] -> sew[i+1]), as described above for
/// make_patterns; the sewing line itself when every allowance is 0. Throws
/// InvalidInputError when the sizes differ.
std::vector<Vec2> grow_by_allowance(const std::vector<Vec2>& sew, const std::vector<double>& edge_allowance,
                                    AllowanceJoin join = AllowanceJoin::round);

}  // namespace velum
