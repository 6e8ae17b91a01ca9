// Cable spans along the boundary loops (edge_cables.hpp).
#include "velum/membrane/edge_cables.hpp"

#include <algorithm>
#include <string>

#include "velum/core/errors.hpp"

namespace velum {

namespace {

/// Distance of p from the segment [a, b] (from a when a == b).
double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

std::vector<CableSpan> cable_spans(const TriMesh& target, const Topology& topo, const MembraneModelOptions& options,
                                   const std::vector<int>& anchors, const Eigen::MatrixX3d& positions) {
  check_model_options(options, "cable_spans");
  const int nv = target.num_vertices();
  if (topo.num_vertices != nv) throw InvalidInputError("cable_spans: topology does not match the mesh");
  if (positions.rows() != nv)
    throw InvalidInputError("cable_spans: " + std::to_string(positions.rows()) + " positions for " +
                            std::to_string(nv) + " vertices");
  std::vector<char> is_anchor(nv, 0);
  for (int a : anchors) {
    if (a < 0 || a >= nv) throw InvalidInputError("cable_spans: anchor " + std::to_string(a) + " is out of range");
    is_anchor[a] = 1;
  }
  std::vector<CableSpan> spans;

  auto finish = [&](CableSpan& s, double L) {
    const Vec3 a = positions.row(s.vertices.front()).transpose(), b = positions.row(s.vertices.back()).transpose();
    s.chord = (b - a).norm();
    s.nominal_tension = L;
    for (size_t k = 0; k + 1 < s.vertices.size(); ++k) {
      const int i = s.vertices[k], j = s.vertices[k + 1];
      const double len_t = (target.vertex(i) - target.vertex(j)).norm();
      if (!(len_t > 0))
        throw InvalidInputError("cable_spans: cable edge (" + std::to_string(i) + ", " + std::to_string(j) +
                                ") has zero length");
      const double len = (positions.row(i) - positions.row(j)).norm();
      const double c = L / len_t;
      s.force_density.push_back(c);
      s.tension.push_back(c * len);
      s.length += len;
      s.max_tension = std::max(s.max_tension, c * len);
      s.mean_tension += c * len * len;
    }
    s.mean_tension = s.length > 0 ? s.mean_tension / s.length : (s.tension.empty() ? 0.0 : s.tension.front());
    for (int v : s.vertices) s.sag = std::max(s.sag, segment_distance(positions.row(v).transpose(), a, b));
  };

  // One chain of vertices (closed: the last joins the first) cut at its anchors.
  auto cut = [&](const std::vector<int>& chain, bool closed, int loop, int seam, double L) {
    const int n = static_cast<int>(chain.size());
    auto start = [&](int v) {
      CableSpan s;
      s.loop = loop;
      s.seam_cable = seam;
      s.vertices.push_back(v);
      return s;
    };
    if (!closed) {  // an open chain: spans between its ends and the anchors on it
      CableSpan s = start(chain.front());
      s.start_anchor = is_anchor[chain.front()] ? chain.front() : -1;
      for (int k = 1; k < n; ++k) {
        const int v = chain[k];
        s.vertices.push_back(v);
        if (is_anchor[v] || k + 1 == n) {
          s.end_anchor = is_anchor[v] ? v : -1;
          finish(s, L);
          spans.push_back(std::move(s));
          s = start(v);
          s.start_anchor = is_anchor[v] ? v : -1;
        }
      }
      return;
    }
    int first = -1;  // position in the chain of the first anchor
    for (int k = 0; k < n && first < 0; ++k)
      if (is_anchor[chain[k]]) first = k;
    if (first < 0) {
      CableSpan s = start(chain.front());
      s.vertices.insert(s.vertices.end(), chain.begin() + 1, chain.end());
      s.vertices.push_back(chain.front());
      finish(s, L);
      spans.push_back(std::move(s));
      return;
    }
    CableSpan s = start(chain[first]);
    s.start_anchor = chain[first];
    for (int step = 1; step <= n; ++step) {
      const int v = chain[(first + step) % n];
      s.vertices.push_back(v);
      if (is_anchor[v]) {
        s.end_anchor = v;
        finish(s, L);
        spans.push_back(std::move(s));
        s = start(v);
        s.start_anchor = v;
      }
    }
  };

  for (size_t l = 0; l < topo.boundary_loops.size(); ++l) {
    const std::vector<int>& loop = topo.boundary_loops[l];
    if (loop.empty() || loop_support(options, static_cast<int>(l)) != LoopSupport::Cable) continue;
    cut(loop, true, static_cast<int>(l), -1, options.cable_tension);
  }
  for (size_t c = 0; c < options.seam_cables.size(); ++c) {
    const SeamCable& cable = options.seam_cables[c];
    if (cable.vertices.size() < 2 || !(cable.tension > 0)) continue;
    for (int v : cable.vertices)
      if (v < 0 || v >= nv) throw InvalidInputError("cable_spans: seam cable vertex " + std::to_string(v) + " is out of range");
    cut(cable.vertices, cable.closed, -1, static_cast<int>(c), cable.tension);
  }
  return spans;
}

}  // namespace velum
