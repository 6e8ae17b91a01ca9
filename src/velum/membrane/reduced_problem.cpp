// The anchor problem (paper 4.1, eq. 5) reduced to the candidate set, shared
// by the fast (fast_selection.cpp) and exact (exact_selection.cpp) searches.
//
// Reduction (a Schur complement on the candidate set). Vertices split into
//   G  fixed (ground) anchors, positions t_G;
//   C  free candidates: each is either a selected anchor (free position) or a
//      membrane vertex;
//   N  all other vertices, always membrane.
// With K the symmetric membrane matrix (membrane_model.hpp) the equations of
// the N vertices, K_NN x_N + K_NC x_C + K_NG t_G = 0, give
//   x_N = B x_C + X0,   B = -K_NN^-1 K_NC (#N by #C),  X0 = -K_NN^-1 K_NG t_G,
// with K_NN factored once per layout and B obtained by one multi-RHS solve.
// Substituting into the rows of C gives the reduced equations
//   (S x_C + g)_c = 0 for every non-selected candidate c, where
//   S = K_CC + K_CN B = K_CC - K_CN K_NN^-1 K_NC   (Schur complement, SPD on
//       every proper subset of a component, a Kron-reduced Laplacian),
//   g = K_CG t_G + K_CN X0.
// The approximation energy (eq. 2) over N and C is a quadratic in x_C:
//   E(x_C) = |B x_C + X0 - T_N|^2 + |x_C - T_C|^2
//          = x_C^T Q x_C - 2 q^T x_C + const, Q = B^T B + I, q = B^T (T_N - X0) + T_C
// (ground anchors contribute zero). Each of the 3 coordinates is independent
// and shares Q and S.
//
// For a subset P of selected candidates (U = C \ P membrane) the equality-
// constrained least squares eliminates x_U = -S_UU^-1 (S_UP x_P + g_U), i.e.
// x_C = E x_P + e0, and minimizes over the free anchor positions x_P:
//   (E^T Q E) x_P = E^T (q - Q e0).
// This primal form (subset_system) is a dense Cholesky of S_UU (|U| <= #C)
// and of E^T Q E (|P|); the fast search's repair solves it again and again
// under other energy weights (solve_weighted), also for subsets of P: the
// equations of the candidates P leaves out are then constraints on x_P
// (subset_constraints), and S_UU is not factored again. The deviations then need
// x_N = B x_C + X0. delta_max enters only in the feasibility test, so
// re-solving with another delta reuses everything.
//
// The same minimum in dual form (used for the unweighted energy): with
// multipliers mu_U of the constraints S_U x_C = -g_U, stationarity gives
// x_C = Q^-1 q - Q^-1 S_U^T mu_U, and the constraints
//   W_UU mu_U = w_U,   W = S Q^-1 S,  w = S Q^-1 q + g,
// W_UU being positive definite whenever S_UU is (S_U then has full row rank).
// W, w, Q^-1 S and Q^-1 q are formed once per layout, so an evaluation is
// one Cholesky of W_UU and one product, not two factorizations and the
// products with E.
#include "velum/membrane/anchor_candidates.hpp"
#include "velum/membrane/reduced_problem.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/linear_solver.hpp"
#include "velum/core/timing.hpp"

namespace velum::detail {

namespace {


std::vector<int> vertex_components(const TriMesh& m, const Topology& topo) {
  std::vector<int> comp(m.num_vertices(), -1);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) comp[m.F(f, k)] = topo.face_component[f];
  int next = topo.num_components;
  for (auto& c : comp)
    if (c < 0) c = next++;  // isolated vertices: their own component
  return comp;
}

}  // namespace

namespace {

// The targets, normalized (diagonal 1), the layout's patches and the membrane model.
void set_targets(ReducedProblem& rp, const TriMesh& target, const Topology& topo, const Layout& layout,
                 const MembraneOptions& options) {
  const int nv = target.num_vertices();
  if (layout.face_patch.size() != 0 && layout.face_patch.size() != target.num_faces())
    throw InvalidInputError("MembraneSolver: layout has " + std::to_string(layout.face_patch.size()) +
                            " face patches for " + std::to_string(target.num_faces()) + " faces");
  if (topo.num_vertices != nv || topo.num_faces != target.num_faces())
    throw InvalidInputError("MembraneSolver: topology does not match the mesh");
  rp.nv = nv;
  rp.V_mesh = target.V;
  rp.diag = bbox_diagonal(target.V);
  if (!(rp.diag > 0)) rp.diag = 1.0;
  rp.origin = nv > 0 ? Eigen::RowVector3d(target.V.colwise().minCoeff()) : Eigen::RowVector3d::Zero();
  rp.T = (target.V.rowwise() - rp.origin) / rp.diag;
  rp.F = target.F;
  rp.boundary_loops = topo.boundary_loops;
  rp.face_patch = layout.face_patch;
  rp.num_patches = layout.num_patches();
  for (int f = 0; f < layout.face_patch.size(); ++f) rp.num_patches = std::max(rp.num_patches, layout.face_patch[f] + 1);
  rp.model = build_membrane_model(target, topo, options.model);
  rp.mean_edge = mean_edge_length(TriMesh{rp.T, target.F}, topo);
}

// Ground (G), free candidates (C: given, masts, mirror images) and the rest
// (N); the candidates' orbits. Returns per vertex 0 (N), 1 (G) or 2 (C).
std::vector<char> assign_roles(ReducedProblem& rp, const TriMesh& target, const Topology& topo,
                               std::vector<int> candidates, const MembraneOptions& options) {
  const int nv = rp.nv;
  rp.ground = ground_vertices(target, topo, options);
  rp.on_fixed_loop.assign(nv, 0);
  for (int v : fixed_loop_vertices(topo, options.model)) rp.on_fixed_loop[v] = 1;
  rp.is_mast.assign(nv, 0);
  for (int v : options.masts) {
    if (v < 0 || v >= nv) throw InvalidInputError("MembraneSolver: mast candidate " + std::to_string(v) + " is out of range");
    rp.is_mast[v] = 1;
    candidates.push_back(v);
  }
  std::vector<char> role(nv, 0);  // 1 ground, 2 candidate
  for (int v : rp.ground) role[v] = 1;
  for (int v = 0; v < nv; ++v)
    if (rp.on_fixed_loop[v] && !role[v]) {
      role[v] = 1;
      rp.ground.insert(std::upper_bound(rp.ground.begin(), rp.ground.end(), v), v);
    }
  const bool symmetric = options.symmetry && !options.symmetry->empty();
  if (symmetric) {
    for (const auto& g : options.symmetry->elements)
      if (static_cast<int>(g.vertex.size()) != nv)
        throw InvalidInputError("MembraneSolver: the symmetry maps have " + std::to_string(g.vertex.size()) +
                                " vertices, the mesh " + std::to_string(nv));
    for (int v : rp.ground)
      for (const int w : options.symmetry->vertex_orbit(v))
        if (!role[w])
          throw InvalidInputError("MembraneSolver: held vertex " + std::to_string(v) + " has a mirror image " +
                                  std::to_string(w) + " that is not held (ground or rigid edge)");
    const size_t given = candidates.size();
    for (size_t i = 0; i < given; ++i) {
      const int v = candidates[i];
      if (v < 0 || v >= nv) continue;  // reported below
      for (const auto& g : options.symmetry->elements) candidates.push_back(g.vertex[v]);
    }
    for (int v = 0; v < nv; ++v)  // the mirror image of a mast is a mast
      if (rp.is_mast[v])
        for (const int w : options.symmetry->vertex_orbit(v)) rp.is_mast[w] = 1;
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (int v : candidates) {
    if (v < 0 || v >= nv) throw InvalidInputError("MembraneSolver: candidate " + std::to_string(v) + " is out of range");
    if (!role[v]) {
      role[v] = 2;
      rp.cand.push_back(v);
    }
  }
  // Isolated vertices have no membrane equation: they count as ground (stay at target).
  for (int v = 0; v < nv; ++v)
    if (!role[v] && topo.neighbors(v).empty()) {
      role[v] = 1;
      rp.ground.insert(std::upper_bound(rp.ground.begin(), rp.ground.end(), v), v);
    }
  for (int v = 0; v < nv; ++v)
    if (!role[v]) rp.rest.push_back(v);
  rp.orbit.resize(rp.num_c());
  for (int c = 0; c < rp.num_c(); ++c) rp.orbit[c] = {c};
  if (symmetric) {
    std::vector<int> index(nv, -1);
    for (int c = 0; c < rp.num_c(); ++c) index[rp.cand[c]] = c;
    for (int c = 0; c < rp.num_c(); ++c)
      for (const int w : options.symmetry->vertex_orbit(rp.cand[c]))
        if (w != rp.cand[c] && index[w] >= 0) rp.orbit[c].push_back(index[w]);
  }
  return role;
}

// The connected components; each needs an anchor candidate or a ground vertex.
void check_components(ReducedProblem& rp, const TriMesh& target, const Topology& topo, const std::vector<char>& role) {
  const int nv = rp.nv;
  rp.component = vertex_components(target, topo);
  const int ncomp = nv > 0 ? *std::max_element(rp.component.begin(), rp.component.end()) + 1 : 0;
  rp.comp_has_ground.assign(ncomp, 0);
  std::vector<char> comp_has_any(ncomp, 0);
  for (int v = 0; v < nv; ++v)
    if (role[v]) {
      comp_has_any[rp.component[v]] = 1;
      if (role[v] == 1) rp.comp_has_ground[rp.component[v]] = 1;
    }
  for (int v = 0; v < nv; ++v)
    if (!comp_has_any[rp.component[v]])
      throw InvalidInputError("MembraneSolver: the mesh component of vertex " + std::to_string(v) +
                              " has no anchor candidate and no ground vertex");
}

// The Schur complement on C: N eliminated through one factorization of
// K_NN (B, X0), then S, g and the energy matrices Q, q.
void eliminate_rest(ReducedProblem& rp, const MembraneOptions& options) {
  const int nv = rp.nv;
  const int nc = rp.num_c(), nn = rp.num_n();
  std::vector<int> idx(nv, -1);
  for (int i = 0; i < nn; ++i) idx[rp.rest[i]] = i;
  std::vector<int> cidx(nv, -1);
  for (int c = 0; c < nc; ++c) cidx[rp.cand[c]] = c;

  rp.TC = rp.T(rp.cand, Eigen::all);
  rp.TN = rp.T(rp.rest, Eigen::all);
  Eigen::MatrixX3d TG = rp.T(rp.ground, Eigen::all);
  std::vector<int> gidx(nv, -1);
  for (size_t k = 0; k < rp.ground.size(); ++k) gidx[rp.ground[k]] = static_cast<int>(k);

  // Blocks of K: K_NN sparse; K_NC, K_NG t_G, K_CC, K_CN, K_CG t_G.
  std::vector<Eigen::Triplet<double>> nn_trip;
  Eigen::MatrixXd KNC = Eigen::MatrixXd::Zero(nn, nc);
  Eigen::MatrixX3d KNG_tG = Eigen::MatrixX3d::Zero(nn, 3);
  Eigen::MatrixXd KCC = Eigen::MatrixXd::Zero(nc, nc);
  Eigen::SparseMatrix<double> KCN(nc, nn);
  std::vector<Eigen::Triplet<double>> cn_trip;
  Eigen::MatrixX3d KCG_tG = Eigen::MatrixX3d::Zero(nc, 3);
  for (int col = 0; col < nv; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(rp.model.K, col); it; ++it) {
      const int row = static_cast<int>(it.row());
      const double w = it.value();
      if (idx[row] >= 0) {
        if (idx[col] >= 0) nn_trip.emplace_back(idx[row], idx[col], w);
        else if (cidx[col] >= 0) KNC(idx[row], cidx[col]) = w;
        else if (gidx[col] >= 0) KNG_tG.row(idx[row]) += w * TG.row(gidx[col]);
      } else if (cidx[row] >= 0) {
        if (idx[col] >= 0) cn_trip.emplace_back(cidx[row], idx[col], w);
        else if (cidx[col] >= 0) KCC(cidx[row], cidx[col]) = w;
        else if (gidx[col] >= 0) KCG_tG.row(cidx[row]) += w * TG.row(gidx[col]);
      }
    }
  KCN.setFromTriplets(cn_trip.begin(), cn_trip.end());
  if (nn > 0) {
    Eigen::SparseMatrix<double> KNN(nn, nn);
    KNN.setFromTriplets(nn_trip.begin(), nn_trip.end());
    SpdSolver solver(options.backend);
    solver.compute(KNN);
    Eigen::MatrixXd rhs(nn, nc + 3);
    rhs.leftCols(nc) = -KNC;
    rhs.rightCols(3) = -KNG_tG;
    const Eigen::MatrixXd sol = solver.solve(rhs);
    rp.B = sol.leftCols(nc);
    rp.X0 = sol.rightCols(3);
  } else {
    rp.B.resize(0, nc);
    rp.X0.resize(0, 3);
  }
  rp.S = KCC + KCN * rp.B;
  rp.S = 0.5 * (rp.S + rp.S.transpose()).eval();  // symmetric up to round-off; make it exact
  rp.g = KCG_tG + KCN * rp.X0;
  rp.Q = Eigen::MatrixXd::Identity(nc, nc);
  if (nn > 0) rp.Q.selfadjointView<Eigen::Lower>().rankUpdate(rp.B.transpose());
  rp.Q = rp.Q.selfadjointView<Eigen::Lower>();
  rp.q = rp.TC;
  if (nn > 0) rp.q += rp.B.transpose() * (rp.TN - rp.X0);
  const Eigen::LLT<Eigen::MatrixXd> qf(rp.Q);  // Q >= I
  rp.QiS = qf.solve(rp.S);
  rp.Qiq = qf.solve(Eigen::MatrixXd(rp.q));
  rp.W = rp.S * rp.QiS;
  rp.W = 0.5 * (rp.W + rp.W.transpose()).eval();
  rp.w = rp.S * rp.Qiq + rp.g;
}

}  // namespace

void build_reduced(ReducedProblem& rp, const TriMesh& target, const Topology& topo, const Layout& layout,
                   std::vector<int> candidates, const MembraneOptions& options) {
  const auto t0 = Clock::now();
  set_targets(rp, target, topo, layout, options);
  const std::vector<char> role = assign_roles(rp, target, topo, std::move(candidates), options);
  check_components(rp, target, topo, role);
  eliminate_rest(rp, options);
  rp.setup_time_s = seconds_since(t0);
}

Eigen::MatrixX3d solve_subset(const ReducedProblem& rp, const std::vector<char>& sel) {
  std::vector<int> U;
  for (int c = 0; c < rp.num_c(); ++c)
    if (!sel[c]) U.push_back(c);
  if (U.empty()) return rp.Qiq;
  const Eigen::LLT<Eigen::MatrixXd> wuu(rp.W(U, U));
  if (wuu.info() != Eigen::Success)
    throw SolverError("solve_subset: the reduced membrane block is singular (a component without anchor?)");
  const Eigen::MatrixX3d mu = wuu.solve(Eigen::MatrixXd(rp.w(U, Eigen::all)));
  return rp.Qiq - rp.QiS(Eigen::all, U) * mu;
}

SubsetEquilibria subset_equilibria(const ReducedProblem& rp, const std::vector<char>& sel, const char* who) {
  const int nc = rp.num_c();
  SubsetEquilibria eq;
  for (int c = 0; c < nc; ++c) (sel[c] ? eq.P : eq.U).push_back(c);
  const std::vector<int>& P = eq.P;
  const std::vector<int>& U = eq.U;
  const int np = static_cast<int>(P.size()), nu = static_cast<int>(U.size());
  eq.e0 = Eigen::MatrixX3d::Zero(nc, 3);
  eq.E = Eigen::MatrixXd::Zero(nc, np);
  for (int k = 0; k < np; ++k) eq.E(P[k], k) = 1.0;
  if (nu > 0) {
    eq.suu.compute(rp.S(U, U));
    if (eq.suu.info() != Eigen::Success)
      throw SolverError(std::string(who) + ": the reduced membrane block is singular (a component without anchor?)");
    Eigen::MatrixXd rhs(nu, np + 3);
    if (np > 0) rhs.leftCols(np) = rp.S(U, P);
    rhs.rightCols(3) = rp.g(U, Eigen::all);
    const Eigen::MatrixXd R = eq.suu.solve(rhs);
    // Rows P of E are the identity, rows U are -R_P; e0 rows U are -R_g.
    eq.e0(U, Eigen::all) = -R.rightCols(3);
    if (np > 0) eq.E(U, Eigen::all) = -R.leftCols(np);
  }
  return eq;
}

SubsetSystem subset_system(const ReducedProblem& rp, const std::vector<char>& sel) {
  SubsetEquilibria eq = subset_equilibria(rp, sel, "subset_system");
  SubsetSystem sys;
  sys.E = std::move(eq.E);
  sys.e0 = std::move(eq.e0);
  const int np = static_cast<int>(eq.P.size());
  if (np == 0) return sys;
  const Eigen::MatrixXd QE = rp.Q * sys.E;
  sys.A = sys.E.transpose() * QE;
  sys.b = sys.E.transpose() * rp.q - QE.transpose() * sys.e0;
  return sys;
}

SubsetConstraints subset_constraints(const ReducedProblem& rp, const SubsetSystem& sys,
                                     const std::vector<int>& dropped) {
  SubsetConstraints out;
  const Eigen::MatrixXd Sr = rp.S(dropped, Eigen::all);  // |dropped| by #C
  out.Ct = Sr * sys.E;
  out.d = -(Sr * sys.e0 + rp.g(dropped, Eigen::all));
  return out;
}

Eigen::MatrixX3d solve_weighted(const ReducedProblem& rp, const SubsetSystem& sys, const EnergyWeights& w,
                                const SubsetConstraints* smaller) {
  if (sys.E.cols() == 0) return sys.e0;
  Eigen::MatrixXd A = sys.A;
  Eigen::MatrixX3d b = sys.b;
  if (!w.cand.empty()) {
    const Eigen::MatrixXd Ec = sys.E(w.cand, Eigen::all);
    const Eigen::MatrixX3d r = rp.TC(w.cand, Eigen::all) - sys.e0(w.cand, Eigen::all);
    const Eigen::Map<const Eigen::VectorXd> m(w.cand_m.data(), static_cast<Eigen::Index>(w.cand_m.size()));
    A.noalias() += Ec.transpose() * m.asDiagonal() * Ec;
    b.noalias() += Ec.transpose() * (m.asDiagonal() * r);
  }
  if (!w.rest.empty()) {
    const Eigen::MatrixXd Br = rp.B(w.rest, Eigen::all);
    const Eigen::MatrixXd BrE = Br * sys.E;
    const Eigen::MatrixX3d r = rp.TN(w.rest, Eigen::all) - rp.X0(w.rest, Eigen::all) - Br * sys.e0;
    const Eigen::Map<const Eigen::VectorXd> m(w.rest_m.data(), static_cast<Eigen::Index>(w.rest_m.size()));
    A.noalias() += BrE.transpose() * m.asDiagonal() * BrE;
    b.noalias() += BrE.transpose() * (m.asDiagonal() * r);
  }
  const Eigen::LLT<Eigen::MatrixXd> a(A);
  if (a.info() != Eigen::Success) throw SolverError("solve_weighted: the anchor system is not positive definite");
  Eigen::MatrixXd x = a.solve(Eigen::MatrixXd(b));
  if (smaller && smaller->Ct.rows() > 0) {
    // min 1/2 x^T A x - b^T x subject to Ct x = d: A x = b - Ct^T l with
    // (Ct A^-1 Ct^T) l = Ct A^-1 b - d.
    const Eigen::MatrixXd Z = a.solve(Eigen::MatrixXd(smaller->Ct.transpose()));
    const Eigen::LLT<Eigen::MatrixXd> m(smaller->Ct * Z);
    if (m.info() != Eigen::Success)
      throw SolverError(
          "solve_weighted: the membrane candidates' equations are dependent (a component without anchor?)");
    x -= Z * m.solve(Eigen::MatrixXd(smaller->Ct * x - smaller->d));
  }
  return sys.E * x + sys.e0;
}

Eigen::MatrixX3d times_columns(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::MatrixX3d& x) {
  Eigen::MatrixX3d out(M.rows(), 3);
  for (int k = 0; k < 3; ++k) out.col(k).noalias() = M * x.col(k);
  return out;
}

Eigen::MatrixX3d membrane_positions(const ReducedProblem& rp, const Eigen::MatrixX3d& xC) {
  return times_columns(rp.B, xC) + rp.X0;
}

Eigen::VectorXd all_deviations(const ReducedProblem& rp, const Eigen::MatrixX3d& xC) {
  Eigen::VectorXd dev = Eigen::VectorXd::Zero(rp.nv);
  if (rp.num_n() > 0) {
    const Eigen::MatrixX3d XN = membrane_positions(rp, xC);
    for (int i = 0; i < rp.num_n(); ++i) dev[rp.rest[i]] = (XN.row(i) - rp.TN.row(i)).norm();
  }
  for (int c = 0; c < rp.num_c(); ++c) dev[rp.cand[c]] = (xC.row(c) - rp.TC.row(c)).norm();
  return dev;
}

MembraneResult make_result(const ReducedProblem& rp, const std::vector<char>& sel, const Eigen::MatrixX3d& xC,
                           const MembraneOptions& options) {
  MembraneResult res;
  Eigen::MatrixX3d X = rp.T;  // ground stays at target
  if (rp.num_n() > 0) X(rp.rest, Eigen::all) = membrane_positions(rp, xC);
  if (rp.num_c() > 0) X(rp.cand, Eigen::all) = xC;
  res.positions = (X * rp.diag).rowwise() + rp.origin;
  for (int v : rp.ground) res.positions.row(v) = rp.V_mesh.row(v);  // exactly, not through the scaling
  bool symmetric_set = options.symmetry && !options.symmetry->empty() && rp.orbit.size() == rp.cand.size();
  for (int c = 0; c < rp.num_c() && symmetric_set; ++c)
    for (const int o : rp.orbit[c]) symmetric_set = symmetric_set && sel[o] == sel[c];
  if (symmetric_set) {
    // A symmetric anchor set: the mean of a solution and its mirror images is
    // a solution too (the equations are linear and the same under the
    // group, the deviation balls convex), and it is exactly symmetric. The
    // exact solver's positions are any feasible point, the fast solver's
    // symmetric up to round-off.
    res.positions = options.symmetry->symmetrize(res.positions);
    for (int v : rp.ground) res.positions.row(v) = rp.V_mesh.row(v);
    X = (res.positions.rowwise() - rp.origin) / rp.diag;
  }

  // Deviations from the returned positions, as a caller would measure them.
  Eigen::VectorXd dev(rp.nv);
  for (int v = 0; v < rp.nv; ++v) dev[v] = (res.positions.row(v) - rp.V_mesh.row(v)).norm() / rp.diag;
  res.max_deviation = rp.nv > 0 ? dev.maxCoeff() : 0.0;
  res.mean_deviation = rp.nv > 0 ? dev.mean() : 0.0;
  res.patch_max_deviation.assign(rp.num_patches, 0.0);
  for (int f = 0; f < rp.F.rows(); ++f) {
    const int p = rp.face_patch.size() ? rp.face_patch[f] : -1;
    if (p < 0 || p >= rp.num_patches) continue;
    for (int k = 0; k < 3; ++k) res.patch_max_deviation[p] = std::max(res.patch_max_deviation[p], dev[rp.F(f, k)]);
  }

  std::vector<char> is_anchor(rp.nv, 0);
  for (int v : rp.ground) {
    is_anchor[v] = 1;
    res.anchors.push_back(
        {v, res.positions.row(v).transpose(), rp.on_fixed_loop[v] ? AnchorKind::Edge : AnchorKind::Fixed, Vec3::Zero()});
  }
  for (int c = 0; c < rp.num_c(); ++c)
    if (sel[c]) {
      const int v = rp.cand[c];
      is_anchor[v] = 1;
      res.anchors.push_back(
          {v, res.positions.row(v).transpose(), rp.is_mast[v] ? AnchorKind::Mast : AnchorKind::Free, Vec3::Zero()});
    }
  for (auto& a : res.anchors) a.force = membrane_force(rp.model, res.positions, a.vertex);
  res.residual = equilibrium_residual(rp.model, X, is_anchor, rp.mean_edge);
  res.objective = dev.squaredNorm() + options.w_anchor * static_cast<double>(res.num_anchors());
  res.feasible = res.max_deviation <= options.delta_max;
  res.num_candidates = rp.num_c();
  return res;
}

}  // namespace velum::detail
