#pragma once
// Test input for fabricate/: a mesh cut into patches by a face labelling,
// turned into PatternPieces the way the developability stage hands them over
// (per-piece uv, boundary loop, global ids, seam ids, corners).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <vector>

#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/fabricate/patterns.hpp"

namespace velum::test {

struct TestPieces {
  std::vector<PatternPiece> pieces;
  std::vector<double> uv_area;  ///< flattened area of each piece (sum of uv triangle areas), model units^2
  int num_seams = 0;
};

/// Cuts m by face label (labels 0..k-1), each piece with the uv of its
/// vertices mapped through `map` (piece index, global uv -> piece uv).
inline TestPieces cut_into_pieces(const TriMesh& m, const std::vector<int>& label, const Eigen::MatrixX2d& uv,
                                  const std::function<Vec2(int, const Vec2&)>& map = {}) {
  const Topology T = build_topology(m);
  const int k = *std::max_element(label.begin(), label.end()) + 1;
  std::map<std::pair<int, int>, int> seam_of_pair;
  TestPieces out;
  for (int p = 0; p < k; ++p) {
    std::vector<int> local(m.num_vertices(), -1), global;
    std::vector<Eigen::Vector3i> faces;
    for (int f = 0; f < m.num_faces(); ++f) {
      if (label[f] != p) continue;
      Eigen::Vector3i lf;
      for (int c = 0; c < 3; ++c) {
        const int v = m.F(f, c);
        if (local[v] < 0) {
          local[v] = static_cast<int>(global.size());
          global.push_back(v);
        }
        lf[c] = local[v];
      }
      faces.push_back(lf);
    }
    TriMesh sub;
    sub.V.resize(static_cast<int>(global.size()), 3);
    for (int i = 0; i < static_cast<int>(global.size()); ++i) sub.V.row(i) = m.V.row(global[i]);
    sub.F.resize(static_cast<int>(faces.size()), 3);
    for (int f = 0; f < static_cast<int>(faces.size()); ++f) sub.F.row(f) = faces[f].transpose();
    const Topology t = build_topology(sub);
    EXPECT_EQ(t.boundary_loops.size(), 1u) << "piece " << p;
    EXPECT_EQ(t.euler_characteristic(), 1) << "piece " << p;
    PatternPiece piece;
    piece.id = 10 + p;  // ids differ from indices on purpose
    piece.uv.resize(sub.num_vertices(), 2);
    for (int i = 0; i < sub.num_vertices(); ++i) {
      const Vec2 g = uv.row(global[i]).transpose();
      piece.uv.row(i) = (map ? map(p, g) : g).transpose();
    }
    piece.boundary = t.boundary_loops[0];
    const int b = static_cast<int>(piece.boundary.size());
    EXPECT_EQ(std::set<int>(piece.boundary.begin(), piece.boundary.end()).size(), piece.boundary.size())
        << "piece " << p << " boundary touches itself";
    for (int i = 0; i < b; ++i) {
      const int ga = global[piece.boundary[i]], gb = global[piece.boundary[(i + 1) % b]];
      piece.boundary_global.push_back(ga);
      const int e = T.find_edge(ga, gb);
      int seam = -1;
      if (!T.is_boundary_edge(e)) {
        const int f0 = T.edge_faces(e, 0), f1 = T.edge_faces(e, 1);
        const int q = label[f0] == p ? label[f1] : label[f0];
        const auto key = std::minmax(p, q);
        auto it = seam_of_pair.find(key);
        if (it == seam_of_pair.end()) it = seam_of_pair.emplace(key, 100 + static_cast<int>(seam_of_pair.size())).first;
        seam = it->second;
      }
      piece.edge_seam.push_back(seam);
    }
    // Corners: the boundary turns by more than 30 degrees in uv.
    piece.corner.assign(b, 0);
    for (int i = 0; i < b; ++i) {
      const Vec2 a = piece.uv.row(piece.boundary[(i + b - 1) % b]).transpose();
      const Vec2 c = piece.uv.row(piece.boundary[i]).transpose();
      const Vec2 d = piece.uv.row(piece.boundary[(i + 1) % b]).transpose();
      const Vec2 u = (c - a).normalized(), w = (d - c).normalized();
      piece.corner[i] = std::acos(std::clamp(u.dot(w), -1.0, 1.0)) > std::numbers::pi / 6;
    }
    double area = 0;
    for (const auto& f : faces) {
      const Vec2 a = piece.uv.row(f[0]).transpose(), bb = piece.uv.row(f[1]).transpose(),
                 c = piece.uv.row(f[2]).transpose();
      area += 0.5 * ((bb - a).x() * (c - a).y() - (bb - a).y() * (c - a).x());
    }
    out.uv_area.push_back(area);
    out.pieces.push_back(std::move(piece));
  }
  out.num_seams = static_cast<int>(seam_of_pair.size());
  return out;
}

/// A flat w x h grid of nx x ny cells cut into quadrants (4 pieces); uv = xy.
inline TestPieces grid_quadrants(int nx = 8, int ny = 8, double w = 2.0, double h = 2.0) {
  const TriMesh m = make_grid(nx, ny, w, h);
  std::vector<int> label(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3;
    label[f] = (c.x() > 0 ? 1 : 0) + (c.y() > 0 ? 2 : 0);
  }
  return cut_into_pieces(m, label, m.V.leftCols(2));
}

/// A flat grid cut into an L-shaped piece and two rectangles (non-convex input).
inline TestPieces grid_l_shape(int n = 8, double size = 2.0) {
  const TriMesh m = make_grid(n, n, size, size);
  std::vector<int> label(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3;
    label[f] = (c.x() > 0 && c.y() > 0) ? 1 : (c.x() > 0.5 * size / 2 && c.y() < 0) ? 2 : 0;
  }
  return cut_into_pieces(m, label, m.V.leftCols(2));
}

/// The built-in dome cut into a central cap and `sectors` outer sectors. uv:
/// azimuthal equidistant map (geodesic radius from the apex), then per piece
/// a rotation and a slight scaling so the two sides of a seam differ in 2D.
inline TestPieces dome_pieces(int rings = 12, int sectors = 6) {
  const TriMesh m = make_example("dome", rings);
  const double Rs = 6.0, r0 = 4.0 * 5.0 / rings;  // on ring 5
  Eigen::MatrixX2d uv(m.num_vertices(), 2);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double rho = std::hypot(m.V(v, 0), m.V(v, 1));
    const double s = Rs * std::asin(std::min(1.0, rho / Rs));
    uv.row(v) = rho > 0 ? Eigen::RowVector2d(m.V(v, 0) * s / rho, m.V(v, 1) * s / rho) : Eigen::RowVector2d(0, 0);
  }
  std::vector<int> label(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3;
    const double rho = std::hypot(c.x(), c.y());
    const double a = std::atan2(c.y(), c.x()) + std::numbers::pi;
    label[f] = rho < r0 ? 0 : 1 + std::min(sectors - 1, static_cast<int>(a / (2 * std::numbers::pi / sectors)));
  }
  return cut_into_pieces(m, label, uv, [](int p, const Vec2& g) {
    const double t = 0.7 * p, s = 1.0 + 0.01 * p;
    return Vec2(s * (std::cos(t) * g.x() - std::sin(t) * g.y()), s * (std::sin(t) * g.x() + std::cos(t) * g.y()));
  });
}

}  // namespace velum::test
