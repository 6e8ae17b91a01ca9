#pragma once
// A patch layout: the mesh cut along seam edges into patches (face
// components), with corners and the topological verdict of each patch
// (paper section 3.1; DESIGN.md "Layout"). Also the geodesic Voronoi
// partition used as the baseline of the paper's Figure 9.
#include <cstdint>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

struct Patch {
  int id = -1;
  std::vector<int> faces;     ///< face ids
  std::vector<int> corners;   ///< corner vertices on its boundary, in boundary order
  int euler_characteristic = 0;
  int boundary_loops = 0;
  bool disk = false;          ///< Euler characteristic 1 and one boundary loop
  bool self_glued = false;    ///< some seam edge has this patch on both sides
  bool valid() const { return disk && !self_glued; }
  /// Valence = number of corners on the boundary (3..6 expected).
  int valence() const { return static_cast<int>(corners.size()); }
};

struct Layout {
  Eigen::VectorXi face_patch;        ///< #F patch id per face
  std::vector<Patch> patches;
  std::vector<char> seam_edge;       ///< #E: 1 for cut edges (inserted paths); mesh boundary edges are not seams
  std::vector<char> corner_vertex;   ///< #V: 1 for layout corners
  double seam_length = 0;            ///< total length of seam edges, in mesh units
  bool valid = false;                ///< every patch valid
  int num_patches() const { return static_cast<int>(patches.size()); }
};

struct LayoutOptions {
  /// A boundary vertex whose boundary turns by more than this (degrees away
  /// from straight, measured as pi minus the sum of its face angles) is a corner.
  double corner_angle_deg = 30.0;
};

/// Cuts m along the seam edges and classifies the patches. seam_edge is #E
/// (boundary edges marked as seams are ignored).
///
/// Patches are the face components connected across interior non-seam edges,
/// numbered by their smallest face. Each patch is checked as a separate mesh:
/// a vertex is duplicated once per fan of its faces in the patch separated by
/// seams, so a patch touching itself along a seam is really cut open there.
/// Corners (corner_vertex): vertices with at least 3 seam/boundary edge ends
/// (seam crossings, seam ends on the boundary) and boundary vertices turning
/// by more than options.corner_angle_deg. Throws InvalidInputError when
/// seam_edge does not have #E entries.
Layout extract_layout(const TriMesh& m, const Topology& t, const std::vector<char>& seam_edge,
                      const LayoutOptions& options = {});

/// #V: 1 for the vertices on a side of the layout (a seam edge or a mesh
/// boundary edge), where anchors may stand.
std::vector<char> side_vertices(const Topology& t, const Layout& layout);

/// The seam edges chained into polylines (vertex ids), broken at vertices
/// where the number of seam edges is not 2 (crossings, ends); a closed chain
/// repeats its first vertex at the end. Deterministic order (by smallest edge).
std::vector<std::vector<int>> seam_polylines(const Topology& t, const std::vector<char>& seam_edge);

struct VoronoiOptions {
  /// Number of regions K (clamped to #F).
  int regions = 8;
  /// Seed of the farthest-point sampling (chooses the first sample).
  std::uint64_t seed = 1;
  LayoutOptions layout;
};

/// Baseline partition (paper Figure 9): K geodesic Voronoi regions of the faces
/// grown by Dijkstra on the dual graph (face centroids, distances between
/// adjacent centroids) from K farthest-point seed faces; region boundaries are
/// mesh edges. Every region is connected, so on a connected mesh the layout has
/// exactly min(K, #F) patches; a component the seeds miss becomes one more
/// patch. Throws InvalidInputError for K < 1.
Layout voronoi_layout(const TriMesh& m, const Topology& t, const VoronoiOptions& options = {});

}  // namespace velum
