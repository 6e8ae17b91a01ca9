#include "velum/pipeline/boundary.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

const char* loop_support_name(LoopSupport s) {
  switch (s) {
    case LoopSupport::Free: return "free";
    case LoopSupport::Cable: return "cable";
    case LoopSupport::Fixed: return "fixed";
    case LoopSupport::Default: break;
  }
  return "default";
}

LoopSupport parse_loop_support(const std::string& name) {
  for (LoopSupport s : {LoopSupport::Default, LoopSupport::Free, LoopSupport::Cable, LoopSupport::Fixed})
    if (name == loop_support_name(s)) return s;
  throw InvalidInputError("boundary support '" + name + "': expected free, cable, fixed or default");
}

std::vector<BoundaryLoop> classify_loops(const TriMesh& mesh, const Topology& topo, const BoundarySpec& spec,
                                         const std::vector<char>& ground) {
  if (!(spec.ring_size > 0) || spec.ring_size > 1)
    throw InvalidInputError("boundary: ring_size " + std::to_string(spec.ring_size) + " is outside (0, 1]");
  const int nl = static_cast<int>(topo.boundary_loops.size());
  const double diag = bbox_diagonal(mesh.V);
  std::vector<BoundaryLoop> out(nl);
  std::vector<int> component(nl, -1);
  for (int l = 0; l < nl; ++l) {
    const std::vector<int>& loop = topo.boundary_loops[l];
    BoundaryLoop& b = out[l];
    b.index = l;
    b.vertices = static_cast<int>(loop.size());
    Eigen::MatrixX3d P(loop.size(), 3);
    b.on_ground = !ground.empty() && !loop.empty();
    for (size_t i = 0; i < loop.size(); ++i) {
      P.row(i) = mesh.V.row(loop[i]);
      b.length += (mesh.V.row(loop[i]) - mesh.V.row(loop[(i + 1) % loop.size()])).norm();
      if (b.on_ground && !ground[loop[i]]) b.on_ground = false;
    }
    b.size = loop.empty() || !(diag > 0) ? 0.0 : bbox_diagonal(P) / diag;
    if (!loop.empty() && !topo.vertex_faces(loop[0]).empty())
      component[l] = topo.face_component[topo.vertex_faces(loop[0])[0]];
  }
  for (int l = 0; l < nl; ++l) {
    out[l].outer = true;
    for (int k = 0; k < nl; ++k)
      if (k != l && component[k] == component[l] &&
          (out[k].length > out[l].length || (out[k].length == out[l].length && k < l)))
        out[l].outer = false;
  }
  if (spec.auto_rings)
    for (BoundaryLoop& b : out) {
      if (b.on_ground) {
        b.support = LoopSupport::Fixed;
        b.reason = "on the ground";
      } else if (!b.outer && b.size < spec.ring_size) {
        b.support = LoopSupport::Fixed;
        b.reason = "mast ring";
      }
    }
  for (const auto& [index, support] : spec.loops) {
    if (index < 0 || index >= nl)
      throw InvalidInputError("boundary: loop " + std::to_string(index) + " does not exist: the surface has " +
                              std::to_string(nl) + " boundary loop" + (nl == 1 ? "" : "s") +
                              " (velum info lists them)");
    out[index].support = support;
    out[index].reason = "given";
  }
  return out;
}

std::vector<LoopSupport> transfer_loop_supports(const TriMesh& from, const Topology& from_topo,
                                                const std::vector<LoopSupport>& supports, const TriMesh& to,
                                                const Topology& to_topo) {
  std::vector<std::pair<int, int>> from_vertices;  // (vertex, loop)
  for (size_t l = 0; l < from_topo.boundary_loops.size(); ++l)
    for (int v : from_topo.boundary_loops[l]) from_vertices.emplace_back(v, static_cast<int>(l));
  std::vector<LoopSupport> out(to_topo.boundary_loops.size(), LoopSupport::Default);
  if (from_vertices.empty()) return out;
  for (size_t l = 0; l < out.size(); ++l) {
    std::map<int, int> votes;
    for (int v : to_topo.boundary_loops[l]) {
      double best = std::numeric_limits<double>::infinity();
      int loop = -1;
      for (const auto& [u, ul] : from_vertices) {
        const double d = (from.V.row(u) - to.V.row(v)).squaredNorm();
        if (d < best) best = d, loop = ul;
      }
      ++votes[loop];
    }
    int winner = -1, most = 0;
    for (const auto& [loop, n] : votes)
      if (n > most) most = n, winner = loop;
    if (winner >= 0 && winner < static_cast<int>(supports.size())) out[l] = supports[winner];
  }
  return out;
}

}  // namespace velum
