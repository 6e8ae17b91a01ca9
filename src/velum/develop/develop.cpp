#include "velum/develop/develop.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/develop/distortion.hpp"
#include "velum/develop/patches.hpp"

namespace velum {

namespace {

// Unique local edges (i < j) of a patch.
std::vector<std::pair<int, int>> local_edges(const Eigen::MatrixX3i& F) {
  std::vector<std::pair<int, int>> e;
  e.reserve(3 * F.rows());
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      e.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

int third_vertex(const Eigen::MatrixX3i& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return -1;
}

}  // namespace

DevelopResult develop(const TriMesh& membrane, const Topology& topo, const Eigen::VectorXi& face_patch,
                      const std::vector<int>& fixed_vertices, const DevelopOptions& opt, const ProgressFn& progress) {
  const int nv = membrane.num_vertices(), nf = membrane.num_faces();
  if (topo.num_vertices != nv || topo.num_faces != nf)
    throw InvalidInputError("develop: the topology (" + std::to_string(topo.num_vertices) + " vertices, " +
                            std::to_string(topo.num_faces) + " faces) does not match the membrane (" +
                            std::to_string(nv) + ", " + std::to_string(nf) + ")");
  std::vector<double> inv_mass(nv, 1.0);
  for (int v : fixed_vertices) {
    if (v < 0 || v >= nv) throw InvalidInputError("develop: fixed vertex " + std::to_string(v) + " is out of range");
    inv_mass[v] = 0.0;
  }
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

  FlattenOptions first;
  first.arap_iterations = opt.arap_iterations;
  first.arap_tolerance = opt.arap_tolerance;
  FlattenOptions warm = first;
  warm.arap_iterations = opt.rearap_iterations;

  // Per-patch flattening in parallel; each patch is computed the same way
  // whatever the thread count, so the result does not depend on it.
  std::vector<FlattenResult> flat(np);
  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
  auto flatten_all = [&](bool warm_start) {
    arena.execute([&] {
      tbb::parallel_for(0, np, [&](int p) {
        const Eigen::MatrixX3d P = subs[p].positions(X);
        if (warm_start && flat[p].uv.rows() == P.rows())
          flat[p] = flatten_patch(P, subs[p].F, flat[p].uv, warm);
        else if (!warm_start)
          flat[p] = flatten_patch(P, subs[p].F, first);
      });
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

  // Constraints that do not change: bending on every interior edge of the
  // welded mesh, target = the membrane's dihedral angle.
  std::vector<BendingConstraint> bending;
  bending.reserve(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.edge_faces(e, 1) < 0) continue;
    BendingConstraint c;
    c.a = topo.edges(e, 0);
    c.b = topo.edges(e, 1);
    c.c = third_vertex(membrane.F, topo.edge_faces(e, 0), c.a, c.b);
    c.d = third_vertex(membrane.F, topo.edge_faces(e, 1), c.a, c.b);
    if (c.c < 0 || c.d < 0) continue;
    const Eigen::MatrixX3d& M = membrane.V;
    c.rest_angle = dihedral_angle(M.row(c.a), M.row(c.b), M.row(c.c), M.row(c.d));
    bending.push_back(c);
  }
  std::vector<std::vector<std::pair<int, int>>> pedges(np);
  for (int p = 0; p < np; ++p) pedges[p] = local_edges(subs[p].F);

  PbdOptions pbd;
  pbd.iterations = opt.pbd_iterations;
  pbd.distance_stiffness = opt.distance_stiffness;
  pbd.bending_stiffness = opt.bending_stiffness;
  pbd.bending_interval = opt.bending_interval;
  pbd.pull_stiffness = opt.pull_stiffness;
  pbd.tether_radius = tethered ? opt.tether_radius : 0.0;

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

  std::vector<DistanceConstraint> distance;
  for (int round = 1; round <= opt.max_iterations; ++round) {
    bool pending = false;
    for (int p = 0; p < np; ++p) pending = pending || (flat[p].disk && flat[p].uv.rows() > 0 && !within(p));
    if (!pending) break;
    // Rest lengths: one constraint per patch edge (a seam edge gets one per
    // side). Patches without a usable map keep their current lengths.
    distance.clear();
    for (int p = 0; p < np; ++p) {
      const bool usable = flat[p].disk && flat[p].locally_injective;
      for (const auto& [i, j] : pedges[p]) {
        DistanceConstraint c;
        c.a = subs[p].vertices[i];
        c.b = subs[p].vertices[j];
        c.rest = usable ? (flat[p].uv.row(i) - flat[p].uv.row(j)).norm() : (X.row(c.a) - X.row(c.b)).norm();
        distance.push_back(c);
      }
    }
    pbd_project(X, inv_mass, distance, bending, &membrane.V, pbd, tethered ? &opt.tether_centres : nullptr);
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

  // Final statistics.
  res.V = X;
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
    pm.iterations = met[p] >= 0 ? met[p] : res.iterations;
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
    res.converged = res.converged && pm.bijective && pm.within_limit;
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
