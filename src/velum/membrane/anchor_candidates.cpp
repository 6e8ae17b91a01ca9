// Anchor candidates along the patch sides and ground vertices (paper 4.1,
// last paragraph of "Optimization Loop").
#include "velum/membrane/anchor_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/membrane/membrane.hpp"

namespace velum {

std::vector<int> anchor_candidates(const TriMesh& mesh, const Topology& topo, const Layout& layout,
                                   const MembraneOptions& options) {
  const int nv = mesh.num_vertices(), ne = topo.num_edges();
  if (static_cast<int>(layout.seam_edge.size()) != ne)
    throw InvalidInputError("anchor_candidates: layout has " + std::to_string(layout.seam_edge.size()) +
                            " seam flags for " + std::to_string(ne) + " edges");
  if (!layout.corner_vertex.empty() && static_cast<int>(layout.corner_vertex.size()) != nv)
    throw InvalidInputError("anchor_candidates: layout has " + std::to_string(layout.corner_vertex.size()) +
                            " corner flags for " + std::to_string(nv) + " vertices");
  if (!(options.anchor_spacing > 0))
    throw InvalidInputError("anchor_candidates: anchor_spacing " + std::to_string(options.anchor_spacing) +
                            " must be positive");
  const double spacing = options.anchor_spacing * bbox_diagonal(mesh.V);

  // Side edges: seams and mesh boundary. Side endpoints: corners and vertices
  // where the side graph does not simply pass through (junctions, ends).
  std::vector<char> side(ne, 0);
  std::vector<int> side_degree(nv, 0);
  for (int e = 0; e < ne; ++e) {
    side[e] = layout.seam_edge[e] || topo.is_boundary_edge(e);
    if (side[e]) {
      ++side_degree[topo.edges(e, 0)];
      ++side_degree[topo.edges(e, 1)];
    }
  }
  std::vector<char> corner(nv, 0);
  for (int v = 0; v < nv && !layout.corner_vertex.empty(); ++v) corner[v] = layout.corner_vertex[v];
  for (const Patch& p : layout.patches)
    for (int c : p.corners)
      if (c >= 0 && c < nv) corner[c] = 1;
  std::vector<char> endpoint(nv, 0);
  for (int v = 0; v < nv; ++v) endpoint[v] = side_degree[v] > 0 && (corner[v] || side_degree[v] != 2);

  std::vector<char> pick(nv, 0);
  for (int v = 0; v < nv; ++v) pick[v] = endpoint[v];
  std::vector<char> used(ne, 0);

  // Walks the chain that leaves v0 along e0; picks points evenly spaced in arc length.
  auto walk = [&](int v0, int e0) {
    std::vector<int> chain{v0};
    std::vector<double> arc{0.0};
    int v = v0, e = e0;
    while (true) {
      used[e] = 1;
      const int u = topo.other(e, v);
      arc.push_back(arc.back() + (mesh.vertex(u) - mesh.vertex(v)).norm());
      chain.push_back(u);
      if (endpoint[u] || u == v0) break;
      int next = -1;
      for (int f : topo.vertex_edges(u))
        if (side[f] && !used[f]) {
          next = f;
          break;
        }
      if (next < 0) break;
      v = u;
      e = next;
    }
    const double length = arc.back();
    const int pieces = std::max(1, static_cast<int>(std::lround(length / spacing * (1 - 1e-9))));
    size_t k = 0;
    for (int i = 1; i < pieces; ++i) {
      const double s = length * i / pieces;
      while (k + 1 < arc.size() && arc[k + 1] <= s) ++k;
      // Ties (s halfway between two vertices) go to the earlier one, whatever the round-off.
      const size_t best = (k + 1 < arc.size() && arc[k + 1] - s < s - arc[k] - 1e-9 * length) ? k + 1 : k;
      pick[chain[best]] = 1;
    }
  };

  for (int v = 0; v < nv; ++v) {
    if (!endpoint[v]) continue;
    for (int e : topo.vertex_edges(v))
      if (side[e] && !used[e]) walk(v, e);
  }
  // Closed chains without an endpoint (a boundary circle, a seam loop): start
  // at the smallest vertex id of the loop, which is also a candidate.
  for (int v = 0; v < nv; ++v) {
    if (side_degree[v] == 0) continue;
    for (int e : topo.vertex_edges(v))
      if (side[e] && !used[e]) {
        pick[v] = 1;
        endpoint[v] = 1;  // the walk stops when it comes back here
        walk(v, e);
        endpoint[v] = 0;
      }
  }

  std::vector<int> out;
  for (int v = 0; v < nv; ++v)
    if (pick[v]) out.push_back(v);
  return out;
}

const char* anchor_kind_name(AnchorKind k) {
  switch (k) {
    case AnchorKind::Fixed: return "ground";
    case AnchorKind::Edge: return "edge";
    case AnchorKind::Mast: return "mast";
    case AnchorKind::Free: break;
  }
  return "free";
}

std::vector<int> mast_candidates(const TriMesh& mesh, const Topology& topo, double radius, double prominence,
                                 int max_count) {
  if (!(radius > 0) || !(prominence >= 0))
    throw InvalidInputError("mast_candidates: radius " + std::to_string(radius) + " must be > 0 and prominence " +
                            std::to_string(prominence) + " >= 0");
  const int nv = mesh.num_vertices();
  const double diag = bbox_diagonal(mesh.V), r = radius * diag, r2 = r * r;
  std::vector<int> boundary;
  for (int v = 0; v < nv; ++v)
    if (topo.boundary_vertex[v] && !topo.neighbors(v).empty()) boundary.push_back(v);
  std::vector<int> peaks;  // discrete local maxima first: few vertices to check against all
  for (int v = 0; v < nv; ++v) {
    if (topo.boundary_vertex[v] || topo.neighbors(v).empty()) continue;
    bool top = true;
    for (int u : topo.neighbors(v)) top &= mesh.V(v, 2) >= mesh.V(u, 2);
    if (top) peaks.push_back(v);
  }
  std::sort(peaks.begin(), peaks.end(), [&](int a, int b) {
    return mesh.V(a, 2) != mesh.V(b, 2) ? mesh.V(a, 2) > mesh.V(b, 2) : a < b;
  });
  std::vector<int> out;
  for (int v : peaks) {
    if (max_count >= 0 && static_cast<int>(out.size()) >= max_count) break;
    const Eigen::RowVector3d p = mesh.V.row(v);
    bool ok = true;
    for (int b : boundary) ok &= (mesh.V.row(b) - p).squaredNorm() >= 0.25 * r2;
    for (int w : out) ok &= (mesh.V.row(w) - p).squaredNorm() > r2;  // one mast per plateau
    double sum = 0;
    int n = 0;
    for (int u = 0; u < nv && ok; ++u) {
      const double d2 = (mesh.V.row(u) - p).squaredNorm();
      if (d2 > r2) continue;
      if (mesh.V(u, 2) > p.z()) ok = false;
      if (d2 > 0.25 * r2) sum += mesh.V(u, 2), ++n;
    }
    if (!ok || n == 0 || p.z() - sum / n < prominence * diag) continue;
    out.push_back(v);
  }
  return out;
}

std::vector<int> ground_vertices(const TriMesh& mesh, const Topology& topo, const MembraneOptions& options) {
  std::vector<int> out;
  if (options.ground == GroundMode::None) return out;
  if (!(options.ground_tolerance >= 0))
    throw InvalidInputError("ground_vertices: ground_tolerance " + std::to_string(options.ground_tolerance) +
                            " must be non-negative");
  const int nv = mesh.num_vertices();
  const double tol = options.ground_tolerance * bbox_diagonal(mesh.V);
  double z0 = options.ground_height;
  if (options.ground == GroundMode::Auto) {
    z0 = std::numeric_limits<double>::infinity();
    for (int v = 0; v < nv; ++v)
      if (topo.boundary_vertex[v] && !topo.neighbors(v).empty()) z0 = std::min(z0, mesh.V(v, 2));
  }
  for (int v = 0; v < nv; ++v)
    if (topo.boundary_vertex[v] && !topo.neighbors(v).empty() && std::abs(mesh.V(v, 2) - z0) <= tol) out.push_back(v);
  return out;
}

}  // namespace velum
