#include "velum/develop/patches.hpp"

#include <algorithm>
#include <string>

#include "velum/core/errors.hpp"

namespace velum {

int PatchSubmesh::local_vertex(int g) const {
  auto it = std::lower_bound(vertices.begin(), vertices.end(), g);
  if (it == vertices.end() || *it != g) return -1;
  return static_cast<int>(it - vertices.begin());
}

Eigen::MatrixX3d PatchSubmesh::positions(const Eigen::MatrixX3d& V) const {
  Eigen::MatrixX3d P(static_cast<int>(vertices.size()), 3);
  for (size_t i = 0; i < vertices.size(); ++i) P.row(i) = V.row(vertices[i]);
  return P;
}

std::vector<PatchSubmesh> extract_patches(const Eigen::MatrixX3i& F, int num_vertices, const Eigen::VectorXi& face_patch) {
  const int nf = static_cast<int>(F.rows());
  if (face_patch.size() != nf)
    throw InvalidInputError("extract_patches: face_patch has " + std::to_string(face_patch.size()) +
                            " entries for " + std::to_string(nf) + " faces");
  std::vector<int> ids;
  ids.reserve(nf);
  for (int f = 0; f < nf; ++f) {
    if (face_patch(f) < 0)
      throw InvalidInputError("extract_patches: face " + std::to_string(f) + " has negative patch id " +
                              std::to_string(face_patch(f)));
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= num_vertices)
        throw InvalidInputError("extract_patches: face " + std::to_string(f) + " has a vertex index out of range");
    ids.push_back(face_patch(f));
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());

  std::vector<PatchSubmesh> patches(ids.size());
  for (size_t p = 0; p < ids.size(); ++p) patches[p].id = ids[p];
  auto slot = [&](int id) { return static_cast<size_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin()); };
  for (int f = 0; f < nf; ++f) patches[slot(face_patch(f))].faces.push_back(f);

  std::vector<int> local(num_vertices, -1);  // scratch, reset after each patch
  for (auto& P : patches) {
    for (int f : P.faces)
      for (int k = 0; k < 3; ++k) P.vertices.push_back(F(f, k));
    std::sort(P.vertices.begin(), P.vertices.end());
    P.vertices.erase(std::unique(P.vertices.begin(), P.vertices.end()), P.vertices.end());
    for (size_t i = 0; i < P.vertices.size(); ++i) local[P.vertices[i]] = static_cast<int>(i);
    P.F.resize(static_cast<int>(P.faces.size()), 3);
    for (size_t i = 0; i < P.faces.size(); ++i)
      for (int k = 0; k < 3; ++k) P.F(i, k) = local[F(P.faces[i], k)];
    for (int g : P.vertices) local[g] = -1;
  }
  return patches;
}

}  // namespace velum
