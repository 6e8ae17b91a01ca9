#include "velum/pipeline/pattern_pieces.hpp"

#include <map>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"

namespace velum {

std::vector<PatternPiece> pattern_pieces(const DesignResult& r) {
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
  return pieces;
}

}  // namespace velum
