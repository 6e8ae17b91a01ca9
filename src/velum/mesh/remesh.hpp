#pragma once
// Isotropic remeshing (CGAL Polygon_mesh_processing, behind this header) and
// the choice of the working mesh the design runs on (DESIGN.md "Surface" and
// "Working resolution"). Lengths here are absolute (input units) unless the
// field says "relative"; the CLI's --remesh L is relative to the bbox diagonal.
#include <string>

#include "velum/core/mesh.hpp"
#include "velum/mesh/distance.hpp"

namespace velum {

struct RemeshOptions {
  /// Target edge length, absolute (> 0).
  double target_edge_length = 0;
  /// Rounds of split / collapse / flip / relax / project.
  int iterations = 5;
  /// Tangential relaxation steps per round.
  int relaxation_steps = 3;
  /// Boundary handling. false (default): boundary edges are split and
  /// collapsed like the others and boundary vertices slide along the input
  /// boundary polyline, so the loops keep their count and their shape (up to
  /// the chords of the new vertices) and short border edges cannot leave
  /// slivers behind. true: the input boundary vertices are kept exactly; long
  /// boundary edges are only split, never collapsed.
  bool keep_boundary_vertices = false;
  /// Boundary vertices where the boundary polyline turns by more than this
  /// many degrees are pinned (corners of a footprint stay where they are).
  double boundary_corner_angle_deg = 30.0;
};

struct RemeshResult {
  TriMesh mesh;  ///< the remeshed surface (no isolated vertices)
  int vertices_before = 0, vertices_after = 0;
  int faces_before = 0, faces_after = 0;
  double min_angle_before_deg = 0, min_angle_after_deg = 0;
  /// Fraction of faces with a corner below 5 degrees, before and after.
  double sliver_fraction_before = 0, sliver_fraction_after = 0;
  double mean_edge_length_after = 0;
};

/// Remeshes m towards edges of options.target_edge_length, vertices projected
/// back onto the input surface, topology (boundary loops, Euler
/// characteristic) preserved. m must be an oriented manifold (a cleaned
/// Surface's mesh). Throws InvalidInputError for a non-positive target length
/// or one that would produce more than 20 million faces, TopologyError when
/// the mesh is not an oriented manifold.
RemeshResult remesh_isotropic(const TriMesh& m, const RemeshOptions& options);

/// Fraction of faces with a corner angle below `angle_deg`.
double sliver_fraction(const TriMesh& m, double angle_deg = 5.0);

enum class WorkingMeshMode {
  automatic,  ///< remesh when too fine or badly shaped (below)
  force,      ///< always remesh
  skip,       ///< never remesh (the working mesh is the input)
};

struct WorkingMeshOptions {
  WorkingMeshMode mode = WorkingMeshMode::automatic;
  /// automatic: remesh when the input has more vertices than this ...
  int max_vertices = 20000;
  /// ... or when more than `max_sliver_fraction` of its faces have a corner
  /// below `sliver_angle_deg`.
  double sliver_angle_deg = 5.0;
  double max_sliver_fraction = 0.002;
  /// Target edge length relative to the bbox diagonal; 0 = automatic: the
  /// median input edge length, made longer when needed so the result has
  /// about target_vertices vertices at most.
  double edge_length_rel = 0;
  /// Vertex count aimed at when the input is too fine (automatic length).
  int target_vertices = 10000;
  int iterations = 5;
  /// Sampling of the distance between the working mesh and the input.
  DistanceOptions distance{};
  bool operator==(const WorkingMeshOptions&) const = default;
};

struct WorkingMeshResult {
  TriMesh mesh;              ///< the mesh the design runs on
  bool remeshed = false;
  std::string reason;        ///< why it was (or was not) remeshed, one sentence
  double target_edge_length = 0;  ///< absolute, 0 when not remeshed
  RemeshResult remesh;       ///< statistics (before = after when not remeshed)
  /// Distance between the working mesh (A) and the input (B), absolute units;
  /// zero when not remeshed.
  HausdorffResult distance_to_input;
};

/// Chooses the working mesh (DESIGN.md "Working resolution"). Throws like
/// remesh_isotropic; InvalidInputError for bad options.
WorkingMeshResult working_mesh(const TriMesh& input, const WorkingMeshOptions& options = {});

}  // namespace velum
