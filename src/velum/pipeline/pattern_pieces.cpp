#include "velum/pipeline/pattern_pieces.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"

namespace velum {

namespace {

/// The uv angle of the patch's mean principal direction of the larger
/// |curvature| (PatternPiecesOptions), or NaN.
double curvature_warp_angle(const PatchMap& p, const TriMesh& target, const Curvature& k, double diagonal,
                            const PatternPiecesOptions& o) {
  Vec2 sum = Vec2::Zero();
  double weight = 0, area = 0;
  for (int f = 0; f < p.F.rows(); ++f) {
    const int g = p.faces[f];
    const Vec3 a = target.V.row(target.F(g, 0)), b = target.V.row(target.F(g, 1)), c = target.V.row(target.F(g, 2));
    Eigen::Matrix<double, 3, 2> E;
    E << b - a, c - a;
    Eigen::Matrix2d U;
    U << (p.uv.row(p.F(f, 1)) - p.uv.row(p.F(f, 0))).transpose(), (p.uv.row(p.F(f, 2)) - p.uv.row(p.F(f, 0))).transpose();
    const Eigen::Matrix2d G = E.transpose() * E;
    const double A = 0.5 * E.col(0).cross(E.col(1)).norm();
    if (!(A > 0) || std::abs(G.determinant()) < 1e-300) continue;
    area += A;
    const Eigen::Matrix<double, 2, 3> J = U * G.inverse() * E.transpose();  // a 3D direction's image in uv
    // The face's axis: the mean of its corners' (doubled-angle) axes in uv.
    for (int corner = 0; corner < 3; ++corner) {
      const int v = target.F(g, corner);
      const bool first = std::abs(k.k1(v)) >= std::abs(k.k2(v));
      const double aniso = std::abs(std::abs(k.k1(v)) - std::abs(k.k2(v)));
      const Vec3 d = first ? Vec3(k.d1.row(v)) : Vec3(k.d2.row(v));
      const Vec2 duv = J * d;
      if (!(duv.norm() > 0)) continue;
      const double t = std::atan2(duv.y(), duv.x());
      const double w = A * aniso / 3;
      sum += w * Vec2(std::cos(2 * t), std::sin(2 * t));
      weight += w;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(area > 0) || !(weight > 0) || weight / area * diagonal < o.min_anisotropy) return nan;
  if (sum.norm() < o.min_coherence * weight) return nan;
  return 0.5 * std::atan2(sum.y(), sum.x());
}

}  // namespace

std::vector<PatternPiece> pattern_pieces(const DesignResult& r, const PatternPiecesOptions& options) {
  const Topology topo = build_topology(r.target);
  std::vector<char> rigid_vertex(r.target.num_vertices(), 0);  // on a rigid edge or mast ring
  for (const Anchor& a : r.anchors)
    if (a.kind == AnchorKind::Edge) rigid_vertex[a.vertex] = 1;
  std::map<std::pair<int, int>, int> seam_of_pair;
  std::vector<PatternPiece> pieces;
  for (const PatchMap& p : r.patterns) {
    if (p.uv.rows() == 0) continue;
    // Directed boundary edges of the local faces: a -> b where no face has b -> a.
    std::map<std::pair<int, int>, int> directed;  // (a,b) -> local face
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) directed[{p.F(f, k), p.F(f, (k + 1) % 3)}] = p.faces[f];
    std::map<int, int> next;
    for (const auto& [e, f] : directed)
      if (!directed.count({e.second, e.first})) {
        if (next.count(e.first))
          throw InvalidInputError("pattern_pieces: patch " + std::to_string(p.id) + " is pinched at vertex " +
                                  std::to_string(p.vertices[e.first]));
        next[e.first] = e.second;
      }
    if (next.empty()) throw InvalidInputError("pattern_pieces: patch " + std::to_string(p.id) + " has no boundary");
    PatternPiece piece;
    piece.id = p.id;
    piece.uv = p.uv;
    // Start at the smallest local id for determinism.
    const int start = next.begin()->first;
    int v = start;
    do {
      piece.boundary.push_back(v);
      v = next.at(v);
    } while (v != start && piece.boundary.size() <= next.size());
    if (piece.boundary.size() != next.size())
      throw InvalidInputError("pattern_pieces: patch " + std::to_string(p.id) +
                              " has more than one boundary loop (not a disk)");
    const int nb = static_cast<int>(piece.boundary.size());
    for (int i = 0; i < nb; ++i) {
      const int a = p.vertices[piece.boundary[i]], b = p.vertices[piece.boundary[(i + 1) % nb]];
      piece.boundary_global.push_back(a);
      piece.corner.push_back(a < static_cast<int>(r.layout.corner_vertex.size()) ? r.layout.corner_vertex[a] : 0);
      const int e = topo.find_edge(a, b);
      int seam = -1;
      if (e >= 0 && !topo.is_boundary_edge(e)) {
        const int f0 = topo.edge_faces(e, 0), f1 = topo.edge_faces(e, 1);
        const int q0 = r.layout.face_patch[f0], q1 = r.layout.face_patch[f1];
        const int other = q0 == p.id ? q1 : q0;
        const auto key = std::minmax(p.id, other);
        auto it = seam_of_pair.find(key);
        if (it == seam_of_pair.end()) it = seam_of_pair.emplace(key, static_cast<int>(seam_of_pair.size())).first;
        seam = it->second;
      }
      piece.edge_seam.push_back(seam);
      piece.edge_rigid.push_back(seam < 0 && e >= 0 && topo.is_boundary_edge(e) && rigid_vertex[a] && rigid_vertex[b]);
    }
    pieces.push_back(std::move(piece));
  }
  // Symmetry: an image keeps its representative only when both are pieces
  // (and the representative is not an image itself); otherwise it is cut as
  // a pattern of its own.
  std::map<int, const PatchMap*> piece_patch;
  for (const PatchMap& p : r.patterns)
    if (p.uv.rows() > 0) piece_patch[p.id] = &p;
  for (PatternPiece& piece : pieces) {
    const PatchMap& p = *piece_patch.at(piece.id);
    const auto rep = piece_patch.find(p.mirror_of);
    if (p.mirror_of >= 0 && p.mirror_of != p.id && rep != piece_patch.end() && rep->second->mirror_of < 0) {
      piece.mirror_of = p.mirror_of;
      piece.mirrored = p.mirrored;
    }
  }
  if (options.warp_along_curvature && !pieces.empty()) {
    const Curvature k = principal_curvatures(r.target, topo);
    const double diagonal = bbox_diagonal(r.target.V);
    for (PatternPiece& piece : pieces)
      if (!(piece.mirror_of >= 0 && piece.mirrored))
        piece.warp_angle = curvature_warp_angle(*piece_patch.at(piece.id), r.target, k, diagonal, options);
  }
  return pieces;
}

}  // namespace velum
