#pragma once
// How each boundary loop of a design is held (issue "The supports designers
// use"): a free edge, an edge cable, or a rigid edge (beam, arch, wall, or
// the head ring of a mast, LoopSupport::Fixed). The user names loops by
// their index on the input (`velum info` lists them); `auto` makes a short
// inner loop a mast ring and, with a ground, a loop lying on it fixed. The
// supports are resolved on the input and carried to the working mesh by
// nearest boundary vertices, so remeshing does not renumber them.
#include <string>
#include <utility>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/membrane/membrane_model.hpp"

namespace velum {

struct BoundarySpec {
  /// Automatic rules for the loops not given: an inner loop (not the longest
  /// of its connected component) whose bounding-box diagonal is below
  /// ring_size x the surface's is a mast ring (Fixed); a loop whose every
  /// vertex is a ground vertex is Fixed.
  bool auto_rings = true;
  double ring_size = 0.1;
  /// Given supports by loop index of the input; they override the rules.
  std::vector<std::pair<int, LoopSupport>> loops = {};
  bool operator==(const BoundarySpec&) const = default;
};

/// One boundary loop, as `velum info` and design.json describe it.
struct BoundaryLoop {
  int index = -1;           ///< in Topology::boundary_loops
  int vertices = 0;
  double length = 0;        ///< mesh units
  double size = 0;          ///< bounding-box diagonal of the loop / the mesh's
  bool outer = false;       ///< the longest loop of its connected component
  bool on_ground = false;   ///< every vertex is a ground vertex
  LoopSupport support = LoopSupport::Default;
  std::string reason;       ///< why: "given", "mast ring", "on the ground", "" (default)
};

/// "default", "free", "cable" or "fixed".
const char* loop_support_name(LoopSupport s);
/// Parses one of those names; throws InvalidInputError otherwise.
LoopSupport parse_loop_support(const std::string& name);

/// The loops of mesh with the supports spec gives them. ground: #V flags of
/// the ground vertices (empty = none). Throws InvalidInputError (naming the
/// index and the number of loops) for a given index that is not a loop, or
/// for ring_size outside (0, 1].
std::vector<BoundaryLoop> classify_loops(const TriMesh& mesh, const Topology& topo, const BoundarySpec& spec,
                                         const std::vector<char>& ground = {});

/// The supports of the loops of `to` taken from the loops of `from` (a
/// different triangulation of the same surface, same units): each loop of
/// `to` takes the support of the loop of `from` nearest to most of its
/// vertices.
std::vector<LoopSupport> transfer_loop_supports(const TriMesh& from, const Topology& from_topo,
                                                const std::vector<LoopSupport>& supports, const TriMesh& to,
                                                const Topology& to_topo);

}  // namespace velum
