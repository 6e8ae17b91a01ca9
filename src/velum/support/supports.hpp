#pragma once
// Supports of the tensile membrane: poles, ropes and ground anchors (paper
// section 6.1, eq. 6 and Fig. 8; DESIGN.md "Supports").
//
// Every anchor that is neither on the ground nor force-free must be held by
// ropes to a few vertical poles. With f_i the membrane's pull on anchor i and
// d_ij the unit direction from the anchor to the attachment point of pole j at
// height h_ij, the ropes solve (eq. 6)
//
//   min  sum_i |sum_j t_ij d_ij + f_i|^2 / s^2 + lambda * #ropes
//   s.t. t_ij >= 0,  h_ij in a feasible interval of the pair (i, j),
//        |sum_j t_ij d_ij + f_i| <= residual * |f_i|   (else: ground-fixed),
//
// (the paper writes f_i for the reaction the ropes must supply, -f_i here), s
// the force scale of SupportOptions::scale. Given the poles the problem
// separates per anchor: each anchor's heights are discretized (a few per
// feasible interval) and every rope subset of 1..3 ropes is tried, its
// tensions being the non-negative least squares on that subset. This is the
// exact optimum of the l0 objective over the discrete options, because an NNLS
// optimum in 3D never needs more than 3 ropes (Caratheodory), so an MILP (CBC)
// would only find the same answer more slowly.
//
// Poles are vertical, stand on the ground plane z = ground (the lowest
// boundary vertex of the membrane), and are chosen greedily: starting from
// the optional centre pole and SupportOptions::poles, the boundary vertex that
// most reduces (first) the number of anchors no rope set can balance within
// the residual threshold and (then) the sum of their best residual ratios is
// added, while such anchors remain, poles remain (max_poles) and a pole
// helps. A run with max_poles = k + 1 therefore extends the run with k
// (greedy poles left without ropes by the final choice are then dropped).
// Anchors still unbalanced are fixed to the ground (SupportKind::Ground or
// Pillar); their force is carried there and they get no ropes.
#include <memory>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/symmetry.hpp"
#include "velum/membrane/membrane.hpp"

namespace velum {

class DistanceQuery;

/// How an anchor is held.
enum class SupportKind {
  Rope,    ///< by its ropes (possibly none when its force is zero), residual within the threshold
  Ground,  ///< on the ground (AnchorKind::Fixed, or within ground_tolerance of the ground plane), or left
           ///< unbalanced by the ropes with a force that does not point up: tied to the ground
  Pillar,  ///< left unbalanced by the ropes and its reaction -f points within pillar_angle_deg of
           ///< straight up: a vertical post from the ground below carries it (typically an interior
           ///< anchor with no pole above it)
  Edge,    ///< a vertex of a rigid edge or mast ring (AnchorKind::Edge): the edge's structure carries it
  Mast,    ///< a mast head (AnchorKind::Mast): the mast (and its guys) carry it
};

/// Name of a kind: "rope", "ground", "pillar", "edge", "mast".
const char* support_kind_name(SupportKind k);

/// Scale s of the forces in the objective, so that lambda is dimensionless.
enum class ForceScale {
  MeanForce,  ///< s = mean |f_i| over the anchors that need ropes (eq. 6 exactly, up to the factor 1/s^2)
  PerAnchor,  ///< s = |f_i| for anchor i: every anchor's residual counts relative to its own force
};

struct SupportOptions {
  /// Uniform membrane prestress (force per length, e.g. kN/m with a mesh in metres):
  /// f_i = prestress * Anchor::force, in kN for a mesh in metres.
  double prestress = 1.0;
  /// P_max: boundary poles at most (the centre pole is extra).
  int max_poles = 4;
  /// Add a vertical pole at the centroid of the (x, y) of the anchors that need ropes.
  bool centre_pole = false;
  /// Boundary vertices that are poles from the start (count toward max_poles).
  std::vector<int> poles;
  /// Cap on attachment heights above the ground, mesh units (<= 0: max_height_factor x the
  /// height of the membrane's bbox above the ground).
  double max_height = 0;
  double max_height_factor = 1.5;
  /// Allowed residual force |sum t d + f| as a fraction of |f_i|.
  double residual = 0.1;
  /// Cost of one rope in the objective (paper: 0.5), against squared forces divided by s^2.
  double lambda = 0.5;
  ForceScale scale = ForceScale::MeanForce;
  /// Attachment heights tested per anchor-pole pair: h_k = k * max_height / height_samples, k = 1..n.
  int height_samples = 32;
  /// Heights kept per feasible interval as rope options (evenly spread over its samples, ends included).
  int heights_per_interval = 3;
  /// Ropes per anchor, 1..3 (3 reaches the NNLS optimum over all options).
  int max_ropes = 3;
  /// Boundary vertices considered as poles, spread evenly by arc length over the boundary loops
  /// (all when there are fewer).
  int max_candidates = 64;
  /// Rope options kept per anchor: the ones best aligned with -f_i.
  int max_options = 40;
  /// Length trimmed off the anchor end of a rope before the clearance test, fraction of the bbox diagonal.
  double trim = 1e-3;
  /// Anchors within this height of the ground plane are ground anchors, fraction of the bbox diagonal.
  double ground_tolerance = 1e-3;
  /// Unbalanced anchors whose reaction -f is within this angle of +z become pillars.
  double pillar_angle_deg = 30.0;
  /// Threads for the clearance tests (0 = all hardware threads); results do not depend on it.
  int threads = 0;
  /// Mirror symmetry of the membrane (maps of its vertices, transforms in its
  /// units; null or empty = none): pole candidates are closed under it, poles
  /// are added by orbits (all images at once, within max_poles), and an anchor
  /// that is the image of a lower-numbered one gets that one's ropes, mirrored.
  /// An anchor on a mirror plane shares each rope's tension with the mirror
  /// rope, so it may have up to twice max_ropes ropes.
  std::shared_ptr<const SymmetryGroup> symmetry;
};

/// A closed interval of attachment heights above the ground, mesh units.
struct HeightInterval {
  double low = 0, high = 0;
  bool contains(double h, double tol = 1e-12) const { return h >= low - tol && h <= high + tol; }
};

struct SupportPole {
  int vertex = -1;            ///< boundary vertex of the membrane, -1 for the centre pole
  Vec3 foot = Vec3::Zero();   ///< on the ground plane
  double height = 0;          ///< top above the foot: the highest rope attachment (0 when unused)
  /// Highest attachment that keeps a boundary pole clear of the membrane
  /// (pole_clear_height); the centre pole is a mast through the membrane
  /// (a ring at its top, as in tents) and gets the height cap.
  double clear_height = 0;
  bool centre = false;
  int num_ropes = 0;
};

struct SupportRope {
  int anchor = -1;            ///< index into SupportResult::anchors (= the input anchors)
  int pole = -1;              ///< index into SupportResult::poles
  double height = 0;          ///< attachment height above the ground
  HeightInterval interval;    ///< the feasible interval that holds it
  double tension = 0;         ///< >= 0, force units (prestress x mesh units)
  Vec3 direction = Vec3::Zero();  ///< unit, anchor -> attachment point
  Vec3 start = Vec3::Zero(), end = Vec3::Zero();  ///< anchor position, attachment point
  double length() const { return (end - start).norm(); }
};

struct AnchorSupport {
  int vertex = -1;
  Vec3 position = Vec3::Zero();
  SupportKind kind = SupportKind::Rope;
  bool on_ground = false;          ///< AnchorKind::Fixed or on the ground plane: held from the start (kind Ground)
  Vec3 force = Vec3::Zero();       ///< membrane pull on the anchor, prestress x Anchor::force
  Vec3 rope_force = Vec3::Zero();  ///< sum of t d over its ropes
  Vec3 residual = Vec3::Zero();    ///< rope_force + force: unbalanced (for Ground/Pillar: of the best ropes)
  double residual_ratio = 0;       ///< |residual| / |force| (0 for a zero force)
  /// Smallest ratio any non-negative rope set on the final poles reaches, whatever lambda
  /// (ground anchors: 0).
  double best_residual_ratio = 0;
  Vec3 ground_force = Vec3::Zero();  ///< reaction carried by the ground or pillar (-force), else 0
  double objective = 0;            ///< |residual|^2 / s^2 + lambda * ropes (Rope anchors)
  std::vector<int> ropes;          ///< indices into SupportResult::ropes
};

struct SupportResult {
  /// Centre pole first (if any), the given poles, then the greedy ones in order of addition
  /// (greedy poles that end up without ropes are dropped).
  std::vector<SupportPole> poles;
  std::vector<SupportRope> ropes;      ///< grouped by anchor
  std::vector<AnchorSupport> anchors;  ///< same order as the input anchors
  double ground_z = 0;                 ///< the ground plane
  double max_height = 0;               ///< the cap used, mesh units above the ground
  double force_scale = 0;              ///< s of ForceScale::MeanForce (mean |f_i| of the rope-needing anchors)
  int num_rope_anchors = 0, num_ground = 0, num_pillars = 0;
  int num_candidates = 0;              ///< boundary vertices considered as poles
  int dropped_poles = 0;               ///< greedy poles removed for having no rope
  double total_tension = 0;            ///< sum of rope tensions
  double total_rope_length = 0;
  double objective = 0;                ///< sum over Rope anchors of AnchorSupport::objective
  double max_residual_ratio = 0;       ///< over Rope anchors
  double total_residual = 0;           ///< sum of |residual| over Rope anchors
  double total_best_residual = 0;      ///< sum of |f_i| * best_residual_ratio over all anchors
  long clearance_tests = 0;            ///< segment-membrane tests made
  double time_s = 0;
};

/// Poles, ropes and ground anchors for a membrane and its anchors.
/// membrane: the final tensile surface (#V by 3, any units); anchors: from the
/// membrane stage / design() in the same units (vertex, position, kind, force
/// per unit tension). Throws InvalidInputError for an option out of range, an
/// anchor vertex out of range, or a pole vertex that is not on the boundary.
SupportResult design_supports(const TriMesh& membrane, const std::vector<Anchor>& anchors,
                              const SupportOptions& options = {});

/// Checks the options; throws InvalidInputError naming the bad one.
void validate(const SupportOptions& options);

/// Feasible attachment heights of a rope from `anchor` to the vertical pole
/// standing at foot_xy: the heights h_k = k * max_height / samples (k =
/// 1..samples) for which the segment from anchor + trim * d to (foot_xy,
/// ground_z + h_k) does not touch the membrane (DistanceQuery::
/// segment_intersects), merged into runs of consecutive samples, lowest
/// first. A rope shorter than 2 trim is infeasible.
std::vector<HeightInterval> rope_height_intervals(const DistanceQuery& membrane, const Vec3& anchor,
                                                  const Vec2& foot_xy, double ground_z, double max_height,
                                                  int samples, double trim);

/// Height above the ground up to which the vertical pole standing at
/// foot_xy clears the membrane: the first hit of the upward ray from
/// (foot_xy, ground_z), ignoring hits within trim of own_vertex (the
/// boundary vertex a boundary pole stands at; null for none), less trim,
/// capped at max_height. A boundary pole's ropes attach at most this high,
/// so no pole pierces the membrane above (or below) its vertex.
double pole_clear_height(const DistanceQuery& membrane, const Vec2& foot_xy, double ground_z, double max_height,
                         const Vec3* own_vertex, double trim);

/// Non-negative least squares min |A x - b|, x >= 0, for a 3 by n matrix A
/// (Lawson-Hanson active set). Returns the residual |A x - b|; x gets n entries.
double nnls3(const Eigen::Matrix3Xd& A, const Vec3& b, Eigen::VectorXd& x);

}  // namespace velum
