#pragma once
// Reflective symmetry of a surface (paper Fig. 12): detection of up to two
// orthogonal mirror planes, and an exactly symmetric copy of the mesh with the
// vertex and face maps of the group (core/symmetry.hpp) the stages read.
//
// Detection measures a candidate plane by the sampled distance between the
// mesh and its mirror image (reflected vertices, reversed faces), relative to
// the bbox diagonal. By the isometry the two one-sided distances are the same,
// so one side is sampled (DistanceOptions lattice, deterministic).
//
// make_symmetric keeps the input connectivity when it already is symmetric
// (every vertex has a mirror vertex, faces map to faces) and only moves the
// positions; otherwise it rebuilds the mesh: clips it to the fundamental
// domain (the side signed_distance >= 0 of every plane) and mirrors the piece,
// welding along the planes.
#include <string>
#include <vector>

#include <Eigen/LU>  // SymmetryElement::reflection() uses determinant()

#include "velum/core/mesh.hpp"
#include "velum/core/symmetry.hpp"

namespace velum {

enum class SymmetryMode {
  Auto,    ///< try the coordinate and principal axes, keep what fits
  None,    ///< no symmetry
  X,       ///< the plane normal to x through the area-weighted centroid
  Y,       ///< the plane normal to y through the area-weighted centroid
  XY,      ///< both
  Planes,  ///< SymmetryOptions::planes as given
};

struct SymmetryOptions {
  SymmetryMode mode = SymmetryMode::Auto;
  /// SymmetryMode::Planes: 1 or 2 planes (two must be orthogonal), in the
  /// mesh's coordinates. Non-unit normals are normalized.
  std::vector<SymmetryPlane> planes;
  /// Auto: a plane is accepted when the distance between the mesh and its
  /// mirror image is at most tolerance x bbox diagonal (> 0).
  double tolerance = 0.005;
  /// Two planes count as orthogonal when |n1 . n2| is below this; the second
  /// is then made exactly orthogonal to the first.
  double orthogonality = 0.02;
  /// DistanceOptions::target_samples of the mirror distance (>= 1).
  int samples = 20000;
  /// Auto: refine each candidate plane by a few rounds of matching mirrored
  /// sample points to the surface and re-fitting the plane.
  bool refine = true;
  /// Auto: a plane is accepted only when the mirror image keeps the surface's
  /// orientation on at least this area fraction (a flat plate mirrored in its
  /// own plane is at distance 0 but turned upside down).
  double min_orientation_agreement = 0.5;
  /// Threads of the distance queries (0 = all hardware threads).
  int threads = 0;
  bool operator==(const SymmetryOptions&) const = default;
};

/// The --symmetry value of the command line (and of the Python module):
/// auto, none, x, y, xy, or planes "nx,ny,nz,d" (normal . p = d), two joined
/// by '/'. Throws InvalidInputError saying what is wrong.
SymmetryOptions parse_symmetry(const std::string& value);

/// One plane that was tried.
struct SymmetryCandidate {
  SymmetryPlane plane;
  /// Sampled distance between the mesh and its mirror image / bbox diagonal.
  /// Auto: when the mirrored face centroids alone are already farther than
  /// the tolerance, their maximum (a lower bound) is reported instead.
  double distance = 0;
  /// Area fraction where the mirror image has the orientation of the surface.
  double orientation_agreement = 1;
  /// The plane is one of SymmetryDetection::planes.
  bool accepted = false;
  /// "x", "y", "z", "principal 1" (largest variance) .. "principal 3", "user".
  std::string source;
};

struct SymmetryDetection {
  /// Accepted planes (0, 1 or 2; two are exactly orthogonal), best first
  /// (near-ties within 5% of the tolerance go to the coordinate axes; for XY
  /// and Planes: in the given order).
  std::vector<SymmetryPlane> planes;
  /// Per accepted plane: mirror distance / bbox diagonal.
  std::vector<double> distance;
  /// Every plane tried, for reports.
  std::vector<SymmetryCandidate> candidates;
  /// One sentence: what was found, or why nothing.
  std::string message;
};

/// Finds the mirror planes of `mesh` as described by options.mode. Throws
/// InvalidInputError for a mesh without faces or with non-finite coordinates,
/// tolerance <= 0, orthogonality outside (0, 1), samples < 1, Planes mode with
/// 0 or more than 2 planes, a zero or non-finite normal, or two planes that
/// are not orthogonal.
SymmetryDetection detect_symmetry(const TriMesh& mesh, const SymmetryOptions& options = {});

struct SymmetricMeshOptions {
  /// Rebuild: vertices closer to a plane than snap x mean edge length are
  /// moved onto it before clipping (no slivers along the planes), >= 0.
  double snap = 0.3;
  /// Keep: a vertex's mirror vertex must lie within match x mean edge length
  /// of its mirror image.
  double match = 0.05;
  /// DistanceOptions::target_samples of the distance to the input (rebuild).
  int samples = 20000;
  /// Threads of the distance queries (0 = all hardware threads).
  int threads = 0;
};

struct SymmetricMesh {
  /// Exactly symmetric: for every element g and vertex v,
  /// mesh.V[g.vertex[v]] == g.apply(mesh.V[v]) up to rounding (~1e-12).
  TriMesh mesh;
  /// The planes and the elements with the maps of `mesh`.
  SymmetryGroup group;
  /// false: the input connectivity was symmetric and is kept (positions
  /// symmetrized); true: rebuilt by clipping to the fundamental domain and mirroring.
  bool rebuilt = false;
  /// Kept: the largest vertex move / bbox diagonal. Rebuilt: the sampled
  /// two-sided distance to the input / bbox diagonal.
  double max_displacement = 0;
};

/// The symmetric mesh of an oriented manifold `mesh` (a Surface's mesh) for 0,
/// 1 or 2 orthogonal planes (0: the mesh unchanged, an empty group). Normals
/// are normalized; two planes need |n1 . n2| below SymmetryOptions'
/// default orthogonality and the second is made exactly orthogonal. Throws
/// InvalidInputError for bad planes or options (as detect_symmetry) and
/// TopologyError when the mesh is not an oriented manifold or no symmetric
/// manifold can be made (nothing on the positive side, a face lying in a
/// plane, a non-manifold seam).
SymmetricMesh make_symmetric(const TriMesh& mesh, const std::vector<SymmetryPlane>& planes,
                             const SymmetricMeshOptions& options = {});

/// Checks that `group` holds valid maps of `mesh`: each vertex and face map a
/// bijection and an involution, the corners of f mapped onto those of
/// face[f] (reversed for reflections), elements matching the planes. Returns
/// "" when valid, else a sentence naming the first problem.
std::string check_symmetry_maps(const TriMesh& mesh, const SymmetryGroup& group);

}  // namespace velum
