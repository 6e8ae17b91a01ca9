#pragma once
// Hand-made layouts for the membrane tests (the layout stage is tested on its own).
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "velum/core/topology.hpp"
#include "velum/layout/layout.hpp"

namespace velum::testing {

/// Layout from a per-face patch rule: seams where adjacent faces differ;
/// corners where three or more side edges meet, where a seam ends, and where
/// the boundary turns by more than 30 degrees.
inline Layout layout_from_rule(const TriMesh& m, const Topology& t, const std::function<int(const Vec3&)>& patch_of) {
  Layout L;
  L.face_patch.resize(m.num_faces());
  int np = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3.0;
    L.face_patch[f] = patch_of(c);
    np = std::max(np, L.face_patch[f] + 1);
  }
  L.seam_edge.assign(t.num_edges(), 0);
  std::vector<int> side_deg(m.num_vertices(), 0);
  for (int e = 0; e < t.num_edges(); ++e) {
    const int f0 = t.edge_faces(e, 0), f1 = t.edge_faces(e, 1);
    L.seam_edge[e] = f0 >= 0 && f1 >= 0 && L.face_patch[f0] != L.face_patch[f1];
    if (L.seam_edge[e] || t.is_boundary_edge(e)) {
      ++side_deg[t.edges(e, 0)];
      ++side_deg[t.edges(e, 1)];
    }
  }
  L.corner_vertex.assign(m.num_vertices(), 0);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (side_deg[v] >= 3 || side_deg[v] == 1) L.corner_vertex[v] = 1;
  for (const auto& loop : t.boundary_loops) {
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) {
      const Vec3 a = m.vertex(loop[(i + n - 1) % n]), b = m.vertex(loop[i]), c = m.vertex(loop[(i + 1) % n]);
      const double cosang = (b - a).normalized().dot((c - b).normalized());
      if (std::acos(std::clamp(cosang, -1.0, 1.0)) > 30.0 * std::numbers::pi / 180.0) L.corner_vertex[loop[i]] = 1;
    }
  }
  L.patches.resize(np);
  for (int p = 0; p < np; ++p) L.patches[p].id = p;
  for (int f = 0; f < m.num_faces(); ++f) L.patches[L.face_patch[f]].faces.push_back(f);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (L.corner_vertex[v])
      for (int f : t.vertex_faces(v)) {
        auto& cs = L.patches[L.face_patch[f]].corners;
        if (std::find(cs.begin(), cs.end(), v) == cs.end()) cs.push_back(v);
      }
  L.valid = true;
  return L;
}

/// Quadrants of the xy plane around the bbox centre (4 patches).
inline Layout quadrant_layout(const TriMesh& m, const Topology& t) {
  const Vec3 c = 0.5 * (m.V.colwise().minCoeff() + m.V.colwise().maxCoeff()).transpose();
  return layout_from_rule(m, t, [c](const Vec3& p) { return (p.x() > c.x() ? 1 : 0) + (p.y() > c.y() ? 2 : 0); });
}

/// One patch: only the mesh boundary.
inline Layout single_patch_layout(const TriMesh& m, const Topology& t) {
  return layout_from_rule(m, t, [](const Vec3&) { return 0; });
}

}  // namespace velum::testing
