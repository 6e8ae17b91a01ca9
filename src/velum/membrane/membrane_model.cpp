#include "velum/membrane/membrane_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/linear_solver.hpp"

namespace velum {

void check_model_options(const MembraneModelOptions& options, const char* who) {
  if (!(options.min_weight_fraction > 0) || options.min_weight_fraction > 1)
    throw InvalidInputError(std::string(who) + ": min_weight_fraction " + std::to_string(options.min_weight_fraction) +
                            " is outside (0, 1]");
  if (options.edges != EdgeModel::Free && options.edges != EdgeModel::Cable)
    throw InvalidInputError(std::string(who) + ": unknown edge model " + std::to_string(static_cast<int>(options.edges)));
  for (size_t l = 0; l < options.loops.size(); ++l) {
    const int k = static_cast<int>(options.loops[l]);
    if (k < 0 || k > static_cast<int>(LoopSupport::Fixed))
      throw InvalidInputError(std::string(who) + ": unknown support " + std::to_string(k) + " of boundary loop " +
                              std::to_string(l));
  }
  if (!(options.cable_tension >= 0) || !std::isfinite(options.cable_tension))
    throw InvalidInputError(std::string(who) + ": cable_tension " + std::to_string(options.cable_tension) +
                            " must be finite and >= 0");
}

LoopSupport loop_support(const MembraneModelOptions& options, int loop) {
  const LoopSupport s =
      loop >= 0 && loop < static_cast<int>(options.loops.size()) ? options.loops[loop] : LoopSupport::Default;
  if (s != LoopSupport::Default) return s;
  return options.edges == EdgeModel::Cable ? LoopSupport::Cable : LoopSupport::Free;
}

std::vector<int> fixed_loop_vertices(const Topology& topo, const MembraneModelOptions& options) {
  std::vector<int> out;
  for (size_t l = 0; l < topo.boundary_loops.size(); ++l)
    if (loop_support(options, static_cast<int>(l)) == LoopSupport::Fixed)
      out.insert(out.end(), topo.boundary_loops[l].begin(), topo.boundary_loops[l].end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

MembraneModel build_membrane_model(const TriMesh& target, const Topology& topo, const MembraneModelOptions& options) {
  check_model_options(options, "build_membrane_model");
  const int nv = target.num_vertices(), ne = topo.num_edges();
  MembraneModel model;
  model.edge_weight = cotan_weights(target, topo);

  // Mean |w| per vertex; vertices whose edges all have zero weight (fully
  // degenerate neighbourhoods) take the global mean.
  Eigen::VectorXd mean_abs = Eigen::VectorXd::Zero(nv);
  Eigen::VectorXi degree = Eigen::VectorXi::Zero(nv);
  double global = 0;
  for (int e = 0; e < ne; ++e) {
    const double a = std::abs(model.edge_weight[e]);
    global += a;
    for (int k = 0; k < 2; ++k) {
      mean_abs[topo.edges(e, k)] += a;
      degree[topo.edges(e, k)] += 1;
    }
  }
  global = ne > 0 ? global / ne : 1.0;
  if (!(global > 0)) global = 1.0;
  for (int v = 0; v < nv; ++v) {
    mean_abs[v] = degree[v] > 0 ? mean_abs[v] / degree[v] : 0.0;
    if (!(mean_abs[v] > 0)) mean_abs[v] = global;
  }
  // Clamp per edge to a fraction of the smaller of its endpoints' means: the
  // same value seen from both ends keeps K symmetric.
  for (int e = 0; e < ne; ++e) {
    const double floor_w =
        options.min_weight_fraction * std::min(mean_abs[topo.edges(e, 0)], mean_abs[topo.edges(e, 1)]);
    if (!(model.edge_weight[e] >= floor_w)) {
      model.edge_weight[e] = floor_w;
      ++model.num_clamped;
    }
  }

  // Edge cables: force density (T/p) / len_e on every edge of a cable loop.
  model.cable_weight = Eigen::VectorXd::Zero(ne);
  if (options.cable_tension > 0)
    for (size_t l = 0; l < topo.boundary_loops.size(); ++l) {
      if (loop_support(options, static_cast<int>(l)) != LoopSupport::Cable) continue;
      const std::vector<int>& loop = topo.boundary_loops[l];
      for (size_t i = 0; i < loop.size(); ++i) {
        const int a = loop[i], b = loop[(i + 1) % loop.size()];
        const int e = topo.find_edge(a, b);
        if (e < 0 || !topo.is_boundary_edge(e) || model.cable_weight[e] > 0) continue;
        const double len = (target.vertex(a) - target.vertex(b)).norm();
        if (!(len > 0))
          throw InvalidInputError("build_membrane_model: boundary edge " + std::to_string(e) + " (" +
                                  std::to_string(a) + ", " + std::to_string(b) +
                                  ") has zero length: no cable force density");
        model.cable_weight[e] = options.cable_tension / len;
        ++model.num_cable_edges;
      }
    }

  for (size_t c = 0; c < options.seam_cables.size(); ++c) {
    const SeamCable& cable = options.seam_cables[c];
    const int n = static_cast<int>(cable.vertices.size());
    const std::string who = "build_membrane_model: seam cable " + std::to_string(c);
    if (n < 2) throw InvalidInputError(who + " has fewer than 2 vertices");
    if (!(cable.tension >= 0) || !std::isfinite(cable.tension))
      throw InvalidInputError(who + ": tension " + std::to_string(cable.tension) + " must be finite and >= 0");
    for (int i = 0; i < (cable.closed ? n : n - 1); ++i) {
      const int a = cable.vertices[i], b = cable.vertices[(i + 1) % n];
      const int e = a >= 0 && b >= 0 && a < nv && b < nv ? topo.find_edge(a, b) : -1;
      if (e < 0)
        throw InvalidInputError(who + ": vertices " + std::to_string(a) + " and " + std::to_string(b) +
                                " are not joined by an edge");
      const double len = (target.vertex(a) - target.vertex(b)).norm();
      if (!(len > 0)) throw InvalidInputError(who + ": edge " + std::to_string(e) + " has zero length");
      if (cable.tension == 0) continue;
      if (model.cable_weight[e] == 0) ++model.num_cable_edges;
      model.cable_weight[e] += cable.tension / len;
    }
  }

  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(4 * ne);
  for (int e = 0; e < ne; ++e) {
    const int a = topo.edges(e, 0), b = topo.edges(e, 1);
    const double w = model.edge_weight[e] + model.cable_weight[e];
    trip.emplace_back(a, a, w);
    trip.emplace_back(b, b, w);
    trip.emplace_back(a, b, -w);
    trip.emplace_back(b, a, -w);
  }
  model.K.resize(nv, nv);
  model.K.setFromTriplets(trip.begin(), trip.end());
  return model;
}

double fit_seam_cable_tension(const MembraneModel& model, const TriMesh& target, const SeamCable& cable) {
  const int n = static_cast<int>(cable.vertices.size());
  double fg = 0, gg = 0;
  const int first = cable.closed ? 0 : 1, last = cable.closed ? n : n - 1;
  for (int i = first; i < last; ++i) {
    const int v = cable.vertices[i];
    const Vec3 x = target.vertex(v);
    Vec3 g = Vec3::Zero();
    for (const int j : {cable.vertices[(i + n - 1) % n], cable.vertices[(i + 1) % n]}) {
      const Vec3 d = target.vertex(j) - x;
      if (d.norm() > 0) g += d / d.norm();
    }
    const Vec3 f = membrane_force(model, target.V, v);
    fg += f.dot(g);
    gg += g.squaredNorm();
  }
  return gg > 0 ? std::max(0.0, -fg / gg) : 0.0;
}

Vec3 membrane_force(const MembraneModel& model, const Eigen::MatrixX3d& V, int v) {
  Vec3 f = Vec3::Zero();
  // K is symmetric: column v holds the same entries as row v.
  for (Eigen::SparseMatrix<double>::InnerIterator it(model.K, v); it; ++it) f -= it.value() * V.row(it.row()).transpose();
  return f;
}

double equilibrium_residual(const MembraneModel& model, const Eigen::MatrixX3d& V, const std::vector<char>& is_anchor,
                            double mean_edge_length) {
  double worst = 0;
  for (int v = 0; v < model.K.cols(); ++v) {
    if (is_anchor[v]) continue;
    double diag = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.K, v); it; ++it)
      if (it.row() == v) diag = it.value();
    if (!(diag > 0)) continue;  // isolated vertex: no equation
    worst = std::max(worst, membrane_force(model, V, v).norm() / diag);
  }
  return mean_edge_length > 0 ? worst / mean_edge_length : worst;
}

EquilibriumResult equilibrium(const TriMesh& target, const Topology& topo, const std::vector<int>& anchors,
                              const std::vector<char>& fixed, const MembraneModelOptions& options,
                              const Eigen::MatrixX3d& held) {
  const int nv = target.num_vertices();
  if (held.rows() != 0 && held.rows() != nv)
    throw InvalidInputError("equilibrium: " + std::to_string(held.rows()) + " held positions for " + std::to_string(nv) +
                            " vertices");
  if (!fixed.empty() && fixed.size() != anchors.size())
    throw InvalidInputError("equilibrium: " + std::to_string(fixed.size()) + " fixed flags for " +
                            std::to_string(anchors.size()) + " anchors");
  // role: 0 membrane, 1 free anchor, 2 fixed anchor.
  std::vector<char> role(nv, 0);
  for (size_t k = 0; k < anchors.size(); ++k) {
    const int a = anchors[k];
    if (a < 0 || a >= nv) throw InvalidInputError("equilibrium: anchor " + std::to_string(a) + " is out of range");
    if (role[a]) throw InvalidInputError("equilibrium: anchor " + std::to_string(a) + " is given twice");
    role[a] = (!fixed.empty() && fixed[k]) ? 2 : 1;
  }

  // Work in coordinates scaled to a unit bbox diagonal (results do not depend on units).
  const double diag = bbox_diagonal(target.V);
  const double scale = diag > 0 ? diag : 1.0;
  const Eigen::RowVector3d origin = nv > 0 ? Eigen::RowVector3d(target.V.colwise().minCoeff()) : Eigen::RowVector3d::Zero();
  const Eigen::MatrixX3d T = (target.V.rowwise() - origin) / scale;

  const MembraneModel model = build_membrane_model(target, topo, options);

  // Every connected set of membrane vertices must touch an anchor.
  {
    std::vector<char> seen(nv, 0);
    std::vector<int> stack;
    for (int s = 0; s < nv; ++s) {
      if (role[s] || seen[s] || topo.neighbors(s).empty()) continue;
      bool touches = false;
      stack.assign(1, s);
      seen[s] = 1;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int u : topo.neighbors(v)) {
          if (role[u]) touches = true;
          else if (!seen[u]) {
            seen[u] = 1;
            stack.push_back(u);
          }
        }
      }
      if (!touches)
        throw InvalidInputError("equilibrium: the membrane vertices connected to vertex " + std::to_string(s) +
                                " touch no anchor");
    }
  }

  std::vector<int> mem_index(nv, -1), free_index(nv, -1);
  int nm = 0, nf = 0;
  for (int v = 0; v < nv; ++v) {
    // Isolated vertices have no equation: treat them as free anchors (they stay at their target).
    if (role[v] == 0 && !topo.neighbors(v).empty()) mem_index[v] = nm++;
    if (role[v] != 2) free_index[v] = nf++;
  }

  Eigen::MatrixX3d X = T;
  if (held.rows() == nv)
    for (int v = 0; v < nv; ++v)
      if (role[v] == 2) X.row(v) = (held.row(v) - origin) / scale;
  if (nm > 0) {
    // A = K restricted to membrane rows and non-fixed columns (#M by #F).
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(nm, 3);
    for (int v = 0; v < nv; ++v) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(model.K, v); it; ++it) {
        const int r = static_cast<int>(it.row());
        if (mem_index[r] < 0) continue;
        rhs.row(mem_index[r]) += it.value() * X.row(v);  // X = T but at the held anchors
        if (free_index[v] >= 0) trip.emplace_back(mem_index[r], free_index[v], it.value());
      }
    }
    Eigen::SparseMatrix<double> A(nm, nf);
    A.setFromTriplets(trip.begin(), trip.end());
    const Eigen::SparseMatrix<double> AAt = A * A.transpose();
    SpdSolver solver;
    solver.compute(AAt);
    Eigen::MatrixXd lambda = solver.solve(rhs);
    // One step of iterative refinement: AAt squares the condition number of K.
    const Eigen::MatrixXd r = rhs - AAt * lambda;
    lambda += solver.solve(r);
    const Eigen::MatrixXd dx = A.transpose() * lambda;  // #F by 3
    for (int v = 0; v < nv; ++v)
      if (free_index[v] >= 0) X.row(v) -= dx.row(free_index[v]);
  }

  EquilibriumResult result;
  result.positions = (X * scale).rowwise() + origin;
  double sum = 0;
  for (int v = 0; v < nv; ++v) {
    const double d = (X.row(v) - T.row(v)).norm();
    result.max_deviation = std::max(result.max_deviation, d);
    sum += d;
  }
  result.mean_deviation = nv > 0 ? sum / nv : 0.0;
  std::vector<char> is_anchor(nv, 0);
  for (int v = 0; v < nv; ++v) is_anchor[v] = role[v] != 0 || mem_index[v] < 0;
  result.residual = equilibrium_residual(model, X, is_anchor, mean_edge_length(TriMesh{T, target.F}, topo));
  for (int a : anchors) result.anchor_forces.push_back(membrane_force(model, result.positions, a));
  return result;
}

}  // namespace velum
