#pragma once
// A patch layout: the mesh cut along seam edges into patches (face
// components), with corners and the topological verdict of each patch
// (paper section 3.1; DESIGN.md "Layout").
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
  /// from straight) is a corner.
  double corner_angle_deg = 30.0;
};

/// Cuts m along the seam edges and classifies the patches. seam_edge is #E.
Layout extract_layout(const TriMesh& m, const Topology& t, const std::vector<char>& seam_edge,
                      const LayoutOptions& options = {});

}  // namespace velum
