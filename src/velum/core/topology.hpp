#pragma once
// Connectivity of an edge-manifold triangle mesh: edges, edge->faces, one-rings,
// boundary loops, components, Euler characteristic.
#include <span>
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

struct Topology {
  int num_vertices = 0;
  int num_faces = 0;
  /// #E by 2, edges(e,0) < edges(e,1). Edges are sorted lexicographically.
  Eigen::MatrixX2i edges;
  /// #E by 2: the face with edge e oriented edges(e,0)->edges(e,1) in column 0,
  /// the other in column 1; -1 where there is none (boundary edge).
  Eigen::MatrixX2i edge_faces;
  /// #F by 3: face_edges(f,k) is the edge from F(f,k) to F(f,(k+1)%3).
  Eigen::MatrixX3i face_edges;
  /// CSR one-rings: neighbours of v are vv[vv_offsets[v] .. vv_offsets[v+1]),
  /// sorted by index; ve holds the matching edge ids.
  std::vector<int> vv_offsets, vv, ve;
  /// CSR incident faces of each vertex.
  std::vector<int> vf_offsets, vf;
  /// 1 for vertices on a boundary edge (or isolated), else 0.
  std::vector<char> boundary_vertex;
  /// Ordered boundary loops (vertex ids, following the boundary edges' face orientation).
  std::vector<std::vector<int>> boundary_loops;
  /// Face -> connected component id (components through shared edges), and their count.
  std::vector<int> face_component;
  int num_components = 0;

  int num_edges() const { return static_cast<int>(edges.rows()); }
  std::span<const int> neighbors(int v) const {
    return {vv.data() + vv_offsets[v], vv.data() + vv_offsets[v + 1]};
  }
  std::span<const int> vertex_edges(int v) const {
    return {ve.data() + vv_offsets[v], ve.data() + vv_offsets[v + 1]};
  }
  std::span<const int> vertex_faces(int v) const {
    return {vf.data() + vf_offsets[v], vf.data() + vf_offsets[v + 1]};
  }
  bool is_boundary_edge(int e) const { return edge_faces(e, 1) < 0; }
  /// Edge id of the edge {a,b}, or -1.
  int find_edge(int a, int b) const;
  /// The other endpoint of edge e seen from v.
  int other(int e, int v) const { return edges(e, 0) == v ? edges(e, 1) : edges(e, 0); }
  /// V - E + F over the vertices referenced by faces.
  int euler_characteristic() const;
};

/// Builds the connectivity of m. Throws TopologyError (naming the edge) when an
/// edge has more than two faces or two faces use it in the same direction
/// (inconsistent orientation); vertices must be in range.
Topology build_topology(const TriMesh& m);

}  // namespace velum
