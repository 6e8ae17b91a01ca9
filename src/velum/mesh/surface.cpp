// Cleaning of an input mesh into a Surface. Order of the steps:
//  1. cheap checks (empty, NaN/inf, index range, polygon size);
//  2. weld vertices within weld_tolerance x bbox diagonal (spatial hash);
//  3. triangulate polygons (fan when convex, ear clipping on the best-fit plane otherwise);
//  4. drop degenerate (repeated vertex, ~zero area) and duplicate triangles;
//  5. reject non-manifold edges, make orientation consistent by BFS (or reject
//     non-orientable surfaces), reject non-manifold vertices;
//  6. drop unreferenced vertices, count components (optionally keep the largest);
//  7. build_topology, which then cannot fail.
// Vertex numbers in messages are the 0-based indices of the input (file order),
// face numbers the 0-based input polygon records.
#include "velum/mesh/surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {

constexpr int kShow = 3;  // how many offending elements a message lists
constexpr int kPinched = 8;  // welded copies of one point that get named in the warning

std::string fmt_num(double x) {
  std::ostringstream ss;
  ss.precision(6);
  ss << x;
  return ss.str();
}

std::string fmt_point(const Eigen::MatrixX3d& V, int v) {
  std::ostringstream ss;
  ss.precision(6);
  ss << '(' << V(v, 0) << ", " << V(v, 1) << ", " << V(v, 2) << ')';
  return ss.str();
}

std::string plural(long long n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

struct CellHash {
  size_t operator()(const std::array<int64_t, 3>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t x : k) {
      h ^= static_cast<uint64_t>(x) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<size_t>(h);
  }
};

/// Greedy welding: each referenced vertex (in index order) joins the
/// lowest-index earlier representative within tol, found through a uniform
/// grid of cell size tol (27 neighbouring cells). Returns rep[v].
std::vector<int> weld(const Eigen::MatrixX3d& V, const std::vector<char>& used, double tol, int& merged) {
  const int nv = static_cast<int>(V.rows());
  std::vector<int> rep(nv);
  std::iota(rep.begin(), rep.end(), 0);
  merged = 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (int v = 0; v < nv; ++v)
    if (used[v]) lo = lo.cwiseMin(V.row(v).transpose());
  const double h = tol > 0 ? tol : 1.0;
  std::unordered_map<std::array<int64_t, 3>, std::vector<int>, CellHash> grid;
  grid.reserve(static_cast<size_t>(nv));
  const double tol2 = tol * tol;
  for (int v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    const Vec3 p = V.row(v).transpose();
    std::array<int64_t, 3> key;
    for (int c = 0; c < 3; ++c) key[c] = static_cast<int64_t>(std::floor((p[c] - lo[c]) / h));
    int best = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it == grid.end()) continue;
          for (int r : it->second)
            if ((V.row(r).transpose() - p).squaredNorm() <= tol2 && (best < 0 || r < best)) best = r;
        }
    if (best >= 0) {
      rep[v] = best;
      ++merged;
    } else {
      grid[key].push_back(v);
    }
  }
  return rep;
}

/// Triangulates one polygon (distinct consecutive vertices, n >= 3) into `out`,
/// keeping its orientation. Returns true when ear clipping was needed.
bool triangulate(const Eigen::MatrixX3d& V, const std::vector<int>& poly, std::vector<std::array<int, 3>>& out) {
  const int n = static_cast<int>(poly.size());
  if (n == 3) {
    out.push_back({poly[0], poly[1], poly[2]});
    return false;
  }
  auto P = [&](int i) -> Vec3 { return V.row(poly[i]).transpose(); };
  // Newell normal = area-weighted normal of the best-fit plane.
  Vec3 nrm = Vec3::Zero();
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 a = P(i), b = P((i + 1) % n);
    nrm += a.cross(b);
    c += a;
  }
  c /= n;
  auto fan = [&]() {
    for (int i = 1; i + 1 < n; ++i) out.push_back({poly[0], poly[i], poly[i + 1]});
  };
  if (nrm.norm() <= 0) {
    fan();
    return false;
  }
  nrm.normalize();
  const Vec3 u = (std::abs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
  const Vec3 w = nrm.cross(u);
  std::vector<Vec2> q(n);
  double scale = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 d = P(i) - c;
    q[i] = Vec2(d.dot(u), d.dot(w));
    scale = std::max(scale, q[i].squaredNorm());
  }
  auto cross2 = [](const Vec2& a, const Vec2& b, const Vec2& p) {
    return (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
  };
  const double eps = 1e-12 * scale;
  bool convex = true;
  for (int i = 0; i < n && convex; ++i)
    if (cross2(q[(i + n - 1) % n], q[i], q[(i + 1) % n]) < -eps) convex = false;
  if (convex) {
    fan();
    return false;
  }
  // Ear clipping (O(n^2) per ear, polygons are small). The projected polygon is
  // counter-clockwise because the projection basis follows its Newell normal.
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  while (idx.size() > 3) {
    const int m = static_cast<int>(idx.size());
    int ear = -1;
    for (int i = 0; i < m && ear < 0; ++i) {
      const int a = idx[(i + m - 1) % m], b = idx[i], cc = idx[(i + 1) % m];
      if (cross2(q[a], q[b], q[cc]) <= eps) continue;  // reflex or flat corner
      bool empty = true;
      for (int j = 0; j < m && empty; ++j) {
        const int p = idx[j];
        if (p == a || p == b || p == cc) continue;
        if (cross2(q[a], q[b], q[p]) >= -eps && cross2(q[b], q[cc], q[p]) >= -eps && cross2(q[cc], q[a], q[p]) >= -eps)
          empty = false;
      }
      if (empty) ear = i;
    }
    if (ear < 0) ear = 0;  // numerically stuck (self-intersecting polygon): clip anyway
    const int a = idx[(ear + m - 1) % m], b = idx[ear], cc = idx[(ear + 1) % m];
    out.push_back({poly[a], poly[b], poly[cc]});
    idx.erase(idx.begin() + ear);
  }
  out.push_back({poly[idx[0]], poly[idx[1]], poly[idx[2]]});
  return true;
}

struct Half {
  int lo, hi, face;
  bool forward;  // the face goes lo -> hi
};

struct EdgeGroup {
  size_t begin, end;
};

// The cleaning of make_surface, one method per step, in order; each step
// reads what the earlier ones left and throws on what it cannot repair.
struct Cleaning {
  const PolygonMesh& raw;
  const CleanOptions& options;
  const std::string where;
  const Eigen::MatrixX3d& V;
  const int nv, np;
  Surface s;
  CleanReport& rep;
  std::vector<char> used;               // per input vertex: some face uses it
  double diag = 0;                      // bbox diagonal of the used vertices
  std::vector<int> weld_rep;            // per input vertex: the vertex it is welded to
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_src;             // input polygon of each triangle
  int collapsed_polygons = 0, repeated = 0, zero_area = 0;
  int nt = 0;                           // triangles left after 4b
  std::vector<Half> halves;             // sorted by edge, then face
  std::vector<EdgeGroup> groups;        // the halves of each edge
  std::vector<int> face_comp;           // per triangle: its component
  int ncomp = 0;
  std::vector<char> keep_face;

  Cleaning(const PolygonMesh& raw, const std::string& source, const CleanOptions& options)
      : raw(raw),
        options(options),
        where("make_surface: " + source + ": "),
        V(raw.V),
        nv(static_cast<int>(raw.V.rows())),
        np(static_cast<int>(raw.faces.size())),
        rep(s.report) {
    s.source = source;
    rep.input_vertices = nv;
    rep.input_faces = np;
  }

  // 1. cheap checks: not empty, finite coordinates, faces of 3+ valid indices; the used vertices and their diagonal
  void check_input() {
    if (nv == 0 || np == 0)
      throw InvalidInputError(where + "empty mesh (" + plural(nv, "vertex", "vertices") + ", " + plural(np, "face", "faces") + ")");
    for (int v = 0; v < nv; ++v)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(V(v, c)))
          throw InvalidInputError(where + "vertex " + std::to_string(v) + " has a coordinate that is not finite (NaN or infinite)");
    used.assign(nv, 0);
    for (int f = 0; f < np; ++f) {
      const auto& poly = raw.faces[f];
      if (poly.size() < 3)
        throw InvalidInputError(where + "face " + std::to_string(f) + " has " + std::to_string(poly.size()) +
                                " vertices (at least 3 are needed)");
      for (int i : poly) {
        if (i < 0 || i >= nv)
          throw InvalidInputError(where + "face " + std::to_string(f) + " has vertex index " + std::to_string(i) +
                                  " out of range [0, " + std::to_string(nv) + ")");
        used[i] = 1;
      }
    }
    Eigen::MatrixX3d Vu(std::count(used.begin(), used.end(), 1), 3);
    for (int v = 0, k = 0; v < nv; ++v)
      if (used[v]) Vu.row(k++) = V.row(v);
    diag = bbox_diagonal(Vu);
  }

  // 2. weld coincident vertices
  void weld_vertices() {
    const double tol = options.weld_tolerance * diag;
    weld_rep = weld(V, used, tol, rep.merged_vertices);
    if (rep.merged_vertices > 0) {
      // Groups of many copies at one point are worth naming (a collapsed row of
      // vertices, as at the poles of sinclastic_pinched.ply).
      std::unordered_map<int, int> group_size;
      for (int v = 0; v < nv; ++v)
        if (used[v]) ++group_size[weld_rep[v]];
      int pinched = 0, largest = -1;
      for (const auto& [r, n] : group_size)
        if (n >= kPinched) {
          ++pinched;
          if (largest < 0 || n > group_size[largest] || (n == group_size[largest] && r < largest)) largest = r;
        }
      std::string detail;
      if (pinched > 0)
        detail = "; " + plural(pinched, "point", "points") + " had " + std::to_string(kPinched) +
                 " or more copies each, the largest " + std::to_string(group_size[largest]) + " copies at " +
                 fmt_point(V, largest) + ", a collapsed row of vertices that leaves a high-valence vertex";
      rep.warnings.push_back("welded " + plural(rep.merged_vertices, "vertex", "vertices") +
                             " into coincident ones (closer than " + fmt_num(options.weld_tolerance) +
                             " of the bbox diagonal" + (raw.format == "stl" ? "; STL stores each triangle separately" : "") +
                             ")" + detail + ".");
    }
  }

  // 3. triangulate the polygons (fans, or ear clipping when not convex)
  void triangulate_faces() {
    tris.reserve(np * 2);
    int polygons = 0, ear_clipped = 0;
    std::vector<int> poly;
    for (int f = 0; f < np; ++f) {
      poly.clear();
      for (int i : raw.faces[f]) {
        const int r = weld_rep[i];
        if (poly.empty() || poly.back() != r) poly.push_back(r);
      }
      while (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
      if (raw.faces[f].size() > 3) ++polygons;
      if (poly.size() < 3) {
        ++collapsed_polygons;
        continue;
      }
      if (triangulate(V, poly, tris)) ++ear_clipped;
      tri_src.resize(tris.size(), f);
    }
    if (polygons > 0)
      rep.warnings.push_back("triangulated " + plural(polygons, "polygon", "polygons") + " with more than 3 vertices" +
                             (ear_clipped > 0 ? " (" + std::to_string(ear_clipped) + " non-convex by ear clipping, the rest as fans)"
                                              : " (all convex, as fans)") +
                             ".");
  }

  // 4a. triangles with a repeated vertex or of (near) zero area
  void remove_degenerate() {
    repeated = collapsed_polygons;
    const double min_area = options.degenerate_area * diag * diag;
    std::vector<std::array<int, 3>> keep;
    std::vector<int> keep_src;
    keep.reserve(tris.size());
    for (size_t t = 0; t < tris.size(); ++t) {
      const auto& T = tris[t];
      if (T[0] == T[1] || T[1] == T[2] || T[2] == T[0]) {
        ++repeated;
        continue;
      }
      const Vec3 a = V.row(T[0]).transpose(), b = V.row(T[1]).transpose(), c = V.row(T[2]).transpose();
      if (!(0.5 * (b - a).cross(c - a).norm() > min_area)) {
        ++zero_area;
        continue;
      }
      keep.push_back(T);
      keep_src.push_back(tri_src[t]);
    }
    tris.swap(keep);
    tri_src.swap(keep_src);
    rep.degenerate_faces = repeated + zero_area;
    if (rep.degenerate_faces > 0) {
      std::string why;
      if (repeated > 0) why += std::to_string(repeated) + " with a repeated vertex after welding";
      if (zero_area > 0) why += std::string(why.empty() ? "" : ", ") + std::to_string(zero_area) + " of zero or near-zero area";
      rep.warnings.push_back("removed " + plural(rep.degenerate_faces, "degenerate face", "degenerate faces") + " (" + why + ").");
    }
  }

  // 4b. duplicate triangles; nothing left is an error
  void remove_duplicates() {
    std::vector<std::pair<std::array<int, 3>, int>> keys(tris.size());
    for (size_t t = 0; t < tris.size(); ++t) {
      auto k = tris[t];
      std::sort(k.begin(), k.end());
      keys[t] = {k, static_cast<int>(t)};
    }
    std::sort(keys.begin(), keys.end());
    std::vector<char> dup(tris.size(), 0);
    for (size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first) {
        dup[keys[i].second] = 1;
        ++rep.duplicate_faces;
      }
    if (rep.duplicate_faces > 0) {
      std::vector<std::array<int, 3>> keep;
      std::vector<int> keep_src;
      for (size_t t = 0; t < tris.size(); ++t)
        if (!dup[t]) {
          keep.push_back(tris[t]);
          keep_src.push_back(tri_src[t]);
        }
      tris.swap(keep);
      tri_src.swap(keep_src);
      rep.warnings.push_back("removed " + plural(rep.duplicate_faces, "duplicate face", "duplicate faces") +
                             " (same vertices as an earlier face).");
    }
    nt = static_cast<int>(tris.size());
    if (nt == 0)
      throw InvalidInputError(where + "nothing left after cleaning: all " + plural(np, "face is", "faces are") +
                              " degenerate or duplicates (" + std::to_string(repeated) + " with repeated vertices, " +
                              std::to_string(zero_area) + " of zero area)");
  }

  // 5a. non-manifold edges (the edge groups, kept for 5b and 5c)
  void check_edges() {
    halves.reserve(3 * static_cast<size_t>(nt));
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = tris[t][k], b = tris[t][(k + 1) % 3];
        halves.push_back({std::min(a, b), std::max(a, b), t, a < b});
      }
    std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
      if (x.lo != y.lo) return x.lo < y.lo;
      if (x.hi != y.hi) return x.hi < y.hi;
      return x.face < y.face;
    });
    {
      int bad = 0;
      std::string list;
      for (size_t i = 0; i < halves.size();) {
        size_t j = i;
        while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
        groups.push_back({i, j});
        if (j - i > 2) {
          if (bad < kShow) {
            std::string faces;
            for (size_t h = i; h < j && h < i + 4; ++h) faces += (h > i ? ", " : "") + std::to_string(tri_src[halves[h].face]);
            if (j - i > 4) faces += ", ...";
            list += std::string(bad ? "; " : "") + "edge (" + std::to_string(halves[i].lo) + ", " + std::to_string(halves[i].hi) +
                    ") from " + fmt_point(V, halves[i].lo) + " to " + fmt_point(V, halves[i].hi) + " has " +
                    std::to_string(j - i) + " faces (input faces " + faces + ")";
          }
          ++bad;
        }
        i = j;
      }
      if (bad > 0)
        throw TopologyError(where + plural(bad, "non-manifold edge", "non-manifold edges") +
                            " (shared by more than 2 faces; vertices numbered from 0 in file order): " + list +
                            (bad > kShow ? "; ..." : ""));
    }
  }

  // 5b. consistent orientation and the components
  void orient() {
    std::vector<std::vector<std::pair<int, bool>>> adj(nt);  // (neighbour, same direction)
    for (const auto& g : groups)
      if (g.end - g.begin == 2) {
        const Half &x = halves[g.begin], &y = halves[g.begin + 1];
        const bool same = x.forward == y.forward;
        adj[x.face].push_back({y.face, same});
        adj[y.face].push_back({x.face, same});
      }
    std::vector<signed char> flip(nt, -1);
    face_comp.assign(nt, -1);
    std::vector<int> queue;
    for (int seed = 0; seed < nt; ++seed) {
      if (flip[seed] >= 0) continue;
      queue.clear();
      queue.push_back(seed);
      flip[seed] = 0;
      face_comp[seed] = ncomp;
      for (size_t qi = 0; qi < queue.size(); ++qi) {
        const int f = queue[qi];
        for (auto [g, same] : adj[f]) {
          const signed char want = static_cast<signed char>(flip[f] ^ (same ? 1 : 0));
          if (flip[g] < 0) {
            flip[g] = want;
            face_comp[g] = ncomp;
            queue.push_back(g);
          } else if (flip[g] != want) {
            int a = -1, b = -1;
            for (int k = 0; k < 3 && a < 0; ++k) {
              const int p = tris[f][k], q = tris[f][(k + 1) % 3];
              const auto& G = tris[g];
              const bool has_p = G[0] == p || G[1] == p || G[2] == p, has_q = G[0] == q || G[1] == q || G[2] == q;
              if (has_p && has_q) {
                a = std::min(p, q);
                b = std::max(p, q);
              }
            }
            throw TopologyError(where + "the surface is not orientable (like a Moebius band): no choice of face "
                                "orientations is consistent; the contradiction closes at edge (" + std::to_string(a) + ", " +
                                std::to_string(b) + ") from " + fmt_point(V, a) + " to " + fmt_point(V, b) +
                                (tri_src[f] == tri_src[g]
                                     ? " inside input face " + std::to_string(tri_src[f]) + ", a polygon split into triangles"
                                     : " between input faces " + std::to_string(tri_src[f]) + " and " + std::to_string(tri_src[g])) +
                                "; vertices and faces are numbered from 0 in file order");
          }
        }
      }
      // Keep the orientation of the majority of the component's faces.
      long long flipped = 0;
      for (int f : queue) flipped += flip[f];
      if (2 * flipped > static_cast<long long>(queue.size()))
        for (int f : queue) flip[f] = static_cast<signed char>(1 - flip[f]);
      ++ncomp;
    }
    for (int t = 0; t < nt; ++t)
      if (flip[t] == 1) {
        std::swap(tris[t][1], tris[t][2]);
        ++rep.flipped_faces;
      }
    if (rep.flipped_faces > 0)
      rep.warnings.push_back("flipped " + plural(rep.flipped_faces, "face", "faces") +
                             " to make the orientation consistent with their neighbours.");
  }

  // 5c. non-manifold vertices: the corners at a vertex must form one fan
  // (corners of two faces sharing an edge at that vertex are joined).
  void check_vertices() {
    std::vector<int> parent(3 * static_cast<size_t>(nt));
    std::iota(parent.begin(), parent.end(), 0);
    auto corner = [&](int t, int v) {
      for (int k = 0; k < 3; ++k)
        if (tris[t][k] == v) return 3 * t + k;
      return -1;
    };
    for (const auto& g : groups)
      if (g.end - g.begin == 2) {
        const Half &x = halves[g.begin], &y = halves[g.begin + 1];
        unite(parent, corner(x.face, x.lo), corner(y.face, x.lo));
        unite(parent, corner(x.face, x.hi), corner(y.face, x.hi));
      }
    std::unordered_map<int, std::vector<int>> roots;  // vertex -> distinct fan roots (only when > 1)
    std::vector<int> first_root(nv, -1);
    std::vector<int> bad_vertices;
    std::vector<int> fans(nv, 0);
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        const int v = tris[t][k], r = find_root(parent, 3 * t + k);
        if (first_root[v] < 0) {
          first_root[v] = r;
          fans[v] = 1;
        } else if (first_root[v] != r) {
          auto& list = roots[v];
          if (std::find(list.begin(), list.end(), r) == list.end()) {
            list.push_back(r);
            ++fans[v];
          }
        }
      }
    for (int v = 0; v < nv; ++v)
      if (fans[v] > 1) bad_vertices.push_back(v);
    if (!bad_vertices.empty()) {
      std::string list;
      for (int i = 0; i < static_cast<int>(bad_vertices.size()) && i < kShow; ++i) {
        const int v = bad_vertices[i];
        list += std::string(i ? "; " : "") + "vertex " + std::to_string(v) + " at " + fmt_point(V, v) + " joins " +
                std::to_string(fans[v]) + " fans";
      }
      const int nb = static_cast<int>(bad_vertices.size());
      throw TopologyError(where + plural(nb, "non-manifold vertex", "non-manifold vertices") +
                          " (the faces around it form several separate fans, e.g. surfaces touching at a point" +
                          (rep.merged_vertices > 0 ? " or vertices joined by welding" : "") +
                          "; vertices numbered from 0 in file order): " + list + (nb > kShow ? "; ..." : ""));
    }
  }

  // 6. components, optionally only the largest
  void keep_components() {
    rep.components = ncomp;
    keep_face.assign(nt, 1);
    if (ncomp > 1) {
      std::vector<int> size(ncomp, 0);
      for (int t = 0; t < nt; ++t) ++size[face_comp[t]];
      const int largest = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
      if (options.largest_component) {
        for (int t = 0; t < nt; ++t) keep_face[t] = face_comp[t] == largest;
        rep.warnings.push_back("kept only the largest of " + std::to_string(ncomp) + " connected components (" +
                               plural(size[largest], "face", "faces") + " of " + std::to_string(nt) + ").");
      } else {
        rep.warnings.push_back("the surface has " + std::to_string(ncomp) + " connected components (the largest has " +
                               plural(size[largest], "face", "faces") + " of " + std::to_string(nt) +
                               "); all are kept (use the largest-component option to keep only the largest).");
      }
    }
  }

  // vertices and faces compacted, in input order
  void compact() {
    std::vector<int> new_index(nv, -1);
    int nv_out = 0, nf_out = 0;
    for (int t = 0; t < nt; ++t) {
      if (!keep_face[t]) continue;
      ++nf_out;
      for (int v : tris[t])
        if (new_index[v] < 0) new_index[v] = nv_out++;
    }
    // Keep the input order of the vertices.
    nv_out = 0;
    for (int v = 0; v < nv; ++v)
      if (new_index[v] >= 0) new_index[v] = nv_out++;
    s.mesh.V.resize(nv_out, 3);
    for (int v = 0; v < nv; ++v)
      if (new_index[v] >= 0) s.mesh.V.row(new_index[v]) = V.row(v);
    s.mesh.F.resize(nf_out, 3);
    for (int t = 0, r = 0; t < nt; ++t) {
      if (!keep_face[t]) continue;
      for (int k = 0; k < 3; ++k) s.mesh.F(r, k) = new_index[tris[t][k]];
      ++r;
    }
    const int unref_input = nv - static_cast<int>(std::count(used.begin(), used.end(), 1));
    rep.unreferenced_vertices = nv - rep.merged_vertices - nv_out;
    if (unref_input > 0)
      rep.warnings.push_back("dropped " + plural(unref_input, "vertex", "vertices") + " that no face uses.");
    const int orphaned = rep.unreferenced_vertices - unref_input;
    if (orphaned > 0 && !options.largest_component)
      rep.warnings.push_back("dropped " + plural(orphaned, "vertex", "vertices") + " left without faces by the cleaning.");
  }

  // 7. connectivity (cannot fail after the checks above)
  void connect() {
    try {
      s.topology = build_topology(s.mesh);
    } catch (const TopologyError& e) {
      throw TopologyError(where + e.what());
    }
  }
};

}  // namespace

Surface make_surface(const PolygonMesh& raw, const std::string& source, const CleanOptions& options) {
  Cleaning c(raw, source, options);
  c.check_input();
  c.weld_vertices();
  c.triangulate_faces();
  c.remove_degenerate();
  c.remove_duplicates();
  c.check_edges();
  c.orient();
  c.check_vertices();
  c.keep_components();
  c.compact();
  c.connect();
  return std::move(c.s);
}

Surface make_surface(const TriMesh& mesh, const std::string& source, const CleanOptions& options) {
  PolygonMesh raw;
  raw.V = mesh.V;
  raw.format = "mesh";
  raw.faces.resize(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) raw.faces[f] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
  return make_surface(raw, source, options);
}

Surface load_surface(const std::string& path, const CleanOptions& options) {
  const PolygonMesh raw = read_mesh(path);
  return make_surface(raw, std::filesystem::path(path).filename().string(), options);
}

SurfaceStats surface_stats(const Surface& s, double small_angle_deg) {
  SurfaceStats st;
  const TriMesh& m = s.mesh;
  const Topology& t = s.topology;
  st.vertices = m.num_vertices();
  st.faces = m.num_faces();
  st.edges = t.num_edges();
  st.boundary_loops = static_cast<int>(t.boundary_loops.size());
  st.components = t.num_components;
  st.euler_characteristic = t.euler_characteristic();
  st.closed = st.boundary_loops == 0;
  if (st.components == 1) st.genus = (2 - st.euler_characteristic - st.boundary_loops) / 2;
  if (st.vertices > 0) {
    st.bbox_min = m.V.colwise().minCoeff().transpose();
    st.bbox_max = m.V.colwise().maxCoeff().transpose();
    st.bbox_diagonal = (st.bbox_max - st.bbox_min).norm();
  }
  if (st.edges > 0) {
    const Eigen::VectorXd len = edge_lengths(m, t);
    st.edge_min = len.minCoeff();
    st.edge_max = len.maxCoeff();
    st.edge_mean = len.mean();
  }
  st.small_angle_deg = small_angle_deg;
  double min_angle = 180;
  for (int f = 0; f < st.faces; ++f) {
    double fmin = 180;
    for (int k = 0; k < 3; ++k) fmin = std::min(fmin, corner_angle(m, f, k) * 180.0 / kPi);
    min_angle = std::min(min_angle, fmin);
    if (fmin < small_angle_deg) ++st.small_angle_faces;
  }
  st.min_angle_deg = st.faces > 0 ? min_angle : 0;
  return st;
}

}  // namespace velum
