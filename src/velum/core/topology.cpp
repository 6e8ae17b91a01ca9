#include "velum/core/topology.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "velum/core/errors.hpp"

namespace velum {

int Topology::find_edge(int a, int b) const {
  auto nb = neighbors(a);
  auto it = std::lower_bound(nb.begin(), nb.end(), b);
  if (it == nb.end() || *it != b) return -1;
  return ve[vv_offsets[a] + static_cast<int>(it - nb.begin())];
}

int Topology::euler_characteristic() const {
  int used = 0;
  for (int v = 0; v < num_vertices; ++v) used += (vf_offsets[v + 1] > vf_offsets[v]) ? 1 : 0;
  return used - num_edges() + num_faces;
}

namespace {

// Union-find with path halving, for face components.
int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Topology build_topology(const TriMesh& m) {
  Topology t;
  const int nv = m.num_vertices();
  const int nf = m.num_faces();
  t.num_vertices = nv;
  t.num_faces = nf;

  // Half-edges (a, b, face, corner) sorted by the undirected key.
  struct Half {
    int lo, hi, face, corner;
    bool forward;  // a < b
  };
  std::vector<Half> halves;
  halves.reserve(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      if (a < 0 || b < 0 || a >= nv || b >= nv)
        throw InvalidInputError("build_topology: face " + std::to_string(f) + " has a vertex index out of range");
      if (a == b) throw InvalidInputError("build_topology: face " + std::to_string(f) + " repeats vertex " + std::to_string(a));
      halves.push_back({std::min(a, b), std::max(a, b), f, k, a < b});
    }
  }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.face < y.face;
  });

  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 2>> edge_faces;
  t.face_edges.resize(nf, 3);
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    const int e = static_cast<int>(edges.size());
    if (j - i > 2)
      throw TopologyError("build_topology: edge (" + std::to_string(halves[i].lo) + ", " + std::to_string(halves[i].hi) +
                          ") is shared by " + std::to_string(j - i) + " faces (non-manifold)");
    std::array<int, 2> ef{-1, -1};
    if (j - i == 2) {
      if (halves[i].forward == halves[i + 1].forward)
        throw TopologyError("build_topology: faces " + std::to_string(halves[i].face) + " and " +
                            std::to_string(halves[i + 1].face) + " use edge (" + std::to_string(halves[i].lo) + ", " +
                            std::to_string(halves[i].hi) + ") in the same direction (inconsistent orientation)");
      const Half& fw = halves[i].forward ? halves[i] : halves[i + 1];
      const Half& bw = halves[i].forward ? halves[i + 1] : halves[i];
      ef = {fw.face, bw.face};
    } else {
      // A lone boundary edge: column 0 is its face, whatever the direction.
      ef = {halves[i].face, -1};
    }
    for (size_t h = i; h < j; ++h) t.face_edges(halves[h].face, halves[h].corner) = e;
    edges.push_back({halves[i].lo, halves[i].hi});
    edge_faces.push_back(ef);
    i = j;
  }
  const int ne = static_cast<int>(edges.size());
  t.edges.resize(ne, 2);
  t.edge_faces.resize(ne, 2);
  for (int e = 0; e < ne; ++e) {
    t.edges(e, 0) = edges[e][0];
    t.edges(e, 1) = edges[e][1];
    t.edge_faces(e, 0) = edge_faces[e][0];
    t.edge_faces(e, 1) = edge_faces[e][1];
  }

  // One-rings (CSR), sorted by neighbour index because edges are sorted.
  std::vector<int> deg(nv + 1, 0);
  for (int e = 0; e < ne; ++e) {
    ++deg[edges[e][0]];
    ++deg[edges[e][1]];
  }
  t.vv_offsets.assign(nv + 1, 0);
  for (int v = 0; v < nv; ++v) t.vv_offsets[v + 1] = t.vv_offsets[v] + deg[v];
  t.vv.resize(t.vv_offsets[nv]);
  t.ve.resize(t.vv_offsets[nv]);
  std::vector<int> fill(t.vv_offsets.begin(), t.vv_offsets.end() - 1);
  for (int e = 0; e < ne; ++e) {
    const int a = edges[e][0], b = edges[e][1];
    t.vv[fill[a]] = b;
    t.ve[fill[a]++] = e;
    t.vv[fill[b]] = a;
    t.ve[fill[b]++] = e;
  }
  for (int v = 0; v < nv; ++v) {
    // Sort each ring by neighbour index so that find_edge can bisect.
    std::vector<std::pair<int, int>> ring;
    for (int i = t.vv_offsets[v]; i < t.vv_offsets[v + 1]; ++i) ring.emplace_back(t.vv[i], t.ve[i]);
    std::sort(ring.begin(), ring.end());
    for (int i = 0; i < static_cast<int>(ring.size()); ++i) {
      t.vv[t.vv_offsets[v] + i] = ring[i].first;
      t.ve[t.vv_offsets[v] + i] = ring[i].second;
    }
  }

  // Vertex -> faces.
  t.vf_offsets.assign(nv + 1, 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++t.vf_offsets[m.F(f, k) + 1];
  for (int v = 0; v < nv; ++v) t.vf_offsets[v + 1] += t.vf_offsets[v];
  t.vf.resize(t.vf_offsets[nv]);
  fill.assign(t.vf_offsets.begin(), t.vf_offsets.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) t.vf[fill[m.F(f, k)]++] = f;

  // Boundary vertices and loops. For a boundary edge, follow the direction in
  // which its face uses it: next boundary edge starts where this one ends.
  t.boundary_vertex.assign(nv, 0);
  std::vector<int> next(nv, -1);
  for (int e = 0; e < ne; ++e) {
    if (!t.is_boundary_edge(e)) continue;
    const int f = t.edge_faces(e, 0);
    int a = -1, b = -1;
    for (int k = 0; k < 3; ++k)
      if (t.face_edges(f, k) == e) {
        a = m.F(f, k);
        b = m.F(f, (k + 1) % 3);
      }
    t.boundary_vertex[a] = t.boundary_vertex[b] = 1;
    if (next[a] >= 0)
      throw TopologyError("build_topology: vertex " + std::to_string(a) +
                          " is where two boundary loops touch (non-manifold vertex)");
    next[a] = b;
  }
  for (int v = 0; v < nv; ++v)
    if (t.vf_offsets[v + 1] == t.vf_offsets[v]) t.boundary_vertex[v] = 1;
  std::vector<char> seen(nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (next[v] < 0 || seen[v]) continue;
    std::vector<int> loop;
    int u = v;
    while (u >= 0 && !seen[u]) {
      seen[u] = 1;
      loop.push_back(u);
      u = next[u];
    }
    t.boundary_loops.push_back(std::move(loop));
  }

  // Face components through shared edges.
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < ne; ++e) {
    if (t.edge_faces(e, 1) < 0) continue;
    const int a = find_root(parent, t.edge_faces(e, 0)), b = find_root(parent, t.edge_faces(e, 1));
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  t.face_component.assign(nf, -1);
  std::vector<int> label(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int r = find_root(parent, f);
    if (label[r] < 0) label[r] = t.num_components++;
    t.face_component[f] = label[r];
  }
  return t;
}

}  // namespace velum
