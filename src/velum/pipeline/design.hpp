#pragma once
// The whole method end to end (paper sections 3, 5 "Layout Updating" and
// "Simplification", 6; DESIGN.md "Verdict and refinement"):
//
//   working mesh -> cross field -> paths until the layout is topologically
//   valid -> [membrane + anchors -> developability -> per-patch verdict ->
//   insert a path through the unresolved patches]* -> simplification (remove
//   paths in reverse order while the design stays valid) -> finalization
//   (shrink delta_max by bisection while the design stays valid) -> final map.
//
// Everything runs on a copy of the input scaled to bbox diagonal 1; the result
// is given back in the input's units. Errors are measured against the input.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/develop/develop.hpp"
#include "velum/develop/match_seams.hpp"
#include "velum/layout/layout.hpp"
#include "velum/layout/path_system.hpp"
#include "velum/membrane/edge_cables.hpp"
#include "velum/membrane/membrane.hpp"
#include "velum/mesh/remesh.hpp"
#include "velum/mesh/symmetry.hpp"
#include "velum/pipeline/boundary.hpp"

namespace velum {

/// Every parameter of a design (CLI options map 1:1 to these fields).
/// A seam the designer added (DesignParams::added_seams).
struct AddedSeam {
  std::vector<Vec3> points;  ///< input units, from the boundary to the boundary
  /// Between its points the seam follows the cross field (field_walk: along
  /// the principal directions, turning where it must), else the shortest
  /// edge path.
  bool along_field = false;
  bool operator==(const AddedSeam&) const = default;
};

struct DesignParams {
  /// Allowed two-sided distance between the membrane and the input, fraction of the bbox diagonal.
  double delta_max = 0.02;
  /// Share of delta_max the anchor problem may use; the rest is left for the
  /// developability step (which moves vertices) and for sampling between vertices.
  double membrane_share = 0.8;
  /// Edge-stretch limits of the flat patterns (fractions): mean and max over
  /// triangles. The max is 6%, not DESIGN.md's 3%: a smooth membrane keeps a
  /// few triangles stretched at its anchors' cone points, which the first
  /// version pleated away (README "Smoothness").
  double max_avg_stretch = 0.01;
  double max_max_stretch = 0.06;
  /// Smoothness of the developability loop (DevelopOptions): the bending
  /// length and the scale above which the bending reference follows the
  /// surface, fractions of the bbox diagonal.
  double bending_length = 0.001;
  double bending_smoothing = 0.02;
  /// Anchor problem (paper eq. 3-5).
  double w_anchor = 10.0;
  double anchor_spacing = 0.05;
  GroundMode ground = GroundMode::None;
  double ground_height = 0.0;  ///< input units (GroundMode::Height)
  /// Free boundaries: an edge cable in a sleeve along every boundary loop
  /// (Cable), or the paper's model where every boundary vertex is the
  /// average of its neighbours (Free: the edge sags between anchors and needs
  /// many of them). See membrane_model.hpp.
  EdgeModel edges = EdgeModel::Cable;
  /// Per boundary loop: free, cable (as edges says by default) or fixed (a
  /// rigid edge or mast ring, every vertex held); see boundary.hpp.
  BoundarySpec boundary;
  /// Mast candidates at the peaks of the surface (mast_candidates in
  /// membrane.hpp): -1 every peak, 0 none, N the N highest. The anchor
  /// solver picks among them like any other candidate.
  int max_masts = -1;
  /// Ridge and valley cables: creases of the working mesh whose faces meet
  /// at more than this dihedral angle (degrees), joining two boundary points,
  /// become the first seams, each with a cable whose tension is fitted to
  /// hold the fold (membrane_model.hpp, SeamCable); their ends are anchors.
  /// 0 = none.
  double crease_angle_deg = 25.0;
  /// Cable tension in force units (prestress x input length units, e.g. kN
  /// with kN/m and metres). 0 = fitted to the target: the tension whose
  /// circular arcs between anchors (radius T / prestress) match the mean
  /// geodesic curvature of the input's free boundary (DesignSummary::cable_tension).
  double cable_tension = 0.0;
  /// Membrane prestress, force per length (kN/m): only T / prestress matters for the shape.
  double prestress = 1.0;
  AnchorSolver anchor_solver = AnchorSolver::Fast;
  /// Proven lower bound on the anchor count of the final layout
  /// (MembraneOptions::bound_checks: feasibility LPs after the answer; 0 =
  /// none). The stage commands give it to the fast solver.
  int bound_checks = 0;
  /// Cross-field alignment weight.
  double field_alignment = 1.0;
  /// Candidate paths: farthest-point seeds (two candidates each) and their seed.
  int num_seeds = 40;
  std::uint64_t seed = 1;
  /// > 0: the baseline of the paper's Figure 9 instead of the field-guided
  /// layout: this many geodesic Voronoi patches, evaluated once (no refinement).
  int voronoi_regions = 0;
  /// Caps of the refinement. (No valid design of bench/table1.sh inserts
  /// more than 29 paths; negshell_anet_quad is valid from 41, 58 patches
  /// after the simplification.)
  int max_paths = 60;
  /// Seconds for one design's layout search (refinement, simplification,
  /// finalization, the anchor descent), checked between evaluations: once
  /// it is spent, a refinement with unsolved patches ends the design invalid
  /// and the later stages keep what they have. design() runs a second design when
  /// the symmetric one fails, and design_and_check() more (softer bending,
  /// a tighter delta); each has this limit of its own.
  double time_limit_s = 120.0;
  /// Each developability loop starts from the relaxed membrane of the last
  /// accepted evaluation (moved by the change of the membrane) instead of
  /// the membrane itself: patches a layout change did not touch start
  /// developed. The verdict is measured on the final state either way.
  bool warm_develop = true;
  /// Stages that can be switched off.
  bool simplify = true;
  bool finalize = true;
  /// Bisection steps of the finalization.
  int finalize_steps = 4;
  /// The fast anchor solver's descent (MembraneOptions::descent_iterations):
  /// anchors left out where the others, moved off their least-squares
  /// positions, still hold delta. The design tries it once on its final
  /// layout and keeps it when every patch stays solved (on every layout, the
  /// membrane pushed to delta everywhere left the developability loop too
  /// little room: more patches); the membrane stage uses it on its layout.
  bool anchor_descent = true;
  /// Matched seams: the two cloths of every seam get equal flat lengths,
  /// edge by edge (match_seams), after the developability loop.
  bool match_seams = true;
  /// Threads for flattening and distance queries (0 = all hardware threads).
  int threads = 0;
  /// Working mesh (remeshing of fine or sliver-ridden inputs).
  WorkingMeshOptions working;
  /// The designer's edits (pipeline/edits.hpp, `velum design --edits`),
  /// positions in input units: the working-mesh vertex nearest to each pinned
  /// point is always an anchor (with its mirror images in a symmetric
  /// design); the vertex nearest to each removed point is never one.
  std::vector<Vec3> pinned_anchors;
  std::vector<Vec3> removed_anchors;
  /// Seams the designer added, each a polyline of points (input units) from
  /// the boundary to the boundary: on the working mesh, an edge path through
  /// the vertices nearest to its points (the ends on the boundary), with its
  /// mirror images; a seam like a crease line's, ahead of every other (a
  /// crease that shares an edge with one is dropped).
  std::vector<AddedSeam> added_seams;
  /// Points (input units) no seam of the design passes through: the
  /// working-mesh vertex nearest to each and its neighbours (with their
  /// mirror images; the design's smoothed seams lie within an edge of the
  /// working mesh's vertices) are on no path, so a seam of a kept layout
  /// there is taken out and the patches on both sides merge (the remove_seam
  /// edit of a seam the design chose). Feature lines (creases, added seams)
  /// are not affected.
  std::vector<Vec3> removed_seams;
  /// Mirror symmetry (paper Fig. 12): Auto finds up to two orthogonal planes
  /// of the input within symmetry.tolerance; the design is then symmetric all
  /// the way down (working mesh, field, paths, anchors, developability,
  /// patterns). Planes: SymmetryOptions::planes in input units.
  SymmetryOptions symmetry;
};

/// The verdict of one patch.
struct PatchVerdict {
  int id = -1;
  int faces = 0;
  int corners = 0;
  bool topology_ok = false;   ///< disk, not self-glued
  bool bijective = false;
  double avg_d = 0, max_d = 0;   ///< percent
  double max_error = 0;          ///< max vertex deviation after developability, fraction of the diagonal
  SmoothnessStats smoothness;    ///< bends of the developed surface vs the target and membrane (physics/smoothness.hpp)
  bool solved = false;           ///< topology_ok, bijective, within delta, within the stretch limits and smooth
  std::string message;           ///< why the flat map is not bijective (empty when it is)
};

/// One evaluation of a layout (membrane + developability + verdict).
struct Evaluation {
  bool topology_valid = false;
  bool membrane_feasible = false;
  MembraneResult membrane;
  DevelopResult develop;
  std::vector<PatchVerdict> patches;
  bool all_solved = false;
  bool developed = false; ///< the developability loop ran (not when the membrane alone already fails)
  double delta = 0;       ///< the delta_max it was evaluated with (fraction)
  /// Of delta, what the developability loop's tether and the vertex check
  /// allow against the target (fraction): delta less the working mesh's
  /// two-sided distance to the input, so that the design is within delta of
  /// the input, not only of the working mesh. The anchored membrane keeps its
  /// share of delta while that stays within the tether.
  double budget = 0;
  /// The target positions it was evaluated against (#V by 3, normalized): the
  /// working mesh with the vertices the paths moved (PathSystem::vertices()
  /// at the time; a path taken out and put back may smooth them otherwise).
  Eigen::MatrixX3d target;
  double time_s = 0;
  double membrane_time_s = 0;  ///< of time_s: the anchor problem
  int num_unsolved() const;
};

/// A line of the refinement history, for the report.
struct DesignStep {
  std::string stage;      ///< "topology", "refine", "simplify", "finalize" or "anchors"
  int paths = 0, patches = 0, solved = 0, anchors = 0;
  double delta = 0;       ///< fraction
  bool accepted = false;
  double time_s = 0;      ///< since the start
};

struct DesignTimings {
  double working_mesh = 0, field = 0, candidates = 0, refine = 0, simplify = 0, finalize = 0, measure = 0, total = 0;
  double seam_match = 0;  ///< match_seams (part of measure)
};

/// The unsolved patches of a layout by the first rule each breaks, checked
/// in this order: not a disk; beyond delta when the membrane alone is (never
/// developed); not bijective; beyond delta after the developability loop;
/// creased; beyond the stretch limits (and nothing else).
struct UnsolvedCounts {
  int not_disks = 0, beyond_delta = 0, not_bijective = 0, creased = 0, stretch = 0;
  int total() const { return not_disks + beyond_delta + not_bijective + creased + stretch; }
  bool operator==(const UnsolvedCounts&) const = default;
};

/// The Table-1 row and friends; errors and distortions in percent.
struct DesignSummary {
  int patches = 0;
  int anchors = 0;         ///< point anchors: ground and selected (not the vertices of rigid edges)
  int edge_vertices = 0;   ///< vertices held by rigid edges and mast rings (LoopSupport::Fixed)
  int masts = 0;           ///< anchors held by masts (AnchorKind::Mast; counted in anchors)
  int seam_cables = 0;     ///< ridge and valley cables along crease seams (DesignParams::crease_angle_deg)
  double avg_error_pct = 0, max_error_pct = 0;        ///< two-sided, membrane vs input
  double avg_distortion_pct = 0, max_distortion_pct = 0;
  /// The delta_max the final layout was evaluated with (the finalization may
  /// lower it below DesignParams::delta_max); the measured figure is max_error_pct.
  double delta_pct = 0;
  double seam_length = 0;                              ///< bbox diagonals
  bool all_patches_valid = false;
  /// Equilibrium residual (membrane_model.hpp) of the membrane stage's
  /// equilibrium (DesignResult::equilibrium, before the developability loop) ...
  double equilibrium_residual = 0;
  /// ... and of the same equations on the exported surface (membrane.obj, after it).
  double exported_residual = 0;
  SmoothnessStats smoothness;                          ///< of the final membrane vs the target (all interior edges)
  double crease_allowance_deg = 0;                     ///< extra bend over the reference above which an edge is creased
  double max_displacement_pct = 0;                     ///< developability step
  int paths_inserted = 0, paths_final = 0;
  /// The final layout's unsolved patches (all zero for a valid design).
  UnsolvedCounts unsolved;
  int candidate_seeds = 0;  ///< seeds of the candidate paths used (params.num_seeds, doubled when they ran out)
  double working_mesh_distance_pct = 0;                ///< working mesh vs input (Hausdorff)
  double cable_tension = 0;                            ///< used (EdgeModel::Cable), force units; 0 for Free
  int symmetry_planes = 0;                             ///< mirror planes the design respects
  int distinct_patterns = 0;                           ///< patterns that are not the mirror image of another
  /// Proven lower bound on the anchor count for the final layout and delta
  /// (DesignParams::bound_checks; 0 = not computed) and whether it is met.
  int anchor_lower_bound = 0;
  bool anchors_proven_optimal = false;
  double time_s = 0;
};

/// The symmetry a design used (all empty when none).
struct DesignSymmetry {
  std::vector<SymmetryPlane> planes;  ///< input units
  std::vector<double> distance;       ///< per plane: distance between the input and its mirror image / diagonal
  std::string message;                ///< what detection found, or why no symmetry is used
  bool rebuilt = false;               ///< the working mesh was rebuilt by mirroring (else only moved)
  double working_change = 0;          ///< how much that changed the working mesh / diagonal
  /// Maps of target / membrane (transforms in input units); empty when none.
  SymmetryGroup group;
  /// Checks of the result, measured on the geometry (not on the maps): the
  /// largest distance from the mirror image of a seam vertex to the nearest
  /// seam vertex / diagonal, and the anchors whose mirror image is no anchor.
  double seam_mismatch = 0;
  int unmatched_anchors = 0;
};

struct PreparedSurface;

struct DesignResult {
  bool valid = false;
  std::string reason;                 ///< why not valid (empty when valid)
  // All geometry in input units.
  TriMesh target;                     ///< working mesh (the layout lives on it)
  TriMesh membrane;                   ///< final tensile surface, same connectivity as target
  TriMesh equilibrium;                ///< the membrane in equilibrium, before the developability loop
  Layout layout;
  std::vector<TracedPath> paths;
  std::vector<PatchMap> patterns;     ///< flat maps, uv in input units, seams matched (seam_match)
  /// The seams' flat lengths on their two cloths before and after matching
  /// (match_seams; lengths in input units).
  SeamMatchResult seam_match;
  std::vector<Anchor> anchors;        ///< positions in input units
  std::vector<CableSpan> cables;      ///< edge cable spans between anchors (EdgeModel::Cable), input units
  std::vector<BoundaryLoop> boundary_loops;  ///< the input's loops and their supports (length in input units)
  /// Height of the ground the masts stand on: params.ground_height with
  /// GroundMode::Height, else the lowest point of the input.
  double ground_z = 0;
  std::vector<PatchVerdict> patch_verdicts;
  DesignSummary summary;
  DesignTimings timings;
  std::vector<DesignStep> history;
  DesignSymmetry symmetry;
  /// The first paths of `paths` that are feature lines (creases, added seams).
  int feature_paths = 0;
  /// design_on_layout: how this design came about ("" for design()).
  std::string layout_note;
  /// The prepared surface it was designed on (pipeline/stages.hpp), which
  /// design_on_layout reuses when the new parameters prepare the same one.
  std::shared_ptr<const PreparedSurface> surface;
  bool remeshed = false;
  std::string working_mesh_reason;
  double bbox_diagonal = 0;           ///< of the input
};

/// Designs a tensile structure for the (cleaned) input mesh. Never throws for
/// a mesh that has no valid design: the best layout found is returned with
/// valid = false and the reason. Throws InvalidInputError for bad parameters.
DesignResult design(const TriMesh& input, const DesignParams& params = {}, const ProgressFn& progress = {});

/// Checks the parameters; throws InvalidInputError naming the bad one.
/// The design of params on the layout of `previous`, a design of the same
/// input whose working mesh and feature lines params keeps (the designer's
/// anchor edits: pinned, removed or moved anchors, the cable tension): its
/// paths go in as they were, and only the anchors, the developability and the
/// finalization are solved again, warm-started from previous (no refinement,
/// no simplification). When that layout does not hold any more (a removed
/// anchor it needed), the full design(). layout_note says which ran.
DesignResult design_on_layout(const TriMesh& input, const DesignParams& params, const DesignResult& previous,
                              const ProgressFn& progress = {});

/// The membrane of design `d` held by other selected anchors, at once: the
/// editor's preview of an anchor edit (issue 23), before design_on_layout
/// chooses the anchors again and develops the patterns. It is the
/// equilibrium (membrane_model.hpp) of d's working mesh with the boundary of
/// params (edge and seam cables, rigid edges), d's held anchors (ground,
/// rigid-edge vertices) and `selected` (working-mesh vertices, with their
/// mirror images under d's symmetry): those that are d's anchors stay where
/// d's equilibrium holds them, the others take their least-squares
/// positions. Added to it is how far d's developability loop moved each
/// vertex off its equilibrium (d.membrane - d.equilibrium), so that with
/// d's own anchors it gives d.membrane back, and what an edit does not reach
/// looks as it did. No anchor selection, no developing. Throws InvalidInputError when d has no prepared surface, a
/// vertex is out of range, or a part of the membrane touches no anchor.
struct AnchoredMembrane {
  Eigen::MatrixX3d positions;   ///< #V by 3, input units
  std::vector<Anchor> anchors;  ///< d's held anchors, then the selected ones by vertex (new ones Free, or Mast on a mast candidate)
  double max_deviation = 0;     ///< max |v - t| over the vertices / the input's bbox diagonal
  double time_s = 0;
};
AnchoredMembrane anchored_membrane(const DesignResult& d, const DesignParams& params, const std::vector<int>& selected);

void validate(const DesignParams& params);

}  // namespace velum
