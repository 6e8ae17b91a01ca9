// Layout extraction (cut along seams, classify patches) and the Voronoi
// baseline partition.
#include "velum/layout/layout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) {
    for (int i = 0; i < n; ++i) parent[i] = i;
  }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  // The smaller root wins, so roots do not depend on the order of unions.
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b)
      parent[b] = a;
    else
      parent[a] = b;
  }
};

int corner_of(const TriMesh& m, int f, int v) {
  for (int k = 0; k < 3; ++k)
    if (m.F(f, k) == v) return 3 * f + k;
  return -1;
}

}  // namespace

Layout extract_layout(const TriMesh& m, const Topology& t, const std::vector<char>& seam_edge,
                      const LayoutOptions& options) {
  const int nf = m.num_faces(), nv = m.num_vertices(), ne = t.num_edges();
  if (static_cast<int>(seam_edge.size()) != ne)
    throw InvalidInputError("extract_layout: seam_edge has " + std::to_string(seam_edge.size()) +
                            " entries, the mesh has " + std::to_string(ne) + " edges");
  if (t.num_faces != nf || t.num_vertices != nv)
    throw InvalidInputError("extract_layout: topology does not belong to the mesh");
  Layout L;
  L.seam_edge.assign(ne, 0);
  for (int e = 0; e < ne; ++e) L.seam_edge[e] = (seam_edge[e] && !t.is_boundary_edge(e)) ? 1 : 0;

  // Patches: faces joined across interior non-seam edges; vertex copies:
  // corners (3f+k) joined around their vertex across the same edges.
  UnionFind faces(nf), corners(3 * nf);
  for (int e = 0; e < ne; ++e) {
    if (t.is_boundary_edge(e) || L.seam_edge[e]) continue;
    const int f = t.edge_faces(e, 0), g = t.edge_faces(e, 1);
    faces.unite(f, g);
    for (int c = 0; c < 2; ++c) {
      const int v = t.edges(e, c);
      corners.unite(corner_of(m, f, v), corner_of(m, g, v));
    }
  }
  L.face_patch.resize(nf);
  std::vector<int> root_patch(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int r = faces.find(f);
    if (root_patch[r] < 0) {
      root_patch[r] = static_cast<int>(L.patches.size());
      L.patches.emplace_back();
      L.patches.back().id = root_patch[r];
    }
    L.face_patch[f] = root_patch[r];
    L.patches[root_patch[r]].faces.push_back(f);
  }

  // Corners of the layout.
  std::vector<int> seam_ends(nv, 0), boundary_ends(nv, 0);
  for (int e = 0; e < ne; ++e) {
    for (int c = 0; c < 2; ++c) {
      if (L.seam_edge[e]) ++seam_ends[t.edges(e, c)];
      if (t.is_boundary_edge(e)) ++boundary_ends[t.edges(e, c)];
    }
  }
  const double turn_limit = options.corner_angle_deg * kPi / 180.0;
  L.corner_vertex.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (seam_ends[v] + boundary_ends[v] >= 3) {
      L.corner_vertex[v] = 1;
    } else if (boundary_ends[v] == 2) {
      double angle_sum = 0;
      for (int f : t.vertex_faces(v)) angle_sum += corner_angle(m, f, corner_of(m, f, v) % 3);
      if (std::abs(kPi - angle_sum) > turn_limit) L.corner_vertex[v] = 1;
    }
  }

  // The cut mesh: one vertex per corner class. Its face components are the patches.
  std::vector<int> copy_of(3 * nf, -1), original;
  TriMesh cut;
  cut.F.resize(nf, 3);
  for (int c = 0; c < 3 * nf; ++c) {
    const int r = corners.find(c);
    if (copy_of[r] < 0) {
      copy_of[r] = static_cast<int>(original.size());
      original.push_back(m.F(r / 3, r % 3));
    }
    cut.F(c / 3, c % 3) = copy_of[r];
  }
  cut.V.resize(static_cast<int>(original.size()), 3);
  for (int i = 0; i < static_cast<int>(original.size()); ++i) cut.V.row(i) = m.V.row(original[i]);
  const Topology ct = build_topology(cut);

  std::vector<int> nverts(L.patches.size(), 0), nedges(L.patches.size(), 0);
  std::vector<char> seen(cut.num_vertices(), 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int c = cut.F(f, k);
      if (!seen[c]) {
        seen[c] = 1;
        ++nverts[L.face_patch[f]];
      }
    }
  for (int e = 0; e < ct.num_edges(); ++e) ++nedges[L.face_patch[ct.edge_faces(e, 0)]];
  for (const auto& loop : ct.boundary_loops) {
    if (loop.empty()) continue;
    const int p = L.face_patch[ct.vertex_faces(loop[0])[0]];
    ++L.patches[p].boundary_loops;
    for (int c : loop)
      if (L.corner_vertex[original[c]]) L.patches[p].corners.push_back(original[c]);
  }
  for (auto& p : L.patches) {
    p.euler_characteristic = nverts[p.id] - nedges[p.id] + static_cast<int>(p.faces.size());
    p.disk = p.euler_characteristic == 1 && p.boundary_loops == 1;
  }
  for (int e = 0; e < ne; ++e) {
    if (!L.seam_edge[e]) continue;
    const int a = L.face_patch[t.edge_faces(e, 0)], b = L.face_patch[t.edge_faces(e, 1)];
    if (a == b) L.patches[a].self_glued = true;
    L.seam_length += (m.V.row(t.edges(e, 0)) - m.V.row(t.edges(e, 1))).norm();
  }
  L.valid = !L.patches.empty() &&
            std::all_of(L.patches.begin(), L.patches.end(), [](const Patch& p) { return p.valid(); });
  return L;
}

std::vector<char> side_vertices(const Topology& t, const Layout& layout) {
  std::vector<char> side(t.num_vertices, 0);
  for (int e = 0; e < t.num_edges(); ++e)
    if (t.is_boundary_edge(e) || (e < static_cast<int>(layout.seam_edge.size()) && layout.seam_edge[e]))
      side[t.edges(e, 0)] = side[t.edges(e, 1)] = 1;
  return side;
}

std::vector<std::vector<int>> seam_polylines(const Topology& t, const std::vector<char>& seam_edge) {
  const int ne = t.num_edges();
  if (static_cast<int>(seam_edge.size()) != ne)
    throw InvalidInputError("seam_polylines: seam_edge has " + std::to_string(seam_edge.size()) + " entries, the mesh " +
                            std::to_string(ne) + " edges");
  std::vector<int> degree(t.num_vertices, 0);
  for (int e = 0; e < ne; ++e)
    if (seam_edge[e]) {
      ++degree[t.edges(e, 0)];
      ++degree[t.edges(e, 1)];
    }
  std::vector<char> used(ne, 0);
  std::vector<std::vector<int>> out;
  // Walks from vertex v along seam edge e until a vertex of degree != 2 or the start.
  auto walk = [&](int v, int e) {
    std::vector<int> line{v};
    const int start = v;
    while (true) {
      used[e] = 1;
      v = t.other(e, v);
      line.push_back(v);
      if (v == start || degree[v] != 2) break;
      int next = -1;
      for (int f : t.vertex_edges(v))
        if (seam_edge[f] && !used[f]) next = f;
      if (next < 0) break;
      e = next;
    }
    out.push_back(std::move(line));
  };
  for (int pass = 0; pass < 2; ++pass)  // open chains from their ends first, then closed loops
    for (int e = 0; e < ne; ++e) {
      if (!seam_edge[e] || used[e]) continue;
      const int a = t.edges(e, 0), b = t.edges(e, 1);
      if (pass == 0 && degree[a] != 2)
        walk(a, e);
      else if (pass == 0 && degree[b] != 2)
        walk(b, e);
      else if (pass == 1)
        walk(a, e);
    }
  return out;
}

Layout voronoi_layout(const TriMesh& m, const Topology& t, const VoronoiOptions& options) {
  const int nf = m.num_faces();
  if (options.regions < 1)
    throw InvalidInputError("voronoi_layout: regions must be >= 1 (got " + std::to_string(options.regions) + ")");
  if (nf == 0) throw InvalidInputError("voronoi_layout: the mesh has no faces");
  Eigen::MatrixX3d centroid(nf, 3);
  for (int f = 0; f < nf; ++f)
    centroid.row(f) = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  using Item = std::pair<double, int>;

  // Dijkstra on the dual graph from `sources`, lowering dist where shorter;
  // label[f] = source index of the face's shortest-path tree.
  auto grow = [&](const std::vector<int>& sources, std::vector<double>& dist, std::vector<int>& label) {
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (int i = 0; i < static_cast<int>(sources.size()); ++i) {
      dist[sources[i]] = 0;
      label[sources[i]] = i;
      heap.emplace(0.0, sources[i]);
    }
    while (!heap.empty()) {
      const auto [d, f] = heap.top();
      heap.pop();
      if (d > dist[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int e = t.face_edges(f, k);
        const int g = t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
        if (g < 0) continue;
        const double nd = d + (centroid.row(f) - centroid.row(g)).norm();
        if (nd < dist[g]) {
          dist[g] = nd;
          label[g] = label[f];
          heap.emplace(nd, g);
        }
      }
    }
  };

  const int k = std::min(options.regions, nf);
  std::mt19937_64 rng(options.seed);
  std::vector<int> seeds{static_cast<int>(rng() % static_cast<std::uint64_t>(nf))};
  std::vector<double> dist(nf, kInf);
  std::vector<int> label(nf, -1);
  grow({seeds[0]}, dist, label);
  while (static_cast<int>(seeds.size()) < k) {
    int best = -1;
    for (int f = 0; f < nf; ++f)
      if (best < 0 || dist[f] > dist[best]) best = f;
    if (dist[best] <= 0) break;
    seeds.push_back(best);
    grow({best}, dist, label);
  }
  // A last multi-source pass so that every region is a shortest-path tree (connected).
  dist.assign(nf, kInf);
  label.assign(nf, -1);
  grow(seeds, dist, label);
  int extra = static_cast<int>(seeds.size());
  for (int f = 0; f < nf; ++f)
    if (label[f] < 0) {  // a component without seed (only when K < #components)
      std::vector<int> one{f};
      std::vector<int> lab(nf, -1);
      std::vector<double> d2(nf, kInf);
      grow(one, d2, lab);
      for (int g = 0; g < nf; ++g)
        if (lab[g] == 0) label[g] = extra;
      ++extra;
    }
  std::vector<char> seam(t.num_edges(), 0);
  for (int e = 0; e < t.num_edges(); ++e)
    if (!t.is_boundary_edge(e) && label[t.edge_faces(e, 0)] != label[t.edge_faces(e, 1)]) seam[e] = 1;
  return extract_layout(m, t, seam, options.layout);
}

}  // namespace velum
