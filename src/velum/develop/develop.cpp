#include "velum/develop/develop.hpp"

#include <algorithm>
#include <unordered_map>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/parallel.hpp"
#include "velum/develop/distortion.hpp"
#include "velum/develop/patches.hpp"
#include "velum/physics/shell.hpp"

namespace velum {

namespace {

// #F by 6 rest corners of every face: its corners in its patch's flat map,
// or the face laid flat as it is in X when the patch has no usable map (it
// then keeps its shape in the relaxation).
Eigen::MatrixXd flat_rest(const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F, const std::vector<PatchSubmesh>& subs,
                          const std::vector<FlattenResult>& flat) {
  Eigen::MatrixXd rest = isometric_rest(X, F);
  for (size_t p = 0; p < subs.size(); ++p) {
    const FlattenResult& fr = flat[p];
    if (!fr.disk || !fr.locally_injective || fr.uv.rows() != static_cast<int>(subs[p].vertices.size())) continue;
    for (int lf = 0; lf < subs[p].F.rows(); ++lf)
      for (int k = 0; k < 3; ++k) {
        rest(subs[p].faces[lf], 2 * k) = fr.uv(subs[p].F(lf, k), 0);
        rest(subs[p].faces[lf], 2 * k + 1) = fr.uv(subs[p].F(lf, k), 1);
      }
  }
  return rest;
}

}  // namespace

namespace {

/// Replaces the pattern of every patch that is the image of a lower-numbered
/// patch (under some element) by that patch's pattern, reflected for a
/// reflection (u -> -u; the image faces have reversed corners, so the
/// orientation stays positive). Returns per patch (index of subs it copies,
/// reflected) or (-1, false). Patches whose vertices do not map one to one
/// (an asymmetric layout) keep their own pattern.
std::vector<std::pair<int, bool>> mirror_patterns(const std::vector<PatchSubmesh>& subs, const Eigen::VectorXi& face_patch,
                                                  const SymmetryGroup& group, std::vector<FlattenResult>& flat) {
  const int np = static_cast<int>(subs.size());
  std::vector<int> index_of_id;
  for (int p = 0; p < np; ++p) {
    if (subs[p].id >= static_cast<int>(index_of_id.size())) index_of_id.resize(subs[p].id + 1, -1);
    index_of_id[subs[p].id] = p;
  }
  std::vector<std::pair<int, bool>> image(np, {-1, false});
  for (int p = 0; p < np; ++p) {
    if (image[p].first >= 0 || subs[p].faces.empty() || flat[p].uv.rows() != static_cast<int>(subs[p].vertices.size()))
      continue;
    std::unordered_map<int, int> local;  // global vertex of p -> local index
    for (size_t i = 0; i < subs[p].vertices.size(); ++i) local[subs[p].vertices[i]] = static_cast<int>(i);
    for (const auto& g : group.elements) {
      const int id = face_patch[g.face[subs[p].faces[0]]];
      const int q = id >= 0 && id < static_cast<int>(index_of_id.size()) ? index_of_id[id] : -1;
      if (q <= p || image[q].first >= 0 || subs[q].vertices.size() != subs[p].vertices.size()) continue;
      Eigen::MatrixX2d uv(subs[q].vertices.size(), 2);
      bool ok = true;
      for (size_t i = 0; i < subs[q].vertices.size() && ok; ++i) {
        const auto it = local.find(g.vertex[subs[q].vertices[i]]);
        ok = it != local.end();
        if (ok) uv.row(i) = flat[p].uv.row(it->second);
      }
      if (!ok) continue;
      if (g.reflection()) uv.col(0) = -uv.col(0);
      FlattenResult copy = flat[p];  // same stretch, flips and verdict: the 3D patches are congruent
      copy.uv = std::move(uv);
      flat[q] = std::move(copy);
      image[q] = {p, g.reflection()};
    }
  }
  return image;
}

}  // namespace

DevelopResult develop(const TriMesh& membrane, const Topology& topo, const Eigen::VectorXi& face_patch,
                      const std::vector<int>& fixed_vertices, const DevelopOptions& opt, const ProgressFn& progress) {
  const int nv = membrane.num_vertices(), nf = membrane.num_faces();
  if (topo.num_vertices != nv || topo.num_faces != nf)
    throw InvalidInputError("develop: the topology (" + std::to_string(topo.num_vertices) + " vertices, " +
                            std::to_string(topo.num_faces) + " faces) does not match the membrane (" +
                            std::to_string(nv) + ", " + std::to_string(nf) + ")");
  for (int v : fixed_vertices)
    if (v < 0 || v >= nv) throw InvalidInputError("develop: fixed vertex " + std::to_string(v) + " is out of range");
  if (opt.smoothness_target.rows() > 0 && opt.smoothness_target.rows() != nv)
    throw InvalidInputError("develop: smoothness_target has " + std::to_string(opt.smoothness_target.rows()) +
                            " rows for " + std::to_string(nv) + " vertices");
  if (!(opt.bending_length >= 0)) throw InvalidInputError("develop: bending_length must be >= 0");
  const bool tethered = opt.tether_radius > 0 && opt.tether_centres.rows() > 0;
  if (!(opt.tether_radius >= 0)) throw InvalidInputError("develop: tether_radius must be >= 0");
  if (tethered && opt.tether_centres.rows() != nv)
    throw InvalidInputError("develop: tether_centres has " + std::to_string(opt.tether_centres.rows()) +
                            " rows for " + std::to_string(nv) + " vertices");
  const std::vector<PatchSubmesh> subs = extract_patches(membrane.F, nv, face_patch);
  const int np = static_cast<int>(subs.size());

  DevelopResult res;
  res.diagonal = bbox_diagonal(membrane.V);
  if (opt.initial_positions.rows() > 0 && opt.initial_positions.rows() != nv)
    throw InvalidInputError("develop: initial_positions has " + std::to_string(opt.initial_positions.rows()) +
                            " rows for " + std::to_string(nv) + " vertices");
  Eigen::MatrixX3d X = opt.initial_positions.rows() > 0 ? opt.initial_positions : membrane.V;
  for (int v : fixed_vertices) X.row(v) = membrane.V.row(v);
  const bool symmetric = opt.symmetry && !opt.symmetry->empty();
  if (symmetric) {
    for (const auto& g : opt.symmetry->elements)
      if (static_cast<int>(g.vertex.size()) != nv || static_cast<int>(g.face.size()) != nf)
        throw InvalidInputError("develop: the symmetry maps do not fit the membrane");
    X = opt.symmetry->symmetrize(X);
  }

  FlattenOptions first;
  first.arap_iterations = opt.arap_iterations;
  first.arap_tolerance = opt.arap_tolerance;
  FlattenOptions warm = first;
  warm.arap_iterations = opt.rearap_iterations;

  // Per-patch flattening in parallel; each patch is computed the same way
  // whatever the thread count, so the result does not depend on it.
  std::vector<FlattenResult> flat(np);
  auto flatten_all = [&](bool warm_start) {
    parallel_for(np, opt.threads, [&](int p) {
      const Eigen::MatrixX3d P = subs[p].positions(X);
      if (warm_start && flat[p].uv.rows() == P.rows())
        flat[p] = flatten_patch(P, subs[p].F, flat[p].uv, warm);
      else if (!warm_start)
        flat[p] = flatten_patch(P, subs[p].F, first);
    });
  };
  auto within = [&](int p) {
    return flat[p].disk && flat[p].locally_injective &&
           within_stretch_limit(flat[p].distortion, opt.max_avg_stretch, opt.max_max_stretch);
  };

  flatten_all(false);
  std::vector<int> met(np, -1);
  for (int p = 0; p < np; ++p)
    if (within(p)) met[p] = 0;
  res.patches.resize(np);
  for (int p = 0; p < np; ++p) {
    res.patches[p].avg_d_initial = flat[p].distortion.avg_d;
    res.patches[p].max_d_initial = flat[p].distortion.max_d;
  }

  const Eigen::MatrixX3d& smooth_ref = opt.smoothness_target.rows() > 0 ? opt.smoothness_target : membrane.V;
  SmoothnessOptions smooth_opt = opt.smoothness;
  smooth_opt.exempt_vertices.insert(smooth_opt.exempt_vertices.end(), fixed_vertices.begin(), fixed_vertices.end());
  // The shell that relaxes the welded membrane: anchors fixed, bending
  // measured from the membrane, tethered (physics/shell.hpp).
  ShellModel shell;
  shell.F = membrane.F;
  shell.fixed = fixed_vertices;
  ShellOptions so;
  so.max_iterations = opt.shell_iterations;
  so.bending_weight = std::pow(opt.bending_length * res.diagonal, 2);
  // Bending per vertex: L^T diag(scale / A) L with L, A of the membrane; the
  // scale of a patch's vertices grows (x bending_growth per round, up to
  // max_bending_scale) while that patch creases, so a patch stiffens only
  // where it needs to.
  Eigen::SparseMatrix<double> lap;
  Eigen::VectorXd area;
  Eigen::VectorXd patch_scale = Eigen::VectorXd::Ones(np);
  auto assemble_bending = [&]() {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(nv);
    for (int p = 0; p < np; ++p)
      for (int g : subs[p].vertices) w(g) = std::max(w(g), patch_scale(p));
    shell.bending = lap.transpose() * w.cwiseQuotient(area).asDiagonal() * lap;
  };
  if (so.bending_weight > 0) {
    lap = cotan_laplacian(membrane.V, membrane.F, &area);
    assemble_bending();
    shell.bending_reference = membrane.V;
  }
  // The bending reference follows the relaxed surface above the smoothing
  // length: reference = membrane + (M - t^2 L)^-1 M (X - membrane), an
  // implicit diffusion of the displacement (L, M of the membrane).
  SpdSolver smoother(SolverBackend::Cholmod);
  const bool follow = so.bending_weight > 0 && opt.bending_smoothing > 0;
  if (follow) {
    const double t2 = std::pow(opt.bending_smoothing * res.diagonal, 2);
    Eigen::SparseMatrix<double> A = -t2 * lap;
    A += Eigen::SparseMatrix<double>(area.asDiagonal());
    smoother.compute(A);
  }
  if (tethered) {
    shell.tether_centres = opt.tether_centres;
    shell.tether_radius = opt.tether_radius;
  }

  // How far the patches still are from the limits (0 when all are within).
  auto excess = [&]() {
    double e = 0;
    for (int p = 0; p < np; ++p) {
      if (!flat[p].disk || flat[p].uv.rows() == 0) continue;
      e += std::max(0.0, flat[p].distortion.avg_d / (100.0 * opt.max_avg_stretch) - 1) +
           std::max(0.0, flat[p].distortion.max_d / (100.0 * opt.max_max_stretch) - 1);
    }
    return e;
  };
  std::vector<double> excess_history{excess()};

  for (int round = 1; round <= opt.max_iterations; ++round) {
    // Patches beyond the stretch limits, or within them but creased, need
    // another round; a creased patch's bending is stiffened first.
    const SmoothnessResult sm = measure_smoothness(X, smooth_ref, membrane.F, topo, face_patch, smooth_opt,
                                                   membrane.V);
    bool pending = false, stiffened = false;
    for (int p = 0; p < np; ++p) {
      if (!flat[p].disk || flat[p].uv.rows() == 0) continue;
      const bool creased = subs[p].id < static_cast<int>(sm.patches.size()) && !sm.patches[subs[p].id].smooth;
      if (creased && so.bending_weight > 0 && patch_scale(p) < opt.max_bending_scale) {
        patch_scale(p) = std::min(opt.max_bending_scale, patch_scale(p) * opt.bending_growth);
        stiffened = true;
      }
      pending = pending || !within(p) || (creased && stiffened);
    }
    if (!pending) break;
    if (stiffened) assemble_bending();
    shell.rest = flat_rest(X, membrane.F, subs, flat);
    if (follow)
      shell.bending_reference =
          membrane.V + Eigen::MatrixX3d(smoother.solve(area.asDiagonal() * (X - membrane.V)));
    ShellResult sr;
    try {
      sr = solve_shell(shell, X, so);
    } catch (const SolverError& e) {
      // A numerical failure of the relaxation ends the loop on the last good
      // state; the patches keep their verdicts, the reason is reported.
      res.solver_failure = e.what();
      break;
    }
    X = symmetric ? opt.symmetry->symmetrize(sr.X) : sr.X;
    res.shell_iterations += sr.iterations;
    flatten_all(true);
    res.iterations = round;
    double worst = 0;
    for (int p = 0; p < np; ++p) {
      if (met[p] < 0 && within(p)) met[p] = round;
      worst = std::max(worst, flat[p].distortion.max_d);
    }
    if (progress)
      progress("develop", double(round) / opt.max_iterations,
               "round " + std::to_string(round) + ": max D " + std::to_string(worst) + "%");
    excess_history.push_back(excess());
    const int k = opt.stall_rounds;
    if (k > 0 && round >= k && excess_history[round] > 0) {
      const double now = excess_history[round], before = excess_history[round - k];
      const double rate = (before - now) / k;  // per round
      const int left = opt.max_iterations - round;
      if (now > (1 - opt.stall_improvement) * before || (opt.stall_reach > 0 && now > opt.stall_reach * rate * left)) {
        res.stalled = true;
        break;
      }
    }
  }

  std::vector<std::pair<int, bool>> image_of(np, {-1, false});
  if (symmetric) image_of = mirror_patterns(subs, face_patch, *opt.symmetry, flat);

  // Final statistics.
  res.V = X;
  res.smoothness = measure_smoothness(X, smooth_ref, membrane.F, topo, face_patch, smooth_opt, membrane.V);
  const double diag = res.diagonal > 0 ? res.diagonal : 1.0;
  Eigen::VectorXd disp = (X - membrane.V).rowwise().norm() * (100.0 / diag);
  res.max_displacement = nv > 0 ? disp.maxCoeff() : 0;
  res.mean_displacement = nv > 0 ? disp.mean() : 0;
  double s0 = 0, s1 = 0, m0 = 0, m1 = 0;
  long counted = 0;
  res.converged = true;
  for (int p = 0; p < np; ++p) {
    PatchMap& pm = res.patches[p];
    const FlattenResult& fr = flat[p];
    pm.id = subs[p].id;
    pm.vertices = subs[p].vertices;
    pm.faces = subs[p].faces;
    pm.F = subs[p].F;
    pm.uv = fr.uv;
    pm.disk = fr.disk;
    pm.bijective = fr.bijective;
    pm.flipped = fr.flipped;
    pm.boundary_crossings = fr.boundary_crossings;
    pm.message = fr.message;
    pm.within_limit = within(p);
    if (pm.id >= 0 && pm.id < static_cast<int>(res.smoothness.patches.size()))
      pm.smoothness = res.smoothness.patches[pm.id];
    pm.iterations = met[p] >= 0 ? met[p] : res.iterations;
    pm.mirror_of = image_of[p].first >= 0 ? subs[image_of[p].first].id : -1;
    pm.mirrored = image_of[p].second;
    const Eigen::MatrixX3d P = subs[p].positions(X);
    for (int f = 0; f < pm.F.rows(); ++f)
      pm.area_3d += 0.5 * (P.row(pm.F(f, 1)) - P.row(pm.F(f, 0))).cross(P.row(pm.F(f, 2)) - P.row(pm.F(f, 0))).norm();
    if (fr.disk && fr.uv.rows() == P.rows()) {
      const DistortionResult d = distortion(P, pm.F, fr.uv);
      pm.avg_d = d.avg_d;
      pm.max_d = d.max_d;
      pm.avg_d_area_weighted = d.avg_d_area_weighted;
      pm.area_2d = signed_areas(fr.uv, pm.F).sum();
      const double nfp = static_cast<double>(pm.F.rows());
      s0 += pm.avg_d_initial * nfp;
      s1 += pm.avg_d * nfp;
      m0 = std::max(m0, pm.max_d_initial);
      m1 = std::max(m1, pm.max_d);
      counted += pm.F.rows();
    }
    for (int g : pm.vertices) {
      pm.max_displacement = std::max(pm.max_displacement, disp(g));
      pm.mean_displacement += disp(g);
    }
    if (!pm.vertices.empty()) pm.mean_displacement /= static_cast<double>(pm.vertices.size());
    res.converged = res.converged && pm.bijective && pm.within_limit && pm.smoothness.smooth;
  }
  if (counted > 0) {
    res.avg_d_initial = s0 / counted;
    res.avg_d = s1 / counted;
  }
  res.max_d_initial = m0;
  res.max_d = m1;
  return res;
}

}  // namespace velum
