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

void check_input(const TriMesh& membrane, const Topology& topo, const std::vector<int>& fixed_vertices,
                 const DevelopOptions& opt) {
  const int nv = membrane.num_vertices(), nf = membrane.num_faces();
  if (topo.num_vertices != nv || topo.num_faces != nf)
    throw InvalidInputError("develop: the topology (" + std::to_string(topo.num_vertices) + " vertices, " +
                            std::to_string(topo.num_faces) + " faces) does not match the membrane (" +
                            std::to_string(nv) + ", " + std::to_string(nf) + ")");
  for (int v : fixed_vertices)
    if (v < 0 || v >= nv) throw InvalidInputError("develop: fixed vertex " + std::to_string(v) + " is out of range");
  auto rows = [&](const Eigen::MatrixX3d& M, const char* name) {
    if (M.rows() > 0 && M.rows() != nv)
      throw InvalidInputError(std::string("develop: ") + name + " has " + std::to_string(M.rows()) + " rows for " +
                              std::to_string(nv) + " vertices");
  };
  rows(opt.smoothness_target, "smoothness_target");
  if (!(opt.bending_length >= 0)) throw InvalidInputError("develop: bending_length must be >= 0");
  if (!(opt.tether_radius >= 0)) throw InvalidInputError("develop: tether_radius must be >= 0");
  if (opt.tether_radius > 0) rows(opt.tether_centres, "tether_centres");
  rows(opt.initial_positions, "initial_positions");
  if (opt.symmetry && !opt.symmetry->empty())
    for (const auto& g : opt.symmetry->elements)
      if (static_cast<int>(g.vertex.size()) != nv || static_cast<int>(g.face.size()) != nf)
        throw InvalidInputError("develop: the symmetry maps do not fit the membrane");
}

// The developability loop (develop.hpp): flatten every patch, relax the
// welded membrane towards the flat patterns with a tethered shell, repeat.
class Developer {
public:
  Developer(const TriMesh& membrane, const Topology& topo, const Eigen::VectorXi& face_patch,
            const std::vector<int>& fixed_vertices, const DevelopOptions& opt, const ProgressFn& progress)
      : membrane_(membrane),
        topo_(topo),
        face_patch_(face_patch),
        opt_(opt),
        progress_(progress),
        subs_(extract_patches(membrane.F, membrane.num_vertices(), face_patch)),
        np_(static_cast<int>(subs_.size())),
        symmetric_(opt.symmetry && !opt.symmetry->empty()),
        flat_(np_),
        met_(np_, -1),
        smooth_ref_(opt.smoothness_target.rows() > 0 ? opt.smoothness_target : membrane.V),
        smooth_opt_(opt.smoothness) {
    res_.diagonal = bbox_diagonal(membrane.V);
    X_ = opt.initial_positions.rows() > 0 ? opt.initial_positions : membrane.V;
    // A start from elsewhere (another layout's relaxation) may begin within
    // the tether like every round after it: a vertex beyond it pulled back.
    if (opt.start_within_tether && opt.initial_positions.rows() > 0 && opt.tether_radius > 0 &&
        opt.tether_centres.rows() == X_.rows())
      for (int v = 0; v < X_.rows(); ++v) {
        const Eigen::RowVector3d d = X_.row(v) - opt.tether_centres.row(v);
        const double n = d.norm();
        if (n > opt.tether_radius) X_.row(v) = opt.tether_centres.row(v) + d * (opt.tether_radius / n);
      }
    for (int v : fixed_vertices) X_.row(v) = membrane.V.row(v);
    if (symmetric_) X_ = opt.symmetry->symmetrize(X_);
    first_.arap_iterations = opt.arap_iterations;
    first_.arap_tolerance = opt.arap_tolerance;
    warm_ = first_;
    warm_.arap_iterations = opt.rearap_iterations;
    smooth_opt_.exempt_vertices.insert(smooth_opt_.exempt_vertices.end(), fixed_vertices.begin(),
                                       fixed_vertices.end());
    make_shell(fixed_vertices);
  }

  DevelopResult run() {
    flatten_all(false);
    res_.patches.resize(np_);
    for (int p = 0; p < np_; ++p) {
      if (within(p)) met_[p] = 0;
      res_.patches[p].avg_d_initial = flat_[p].distortion.avg_d;
      res_.patches[p].max_d_initial = flat_[p].distortion.max_d;
    }
    excess_history_.push_back(excess());
    for (int round = 1; round <= opt_.max_iterations; ++round)
      if (!relax(round)) break;
    finish();
    return std::move(res_);
  }

private:
  // Per-patch flattening in parallel; each patch is computed the same way
  // whatever the thread count, so the result does not depend on it.
  void flatten_all(bool warm_start) {
    parallel_for(np_, opt_.threads, [&](int p) {
      const Eigen::MatrixX3d P = subs_[p].positions(X_);
      if (warm_start && flat_[p].uv.rows() == P.rows())
        flat_[p] = flatten_patch(P, subs_[p].F, flat_[p].uv, warm_);
      else if (!warm_start)
        flat_[p] = flatten_patch(P, subs_[p].F, first_);
    });
  }

  bool within(int p) const {
    return flat_[p].disk && flat_[p].locally_injective &&
           within_stretch_limit(flat_[p].distortion, opt_.max_avg_stretch, opt_.max_max_stretch);
  }

  // How far the patches still are from the limits (0 when all are within).
  double excess() const {
    double e = 0;
    for (int p = 0; p < np_; ++p) {
      if (!flat_[p].disk || flat_[p].uv.rows() == 0) continue;
      e += std::max(0.0, flat_[p].distortion.avg_d / (100.0 * opt_.max_avg_stretch) - 1) +
           std::max(0.0, flat_[p].distortion.max_d / (100.0 * opt_.max_max_stretch) - 1);
    }
    return e;
  }

  // The shell that relaxes the welded membrane: anchors fixed, bending
  // measured from the membrane, tethered (physics/shell.hpp).
  void make_shell(const std::vector<int>& fixed_vertices) {
    shell_.F = membrane_.F;
    shell_.fixed = fixed_vertices;
    so_.max_iterations = opt_.shell_iterations;
    so_.threads = opt_.threads;
    so_.bending_weight = std::pow(opt_.bending_length * res_.diagonal, 2);
    patch_scale_ = Eigen::VectorXd::Ones(np_);
    if (so_.bending_weight > 0) {
      lap_ = cotan_laplacian(membrane_.V, membrane_.F, &area_);
      assemble_bending();
      shell_.bending_reference = membrane_.V;
    }
    // The bending reference follows the relaxed surface above the smoothing
    // length: reference = membrane + (M - t^2 L)^-1 M (X - membrane), an
    // implicit diffusion of the displacement (L, M of the membrane).
    follow_ = so_.bending_weight > 0 && opt_.bending_smoothing > 0;
    if (follow_) {
      const double t2 = std::pow(opt_.bending_smoothing * res_.diagonal, 2);
      Eigen::SparseMatrix<double> A = -t2 * lap_;
      A += Eigen::SparseMatrix<double>(area_.asDiagonal());
      smoother_.compute(A);
    }
    if (opt_.tether_radius > 0 && opt_.tether_centres.rows() > 0) {
      shell_.tether_centres = opt_.tether_centres;
      shell_.tether_radius = opt_.tether_radius;
    }
  }

  // Bending per vertex: L^T diag(scale / A) L with L, A of the membrane; the
  // scale of a patch's vertices grows (x bending_growth per round, up to
  // max_bending_scale) while that patch creases, so a patch stiffens only
  // where it needs to.
  void assemble_bending() {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(membrane_.num_vertices());
    for (int p = 0; p < np_; ++p)
      for (int g : subs_[p].vertices) w(g) = std::max(w(g), patch_scale_(p));
    shell_.bending = lap_.transpose() * w.cwiseQuotient(area_).asDiagonal() * lap_;
  }

  // One round; false when the loop ends (all patches within the limits and
  // smooth, a solver failure, or a stall).
  bool relax(int round) {
    // Patches beyond the stretch limits, or within them but creased, need
    // another round; a creased patch's bending is stiffened first.
    const SmoothnessResult sm =
        measure_smoothness(X_, smooth_ref_, membrane_.F, topo_, face_patch_, smooth_opt_, membrane_.V);
    bool pending = false, stiffened = false;
    for (int p = 0; p < np_; ++p) {
      if (!flat_[p].disk || flat_[p].uv.rows() == 0) continue;
      const bool creased = subs_[p].id < static_cast<int>(sm.patches.size()) && !sm.patches[subs_[p].id].smooth;
      if (creased && so_.bending_weight > 0 && patch_scale_(p) < opt_.max_bending_scale) {
        patch_scale_(p) = std::min(opt_.max_bending_scale, patch_scale_(p) * opt_.bending_growth);
        stiffened = true;
      }
      pending = pending || !within(p) || (creased && stiffened);
    }
    if (!pending) return false;
    if (stiffened) assemble_bending();
    shell_.rest = flat_rest(X_, membrane_.F, subs_, flat_);
    if (follow_)
      shell_.bending_reference =
          membrane_.V + Eigen::MatrixX3d(smoother_.solve(area_.asDiagonal() * (X_ - membrane_.V)));
    ShellResult sr;
    try {
      sr = solve_shell(shell_, X_, so_, &shell_factor_);
    } catch (const SolverError& e) {
      // A numerical failure of the relaxation ends the loop on the last good
      // state; the patches keep their verdicts, the reason is reported.
      res_.solver_failure = e.what();
      return false;
    }
    X_ = symmetric_ ? opt_.symmetry->symmetrize(sr.X) : sr.X;
    res_.shell_iterations += sr.iterations;
    flatten_all(true);
    res_.iterations = round;
    double worst = 0;
    for (int p = 0; p < np_; ++p) {
      if (met_[p] < 0 && within(p)) met_[p] = round;
      worst = std::max(worst, flat_[p].distortion.max_d);
    }
    if (progress_)
      progress_("develop", double(round) / opt_.max_iterations,
                "round " + std::to_string(round) + ": max D " + std::to_string(worst) + "%");
    excess_history_.push_back(excess());
    return !stalled(round);
  }

  // Stalled: the excess over the limits fell by less than stall_improvement
  // over stall_rounds rounds, or cannot reach 0 at that rate in the rounds left.
  bool stalled(int round) {
    const int k = opt_.stall_rounds;
    if (k <= 0 || round < k || excess_history_[round] <= 0) return false;
    const double now = excess_history_[round], before = excess_history_[round - k];
    const double rate = (before - now) / k;  // per round
    const int left = opt_.max_iterations - round;
    res_.stalled =
        now > (1 - opt_.stall_improvement) * before || (opt_.stall_reach > 0 && now > opt_.stall_reach * rate * left);
    return res_.stalled;
  }

  // The final statistics, per patch and overall.
  void finish() {
    std::vector<std::pair<int, bool>> image_of(np_, {-1, false});
    if (symmetric_) image_of = mirror_patterns(subs_, face_patch_, *opt_.symmetry, flat_);
    const int nv = membrane_.num_vertices();
    res_.V = X_;
    res_.smoothness = measure_smoothness(X_, smooth_ref_, membrane_.F, topo_, face_patch_, smooth_opt_, membrane_.V);
    const double diag = res_.diagonal > 0 ? res_.diagonal : 1.0;
    const Eigen::VectorXd disp = (X_ - membrane_.V).rowwise().norm() * (100.0 / diag);
    res_.max_displacement = nv > 0 ? disp.maxCoeff() : 0;
    res_.mean_displacement = nv > 0 ? disp.mean() : 0;
    double s0 = 0, s1 = 0, m0 = 0, m1 = 0;
    long counted = 0;
    res_.converged = true;
    for (int p = 0; p < np_; ++p) {
      PatchMap& pm = res_.patches[p];
      fill_patch_map(p, image_of[p], disp, pm);
      if (flat_[p].disk && flat_[p].uv.rows() == static_cast<int>(pm.vertices.size())) {
        const double nfp = static_cast<double>(pm.F.rows());
        s0 += pm.avg_d_initial * nfp;
        s1 += pm.avg_d * nfp;
        m0 = std::max(m0, pm.max_d_initial);
        m1 = std::max(m1, pm.max_d);
        counted += pm.F.rows();
      }
      res_.converged = res_.converged && pm.bijective && pm.within_limit && pm.smoothness.smooth;
    }
    if (counted > 0) {
      res_.avg_d_initial = s0 / counted;
      res_.avg_d = s1 / counted;
    }
    res_.max_d_initial = m0;
    res_.max_d = m1;
  }

  // Patch p's map, verdicts and measures (image: the patch whose pattern it
  // copies, reflected; disp: per-vertex displacement in % of the diagonal).
  void fill_patch_map(int p, std::pair<int, bool> image, const Eigen::VectorXd& disp, PatchMap& pm) const {
    const FlattenResult& fr = flat_[p];
    pm.id = subs_[p].id;
    pm.vertices = subs_[p].vertices;
    pm.faces = subs_[p].faces;
    pm.F = subs_[p].F;
    pm.uv = fr.uv;
    pm.disk = fr.disk;
    pm.bijective = fr.bijective;
    pm.flipped = fr.flipped;
    pm.boundary_crossings = fr.boundary_crossings;
    pm.message = fr.message;
    pm.within_limit = within(p);
    if (pm.id >= 0 && pm.id < static_cast<int>(res_.smoothness.patches.size()))
      pm.smoothness = res_.smoothness.patches[pm.id];
    pm.iterations = met_[p] >= 0 ? met_[p] : res_.iterations;
    pm.mirror_of = image.first >= 0 ? subs_[image.first].id : -1;
    pm.mirrored = image.second;
    const Eigen::MatrixX3d P = subs_[p].positions(X_);
    for (int f = 0; f < pm.F.rows(); ++f)
      pm.area_3d += 0.5 * (P.row(pm.F(f, 1)) - P.row(pm.F(f, 0))).cross(P.row(pm.F(f, 2)) - P.row(pm.F(f, 0))).norm();
    if (fr.disk && fr.uv.rows() == P.rows()) {
      const DistortionResult d = distortion(P, pm.F, fr.uv);
      pm.avg_d = d.avg_d;
      pm.max_d = d.max_d;
      pm.avg_d_area_weighted = d.avg_d_area_weighted;
      pm.area_2d = signed_areas(fr.uv, pm.F).sum();
    }
    for (int g : pm.vertices) {
      pm.max_displacement = std::max(pm.max_displacement, disp(g));
      pm.mean_displacement += disp(g);
    }
    if (!pm.vertices.empty()) pm.mean_displacement /= static_cast<double>(pm.vertices.size());
  }

  const TriMesh& membrane_;
  const Topology& topo_;
  const Eigen::VectorXi& face_patch_;
  const DevelopOptions& opt_;
  const ProgressFn& progress_;
  const std::vector<PatchSubmesh> subs_;
  const int np_;
  const bool symmetric_;
  DevelopResult res_;
  Eigen::MatrixX3d X_;               ///< the relaxed membrane
  FlattenOptions first_, warm_;      ///< the first flattening, and the warm-started ones
  std::vector<FlattenResult> flat_;  ///< per patch
  std::vector<int> met_;             ///< per patch: the round it came within the limits, -1 not yet
  const Eigen::MatrixX3d& smooth_ref_;
  SmoothnessOptions smooth_opt_;
  ShellModel shell_;
  ShellOptions so_;
  SpdSolver shell_factor_{so_.backend};  ///< the shell's factorization, one ordering for all rounds
  Eigen::SparseMatrix<double> lap_;  ///< cotan Laplacian of the membrane (with bending)
  Eigen::VectorXd area_;             ///< its vertex areas
  Eigen::VectorXd patch_scale_;      ///< per patch: bending scale
  SpdSolver smoother_{SolverBackend::Cholmod};
  bool follow_ = false;              ///< the bending reference follows the relaxed surface
  std::vector<double> excess_history_;
};

}  // namespace

DevelopResult develop(const TriMesh& membrane, const Topology& topo, const Eigen::VectorXi& face_patch,
                      const std::vector<int>& fixed_vertices, const DevelopOptions& opt, const ProgressFn& progress) {
  check_input(membrane, topo, fixed_vertices, opt);
  return Developer(membrane, topo, face_patch, fixed_vertices, opt, progress).run();
}

}  // namespace velum
