#pragma once
// The developability loop (paper section 4.2 and Fig. 4; DESIGN.md
// "Flattening"): flatten every patch (Tutte + flip-free ARAP), take each flat
// triangle as the rest shape of its 3D triangle, relax the welded 3D
// membrane to the minimum of stretch against those rest shapes + a
// thin-shell bending energy measured from the smooth membrane (anchors
// fixed, tethered to the target; physics/shell.hpp), re-flatten
// warm-started, repeat until every patch's edge stretch is within the limit
// or an iteration cap. The bending term keeps the surface smooth: a patch
// that cannot be made nearly developable without pleats stays beyond the
// stretch limit (and refinement gives it a seam) instead of crumpling.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velum/core/mesh.hpp"
#include "velum/core/symmetry.hpp"
#include "velum/core/topology.hpp"
#include "velum/develop/flatten.hpp"
#include "velum/physics/smoothness.hpp"

namespace velum {

struct DevelopOptions {
  /// Limit on the mean edge stretch of a patch (fraction; DESIGN.md default 1%).
  double max_avg_stretch = 0.01;
  /// Limit on the max edge stretch of a patch (fraction; default 6%, as
  /// DesignParams: a smooth membrane keeps its anchors' cone points).
  double max_max_stretch = 0.06;
  /// Cap on the rounds of (shell relaxation + re-flatten). 0 = flatten only.
  int max_iterations = 20;
  /// Stop early when the patches beyond the limits got closer to them by
  /// less than stall_improvement (relative, summed excess over the limits)
  /// in the last stall_rounds rounds: they will not make it (0 = never).
  int stall_rounds = 4;
  double stall_improvement = 0.05;
  /// Also stop when, at stall_reach times the progress rate of the last
  /// stall_rounds rounds, the rounds left before max_iterations would not
  /// bring the patches within the limits (0 = never).
  double stall_reach = 2.0;
  /// ARAP iterations of the first flattening of each patch (from Tutte).
  int arap_iterations = 300;
  /// ARAP iterations of each warm-started re-flattening.
  int rearap_iterations = 60;
  /// Relative energy decrease below which ARAP stops.
  double arap_tolerance = 1e-7;
  /// Local/global iterations of the shell relaxation per round.
  int shell_iterations = 30;
  /// Bending length of the shell relaxation, a fraction of the membrane's
  /// bbox diagonal: the bending weight is its square (physics/shell.hpp).
  /// Larger keeps the surface closer to the membrane's smooth shape and
  /// leaves more stretch; 0 turns bending off (the surface may pleat).
  double bending_length = 0.001;
  /// > 0: the bending reference follows the relaxed surface at scales above
  /// this length (a fraction of the diagonal): each round it is the
  /// membrane plus the displacement so far, diffused over this length. Only
  /// the ripples finer than it then cost bending, and the patch-wide change
  /// of shape that developability needs is free. 0 = the reference is the
  /// membrane.
  double bending_smoothing = 0.02;
  /// A patch that creases (smoothness rule) gets its bending weight
  /// multiplied by bending_growth for the next round, up to
  /// max_bending_scale x the base weight.
  double bending_growth = 4.0;
  double max_bending_scale = 64.0;
  /// Hard bound on where the relaxation may take a free vertex: within
  /// tether_radius of its row in tether_centres (#V by 3, e.g. the target
  /// surface the membrane approximates). Empty centres or radius 0 = off.
  Eigen::MatrixX3d tether_centres;
  double tether_radius = 0.0;
  /// Mirror symmetry of the membrane (null or empty = none): the relaxed
  /// positions are made symmetric after every round, and the pattern of a
  /// patch that is the mirror image of a lower-numbered one is that one's
  /// pattern, reflected (PatchMap::mirror_of), so both cloths are cut alike.
  std::shared_ptr<const SymmetryGroup> symmetry;
  /// Where the free vertices start (#V by 3, e.g. the relaxed membrane of a
  /// similar layout); empty = the membrane itself. Anchors always start, and
  /// stay, at their membrane positions; the bending targets and the
  /// displacements are measured from the membrane whatever the start.
  Eigen::MatrixX3d initial_positions;
  /// Pull the initial positions that lie beyond the tether back onto it
  /// (a start from another layout's relaxation, which a new membrane may have
  /// carried beyond it).
  bool start_within_tether = false;
  /// Smoothness of the result is measured against this shape (#V by 3, e.g.
  /// the target) and the membrane (physics/smoothness.hpp); empty = the
  /// membrane alone.
  Eigen::MatrixX3d smoothness_target;
  /// The rule; the fixed vertices (anchors) are added to its exempt vertices.
  SmoothnessOptions smoothness;
  /// Threads for the per-patch flattening and the shell's per-face steps;
  /// 0 = all hardware threads. The result does not depend on it.
  int threads = 0;
};

/// One patch's flat map and statistics. Distortions are in percent (Avg D:
/// unweighted mean over the patch's triangles), displacements in percent of
/// the membrane's bounding-box diagonal.
struct PatchMap {
  int id = -1;                 ///< patch id from face_patch
  std::vector<int> vertices;   ///< #v local -> global vertex id (ascending)
  std::vector<int> faces;      ///< #f local -> global face id
  Eigen::MatrixX3i F;          ///< #f by 3 local faces
  Eigen::MatrixX2d uv;         ///< #v by 2 flat pattern (mesh units); empty when not a disk
  bool disk = false;
  bool bijective = false;      ///< disk, no flipped triangle, boundary not self-overlapping
  bool within_limit = false;   ///< final avg_d / max_d within the stretch limits
  SmoothnessStats smoothness;  ///< bends of the final surface vs the target and the membrane
  int flipped = 0;
  int boundary_crossings = 0;
  int iterations = 0;          ///< rounds until within the limit (the cap when never)
  double avg_d_initial = 0, max_d_initial = 0;  ///< distortion of the first flattening, on the membrane
  double avg_d = 0, max_d = 0;                  ///< final distortion, on the final V
  double avg_d_area_weighted = 0;               ///< final, weighted by 3D area
  double area_3d = 0, area_2d = 0;              ///< final 3D area and flat area
  double max_displacement = 0, mean_displacement = 0;  ///< of the patch's vertices, % of diagonal
  std::string message;         ///< why it is not bijective (empty when it is)
  /// Symmetry (DevelopOptions::symmetry): >= 0 when this pattern is the exact
  /// image of patch mirror_of's pattern (the lowest id of its orbit); mirrored
  /// when the image is a reflection (cut it from the flipped cloth), not a half-turn.
  int mirror_of = -1;
  bool mirrored = false;
};

struct DevelopResult {
  Eigen::MatrixX3d V;                ///< #V by 3 membrane after the loop
  std::vector<PatchMap> patches;     ///< ordered by patch id
  int iterations = 0;                ///< rounds done
  bool converged = false;            ///< every patch bijective, within the limit and smooth
  bool stalled = false;              ///< stopped early: no progress towards the limits (DevelopOptions::stall_rounds)
  double avg_d_initial = 0, max_d_initial = 0;  ///< over all triangles, percent
  double avg_d = 0, max_d = 0;                  ///< over all triangles, percent
  double max_displacement = 0, mean_displacement = 0;  ///< over all vertices, % of diagonal
  double diagonal = 0;               ///< bbox diagonal of the input membrane
  SmoothnessResult smoothness;       ///< of V against DevelopOptions::smoothness_target and the membrane
  int shell_iterations = 0;          ///< local/global iterations over all rounds
  std::string solver_failure;        ///< why the relaxation stopped on a numerical failure (empty: it did not)
};

/// Runs the developability loop on membrane (V #V by 3, F #F by 3) with its
/// topology, the patch of each face (face_patch, #F, ids >= 0) and the fixed
/// anchor vertices. Patches that cannot be mapped bijectively are reported in
/// their PatchMap, not thrown. Throws InvalidInputError for mismatched sizes
/// or out-of-range indices and anchors.
DevelopResult develop(const TriMesh& membrane, const Topology& topology, const Eigen::VectorXi& face_patch,
                      const std::vector<int>& fixed_vertices, const DevelopOptions& options = {},
                      const ProgressFn& progress = {});

}  // namespace velum
