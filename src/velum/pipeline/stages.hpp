#pragma once
// The first stages of the pipeline, shared by `velum design` and the
// per-stage commands (`velum membrane`, `velum flatten`): normalization,
// working mesh, cross field, candidate paths, and a fixed number of greedy
// path insertions.
#include <functional>
#include <memory>

#include "velum/field/cross_field.hpp"
#include "velum/layout/path_system.hpp"
#include "velum/mesh/feature_lines.hpp"
#include "velum/mesh/remesh.hpp"
#include "velum/mesh/symmetry.hpp"
#include "velum/pipeline/design.hpp"

namespace velum {

/// The input scaled to diagonal 1 and its working mesh with the cross field.
struct PreparedSurface {
  TriMesh input_n;               ///< input, bbox centre at the origin, diagonal 1
  TriMesh work;                  ///< working mesh (normalized units)
  Topology topo;                 ///< of work
  CrossField field;
  Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();  ///< input bbox centre
  double diag = 1;               ///< input bbox diagonal
  bool remeshed = false;
  std::string working_reason;
  double working_distance = 0;   ///< Hausdorff(work, input_n), normalized units
  int ears_flipped = 0;          ///< flip_ears on the working mesh
  /// Mirror symmetry (params.symmetry): the planes found on the input, and
  /// the group of the working mesh, which is then exactly symmetric (null
  /// when no plane was accepted or the symmetric mesh could not be made).
  SymmetryDetection symmetry_detection;
  std::shared_ptr<const SymmetryGroup> symmetry;
  /// The symmetry as detected and its message, before an added seam that is
  /// not symmetric could drop it (with_seams starts from them).
  std::shared_ptr<const SymmetryGroup> detected_symmetry;
  std::string detected_symmetry_message;
  bool symmetry_rebuilt = false;     ///< the working mesh was rebuilt by mirroring (not only moved)
  double symmetry_change = 0;        ///< how much making it symmetric changed the working mesh (normalized)
  std::string symmetry_message;      ///< detection, and why the symmetry is not used when it is not
  double time_working_s = 0, time_field_s = 0;
  /// The input's boundary loops with their supports (params.boundary), and
  /// those supports carried to the loops of work (prep.topo).
  std::vector<BoundaryLoop> input_loops;
  std::vector<LoopSupport> loops;
  /// Mast candidates on work (params.masts: the peaks of the working mesh).
  std::vector<int> masts;
  /// The crease lines of work that become seams with a ridge or valley
  /// cable (params.crease_angle_deg): open, simple, both ends on the boundary.
  std::vector<FeatureLine> creases;
  /// The seams the designer added (params.added_seams), with their mirror
  /// images: open, simple, both ends on the boundary, sharing no edge.
  std::vector<FeatureLine> added_seams;

  /// The parameters it was prepared with (same_prepared_surface).
  DesignParams params;

  /// Normalized positions back to input units.
  Eigen::MatrixX3d to_input(const Eigen::MatrixX3d& Vn) const { return (Vn * diag).rowwise() + centre; }
  /// A point in input units, normalized.
  Eigen::RowVector3d to_normalized(const Vec3& p) const { return (p.transpose() - centre) / diag; }
  /// A height in input units (z) to normalized units.
  double height_to_normalized(double z) const { return (z - centre.z()) / diag; }
};

/// Ears: triangles whose boundary vertex belongs to no other face. Any
/// membrane model puts such a vertex, unless it is an anchor, on the chord
/// of its two neighbours (its only edges are the two boundary edges), so the
/// triangle collapses and the patch cannot be flattened. Flips the interior
/// edge of each ear (tip v, edge a-b, face b-a-c beyond it -> v-a-c, v-c-b)
/// when a and b keep two faces, v-c is not an edge yet and both new
/// triangles face the same way as the old pair. The vertex positions do not
/// change. Returns the number of flips.
int flip_ears(TriMesh& mesh);

/// Boundary vertices that belong to one face only (ear tips), sorted.
std::vector<int> ear_tips(const TriMesh& mesh, const Topology& topo);

/// The anchor problem of a layout with the usual candidates (anchor_candidates)
/// plus options.required_anchors, so that those can always be anchors, and
/// those of extra_candidates (e.g. the anchors of a kept layout) that stand on
/// a side of this layout (side_vertices: an old seam's anchor inside a merged
/// patch would fold the membrane there), less options.excluded_anchors.
MembraneSolver layout_membrane_solver(const TriMesh& target, const Topology& topo, const Layout& layout,
                                      const MembraneOptions& options, const std::vector<int>& extra_candidates = {});

/// Normalizes, picks the working mesh (params.working), makes it exactly
/// mirror-symmetric when params.symmetry finds planes, and computes the cross
/// field (params.field_alignment; symmetrized). Throws InvalidInputError for
/// an empty or degenerate input or bad symmetry options.
PreparedSurface prepare_surface(const TriMesh& input, const DesignParams& params, const ProgressFn& progress = {});

/// True when prepare_surface gives the same surface for a and b (of one
/// input): the parameters it reads are equal. The anchor edits (pinned and
/// removed anchors, cable tension), delta and the search's parameters do not
/// change it.
bool same_prepared_surface(const DesignParams& a, const DesignParams& b);

/// True when a and b prepare the same surface but for the designer's seams
/// (DesignParams::added_seams): with_seams makes one from the other.
bool same_surface_but_seams(const DesignParams& a, const DesignParams& b);
/// The surface s with the creases and added seams of params instead of its
/// own (prepare_surface's last step, without the working mesh and the field).
/// Throws InvalidInputError when params prepare another surface
/// (!same_surface_but_seams) or an added seam cannot be one.
PreparedSurface with_seams(const PreparedSurface& s, const DesignParams& params);

/// The creases closed under a mirror group (of the mesh topo belongs to):
/// each kept with its distinct images; a crease whose images are not all
/// chains of edges, or would share an edge with another kept line, is
/// dropped with them.
std::vector<FeatureLine> symmetric_creases(const std::vector<FeatureLine>& creases, const SymmetryGroup& group,
                                           const Topology& topo);

/// The working-mesh vertices no path may pass through: the nearest to each
/// of params.removed_seams and its neighbours, with their mirror images; sorted.
std::vector<int> removed_seam_vertices(const PreparedSurface& s, const DesignParams& params);

/// Candidate paths on the prepared surface (params.num_seeds, params.seed),
/// with its creases inserted first (PathSystem::insert_features), none
/// through removed_seam_vertices.
std::unique_ptr<PathSystem> make_path_system(const PreparedSurface& s, const DesignParams& params);

/// The one topology repair: inserts paths through the patches that are not
/// disks (through any patch when no candidate crosses them) until the layout
/// is topologically valid, max_paths is reached, no candidate is left or
/// stop() says so (checked before each insertion). on_insert(inserted) is
/// called after each attempt. Returns the paths inserted, mirror images
/// included.
int repair_topology(PathSystem& ps, int max_paths, const std::function<void(bool)>& on_insert = {},
                    const std::function<bool()>& stop = {});

/// One insertion through the patches of mask (through any patch when no
/// candidate crosses them; an empty mask allows all) unless max_paths is
/// reached. Returns the paths inserted, mirror images included (0: none).
int insert_through(PathSystem& ps, const std::vector<char>& mask, int max_paths);

/// repair_topology, then `extra` more insertions (all patches allowed).
/// Returns the paths inserted; stops early when no candidate is left or
/// params.max_paths is reached.
int insert_paths(PathSystem& ps, int extra, const DesignParams& params);

/// How a design's working mesh is held besides the selected anchors, in
/// normalized units (diagonal 1): what membrane_options needs of the
/// prepared surface.
struct BoundaryConditions {
  double ground_height_n = 0;      ///< params.ground_height, normalized (GroundMode::Height)
  double cable_ratio_n = 0;        ///< cable tension / prestress (design_cable_ratio)
  std::vector<LoopSupport> loops;  ///< per loop of the working mesh (PreparedSurface::loops)
  std::vector<int> masts;          ///< mast candidates (PreparedSurface::masts)
  /// Ridge and valley cables along the creases, tensions fitted
  /// (fit_seam_cable_tension) to the working mesh; those that would need
  /// no tension are left out.
  std::vector<SeamCable> seam_cables;
  /// Where the seam cables end (on the boundary), sorted.
  std::vector<int> cable_ends;
  /// Always anchors, sorted: the cable ends, the tips of the ear triangles
  /// flip_ears could not remove (an unanchored tip collapses onto its chord
  /// and its patch cannot be flattened) and the pinned anchors.
  std::vector<int> required_anchors;
  /// Never anchors, sorted: the removed anchors (DesignParams::removed_anchors).
  std::vector<int> excluded_anchors;
};
BoundaryConditions boundary_conditions(const PreparedSurface& s, const DesignParams& params);

/// Membrane options of a design at the given delta (fraction), with
/// bc.required_anchors.
MembraneOptions membrane_options(const DesignParams& params, double delta, const BoundaryConditions& bc,
                                 std::shared_ptr<const SymmetryGroup> symmetry = {});

/// The cable tension over prestress (a length, mesh units) whose circular
/// arcs match the mean geodesic curvature of the free boundary: 1 / kappa
/// with kappa = sum of the turning (face angles at the vertex minus pi) over
/// the boundary vertices that bend towards the surface, divided by their
/// length (corners turning more than corner_deg excluded). Only the loops
/// l with cable_loop[l] != 0 count (empty: all). Clamped to [min_ratio, max_ratio] x the
/// bbox diagonal; max_ratio (a nearly straight cable) when the boundary
/// does not bend inwards. 0 for a closed mesh or without a cable loop.
double fit_cable_ratio(const TriMesh& mesh, const Topology& topo, const std::vector<char>& cable_loop = {},
                       double corner_deg = 30.0, double min_ratio = 0.02, double max_ratio = 1.0);

/// The cable ratio a design uses on the prepared surface (normalized units):
/// params.cable_tension / params.prestress / diag, or the fit when 0; 0
/// when no loop of s has a cable.
double design_cable_ratio(const PreparedSurface& s, const DesignParams& params);
/// The developability loop keeps every free vertex within tether_share x
/// delta of its target (a hard tether), so the design's vertex bound holds
/// by construction.
inline constexpr double tether_share = 0.965;
/// Developability options of a design whose membrane approximates target
/// within delta (a fraction of target's bbox diagonal): the stretch limits,
/// the threads, and the tether to target.
DevelopOptions develop_options(const DesignParams& params, const TriMesh& target, double delta,
                               std::shared_ptr<const SymmetryGroup> symmetry = {});

/// The planes of a group in input units (normalized planes of `s` mapped back).
std::vector<SymmetryPlane> planes_to_input(const PreparedSurface& s, const std::vector<SymmetryPlane>& planes);
/// A group of the working mesh with its transforms in input units.
SymmetryGroup group_to_input(const PreparedSurface& s, const SymmetryGroup& group);

}  // namespace velum
