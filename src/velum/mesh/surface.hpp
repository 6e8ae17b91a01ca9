#pragma once
// The validated, cleaned input surface: triangulated, welded, manifold and
// consistently oriented, with warnings for everything that was repaired.
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/mesh/io.hpp"

namespace velum {

struct CleanOptions {
  /// Vertices closer than this (relative to the bbox diagonal) are merged.
  double weld_tolerance = 1e-7;
  /// Keep only the largest connected component (by face count).
  bool largest_component = false;
  /// Triangles with an area below this (relative to the squared bbox
  /// diagonal) are removed as degenerate (zero or near-zero area).
  double degenerate_area = 1e-12;
};

struct CleanReport {
  int input_vertices = 0;
  int input_faces = 0;               ///< polygons as read
  int merged_vertices = 0;           ///< removed by welding
  int unreferenced_vertices = 0;     ///< dropped
  int degenerate_faces = 0;          ///< removed (repeated vertex or zero area)
  int duplicate_faces = 0;           ///< removed
  int flipped_faces = 0;             ///< re-oriented for consistency
  int components = 0;                ///< after cleaning (before largest_component)
  std::vector<std::string> warnings; ///< one sentence per repair
};

/// A mesh ready for the pipeline.
struct Surface {
  TriMesh mesh;
  Topology topology;
  CleanReport report;
  std::string source;  ///< file name or "example:NAME", used in messages
};

/// Triangulates (fan, or ear clipping for non-convex polygons), welds,
/// drops unreferenced vertices and degenerate faces, fixes orientation and
/// checks the result. Throws InvalidInputError / TopologyError naming `source`
/// and the element for: empty meshes, NaN/inf, indices out of range,
/// non-manifold edges or vertices (count and the first few), non-orientable
/// surfaces, and meshes with nothing left after cleaning.
Surface make_surface(const PolygonMesh& raw, const std::string& source, const CleanOptions& options = {});

/// Wraps an already clean triangle mesh (e.g. a built-in example); runs the same checks.
Surface make_surface(const TriMesh& mesh, const std::string& source, const CleanOptions& options = {});

/// read_mesh + make_surface.
Surface load_surface(const std::string& path, const CleanOptions& options = {});

/// Summary figures of a cleaned surface (what `velum info` prints).
struct SurfaceStats {
  int vertices = 0, faces = 0, edges = 0;
  int boundary_loops = 0, components = 0;
  int euler_characteristic = 0;
  /// Genus of a single connected component (from chi = 2 - 2g - loops); -1 when
  /// there are several components.
  int genus = -1;
  bool closed = false;               ///< no boundary loop
  Vec3 bbox_min = Vec3::Zero(), bbox_max = Vec3::Zero();
  double bbox_diagonal = 0;
  double edge_min = 0, edge_mean = 0, edge_max = 0;
  double min_angle_deg = 0;          ///< smallest interior angle over all triangles
  int small_angle_faces = 0;         ///< triangles with an angle below small_angle_deg
  double small_angle_deg = 5.0;
};

/// Computes the figures above; `small_angle_deg` is the sliver threshold.
SurfaceStats surface_stats(const Surface& s, double small_angle_deg = 5.0);

}  // namespace velum
