#include "velum/mesh/feature_lines.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "velum/core/geometry.hpp"

namespace velum {

const char* feature_kind_name(FeatureKind k) {
  switch (k) {
    case FeatureKind::Ridge: return "ridge";
    case FeatureKind::Valley: return "valley";
    case FeatureKind::Mixed: return "mixed";
  }
  return "?";
}

namespace {

constexpr double deg = 180.0 / kPi;

// The vertex of face f that is not on edge (a, b).
int opposite_vertex(const TriMesh& m, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (m.F(f, k) != a && m.F(f, k) != b) return m.F(f, k);
  return m.F(f, 0);
}

}  // namespace

std::vector<double> dihedral_angles(const TriMesh& m, const Topology& t) {
  const Eigen::MatrixX3d N = face_normals(m);
  std::vector<double> angle(t.num_edges(), 0.0);
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.is_boundary_edge(e)) continue;
    const Vec3 n0 = N.row(t.edge_faces(e, 0)).transpose(), n1 = N.row(t.edge_faces(e, 1)).transpose();
    if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0) continue;  // degenerate face: no angle
    angle[e] = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * deg;
  }
  return angle;
}

std::vector<FeatureLine> feature_lines(const TriMesh& m, const Topology& t, const FeatureLineOptions& options) {
  const int ne = t.num_edges(), nv = m.num_vertices();
  const std::vector<double> angle = dihedral_angles(m, t);
  std::vector<char> crease(ne, 0);
  for (int e = 0; e < ne; ++e) crease[e] = angle[e] > options.min_angle_deg;

  // Per vertex and crease edge, the crease edge the line continues with (-1: it ends).
  // partner[slot] for slot = position of e in t.vertex_edges(v).
  std::vector<int> partner(t.ve.size(), -1);
  auto slot_of = [&](int v, int e) {
    const auto edges = t.vertex_edges(v);
    const auto it = std::find(edges.begin(), edges.end(), e);
    return it == edges.end() ? -1 : static_cast<int>(t.vv_offsets[v] + (it - edges.begin()));
  };
  const double cos_turn = std::cos(options.max_turn_deg / deg);
  for (int v = 0; v < nv; ++v) {
    if (t.boundary_vertex[v]) continue;  // lines end on the boundary
    std::vector<int> here;
    for (int e : t.vertex_edges(v))
      if (crease[e]) here.push_back(e);
    if (here.size() < 2) continue;
    auto dir = [&](int e) { return Vec3((m.vertex(t.other(e, v)) - m.vertex(v)).normalized()); };
    // Most nearly opposite pairs first; at a vertex where only two meet they always pair.
    std::vector<std::tuple<double, int, int>> pairs;
    for (size_t i = 0; i < here.size(); ++i)
      for (size_t j = i + 1; j < here.size(); ++j) {
        const double c = -dir(here[i]).dot(dir(here[j]));  // 1 = straight on
        if (here.size() == 2 || c >= cos_turn) pairs.emplace_back(-c, here[i], here[j]);
      }
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [neg, a, b] : pairs) {
      const int sa = slot_of(v, a), sb = slot_of(v, b);
      if (partner[sa] >= 0 || partner[sb] >= 0) continue;
      partner[sa] = b;
      partner[sb] = a;
    }
  }

  const Eigen::MatrixX3d N = face_normals(m);
  const double diag = bbox_diagonal(m.V);
  std::vector<char> used(ne, 0);
  std::vector<FeatureLine> lines;
  for (int e0 = 0; e0 < ne; ++e0) {
    if (!crease[e0] || used[e0]) continue;
    // Walk from e0 towards edges(e0, 1), then back from e0 towards edges(e0, 0).
    std::vector<int> fwd_v{t.edges(e0, 0), t.edges(e0, 1)}, fwd_e{e0};
    used[e0] = 1;
    bool closed = false;
    auto walk = [&](std::vector<int>& vs, std::vector<int>& es) {
      while (true) {
        const int v = vs.back(), e = es.back();
        const int next = partner[slot_of(v, e)];
        if (next < 0) return;
        if (next == e0) {
          closed = true;
          return;
        }
        if (used[next]) return;
        used[next] = 1;
        es.push_back(next);
        vs.push_back(t.other(next, v));
      }
    };
    walk(fwd_v, fwd_e);
    FeatureLine line;
    if (closed) {
      fwd_v.pop_back();  // back at the first vertex
      line.vertices = fwd_v;
      line.edges = fwd_e;
    } else {
      std::vector<int> back_v{t.edges(e0, 1), t.edges(e0, 0)}, back_e{e0};
      walk(back_v, back_e);
      line.vertices.assign(back_v.rbegin(), back_v.rend());
      line.vertices.insert(line.vertices.end(), fwd_v.begin() + 2, fwd_v.end());
      line.edges.assign(back_e.rbegin(), back_e.rend());
      line.edges.insert(line.edges.end(), fwd_e.begin() + 1, fwd_e.end());
    }
    line.closed = closed;
    line.boundary_to_boundary =
        closed || (t.boundary_vertex[line.vertices.front()] && t.boundary_vertex[line.vertices.back()]);
    int valley = 0, ridge = 0;
    for (size_t i = 0; i < line.edges.size(); ++i) {
      const int e = line.edges[i];
      const int a = t.edges(e, 0), b = t.edges(e, 1);
      const double len = (m.vertex(a) - m.vertex(b)).norm();
      line.length += len;
      line.mean_angle_deg += angle[e] * len;
      line.max_angle_deg = std::max(line.max_angle_deg, angle[e]);
      // The second face's far corner above the first face's plane (normals
      // turned up): the surface folds upwards, a valley.
      const int f0 = t.edge_faces(e, 0), f1 = t.edge_faces(e, 1);
      Vec3 n0 = N.row(f0).transpose();
      if (n0.z() + N(f1, 2) < 0) n0 = -n0;
      const double side = n0.dot(m.vertex(opposite_vertex(m, f1, a, b)) - m.vertex(a));
      (side > 0 ? valley : ridge) += 1;
    }
    line.mean_angle_deg = line.length > 0 ? line.mean_angle_deg / line.length : 0.0;
    line.kind = ridge == 0 ? FeatureKind::Valley : valley == 0 ? FeatureKind::Ridge : FeatureKind::Mixed;
    if (line.length >= options.min_length * diag) lines.push_back(std::move(line));
  }
  std::stable_sort(lines.begin(), lines.end(), [](const FeatureLine& a, const FeatureLine& b) {
    return a.length != b.length ? a.length > b.length : a.vertices.front() < b.vertices.front();
  });
  return lines;
}

bool extend_to_boundary(const TriMesh& m, const Topology& t, FeatureLine& line, double max_turn_deg, double max_length,
                        const std::vector<char>& avoid) {
  if (line.closed || line.vertices.size() < 2) return false;
  if (line.boundary_to_boundary) return true;
  std::vector<char> on(m.num_vertices(), 0);
  for (int v : line.vertices) on[v] = 1;
  const double cos_turn = std::cos(max_turn_deg / deg);
  double added = 0;
  // The extension of the end at vs.back() (coming from vs[size - 2]); false when it gives up.
  auto extend = [&](std::vector<int>& vs, std::vector<int>& es) {
    while (!t.boundary_vertex[vs.back()]) {
      const int v = vs.back();
      const Vec3 dir = (m.vertex(v) - m.vertex(vs[vs.size() - 2])).normalized();
      int best = -1, best_edge = -1;
      double best_cos = cos_turn;
      const auto nbrs = t.neighbors(v);
      const auto edges = t.vertex_edges(v);
      for (size_t k = 0; k < nbrs.size(); ++k) {
        const Vec3 d = m.vertex(nbrs[k]) - m.vertex(v);
        if (!(d.norm() > 0)) continue;
        const double c = dir.dot(d) / d.norm();
        if (c > best_cos) {
          best_cos = c;
          best = nbrs[k];
          best_edge = edges[k];
        }
      }
      if (best < 0 || on[best] || (!avoid.empty() && avoid[best])) return false;
      added += (m.vertex(best) - m.vertex(v)).norm();
      if (added > max_length) return false;
      on[best] = 1;
      vs.push_back(best);
      es.push_back(best_edge);
    }
    return true;
  };
  std::vector<int> fwd = line.vertices, fwd_e = line.edges;
  if (!extend(fwd, fwd_e)) return false;
  std::vector<int> back(fwd.rbegin(), fwd.rend()), back_e(fwd_e.rbegin(), fwd_e.rend());
  if (!extend(back, back_e)) return false;
  line.vertices.assign(back.rbegin(), back.rend());
  line.edges.assign(back_e.rbegin(), back_e.rend());
  line.length += added;
  line.extension += added;
  line.boundary_to_boundary = true;
  return true;
}

std::vector<FeatureLine> crease_seams(const TriMesh& m, const Topology& t, const FeatureLineOptions& options) {
  std::vector<FeatureLine> lines = feature_lines(m, t, options), out;
  std::vector<char> taken(m.num_vertices(), 0);
  auto simple = [](const FeatureLine& f) {
    std::vector<int> sorted = f.vertices;
    std::sort(sorted.begin(), sorted.end());
    return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  };
  auto take = [&](FeatureLine& f) {
    for (int v : f.vertices) taken[v] = 1;
    out.push_back(std::move(f));
  };
  std::vector<FeatureLine> inside;
  for (FeatureLine& f : lines) {
    if (f.closed || !simple(f)) continue;
    if (f.boundary_to_boundary) take(f);
    else inside.push_back(std::move(f));
  }
  const double max_length = options.extend_length * bbox_diagonal(m.V);
  for (FeatureLine& f : inside) {
    bool clear = true;
    for (int v : f.vertices) clear = clear && !taken[v];
    if (clear && extend_to_boundary(m, t, f, options.extend_turn_deg, max_length, taken)) take(f);
  }
  return out;
}

}  // namespace velum
