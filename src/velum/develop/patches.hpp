#pragma once
// Patch submeshes of a patch layout: each patch's faces with their own local
// vertex numbering (seam vertices are duplicated, one copy per patch), and the
// local <-> global maps (DESIGN.md "Flattening").
#include <vector>

#include <Eigen/Core>

namespace velum {

struct PatchSubmesh {
  int id = -1;                 ///< patch id (the value in face_patch)
  std::vector<int> vertices;   ///< #v local -> global vertex id, sorted ascending
  std::vector<int> faces;      ///< #f local -> global face id, ascending
  Eigen::MatrixX3i F;          ///< #f by 3 faces in local vertex ids (same orientation)

  /// Local id of global vertex g in this patch, or -1 (binary search).
  int local_vertex(int g) const;
  /// #v by 3 positions of this patch's vertices taken from the global V.
  Eigen::MatrixX3d positions(const Eigen::MatrixX3d& V) const;
};

/// Splits the mesh (F is #F by 3 over num_vertices vertices) into one submesh
/// per distinct patch id of face_patch (#F, ids >= 0), ordered by id. Throws
/// InvalidInputError for a size mismatch, a negative id or an index out of range.
std::vector<PatchSubmesh> extract_patches(const Eigen::MatrixX3i& F, int num_vertices, const Eigen::VectorXi& face_patch);

}  // namespace velum
