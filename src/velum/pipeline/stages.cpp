#include "velum/pipeline/stages.hpp"

#include <chrono>
#include <cmath>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/mesh/surface.hpp"

namespace velum {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

PreparedSurface prepare_surface(const TriMesh& input, const DesignParams& params, const ProgressFn& progress) {
  if (input.num_faces() == 0) throw InvalidInputError("prepare_surface: the input mesh has no faces");
  PreparedSurface s;
  s.diag = bbox_diagonal(input.V);
  if (!(s.diag > 0) || !std::isfinite(s.diag))
    throw InvalidInputError("prepare_surface: the input has a zero or infinite extent");
  s.centre = 0.5 * (input.V.colwise().maxCoeff() + input.V.colwise().minCoeff());
  s.input_n = TriMesh{(input.V.rowwise() - s.centre) / s.diag, input.F};

  auto t = std::chrono::steady_clock::now();
  if (progress) progress("working", -1, "checking the mesh resolution");
  WorkingMeshOptions wo = params.working;
  wo.distance.threads = params.threads;
  const WorkingMeshResult wm = working_mesh(s.input_n, wo);
  Surface surf = make_surface(wm.mesh, "working mesh");
  s.work = std::move(surf.mesh);
  s.topo = std::move(surf.topology);
  s.remeshed = wm.remeshed;
  s.working_reason = wm.reason;
  s.working_distance = wm.distance_to_input.hausdorff;
  s.time_working_s = seconds_since(t);
  if (progress)
    progress("working", -1, wm.reason + " (" + std::to_string(s.work.num_vertices()) + " vertices)");

  t = std::chrono::steady_clock::now();
  if (progress) progress("field", -1, "curvature-aligned cross field");
  CrossFieldOptions fo;
  fo.alignment = params.field_alignment;
  s.field = compute_cross_field(s.work, s.topo, fo);
  s.time_field_s = seconds_since(t);
  if (progress) progress("field", -1, std::to_string(s.field.singularities.size()) + " singularities");
  return s;
}

std::unique_ptr<PathSystem> make_path_system(const PreparedSurface& s, const DesignParams& params) {
  PathSystemOptions po;
  po.num_seeds = params.num_seeds;
  po.seed = params.seed;
  return std::make_unique<PathSystem>(s.work, s.topo, s.field, po);
}

int insert_paths(PathSystem& ps, int extra, const DesignParams& params) {
  int inserted = 0;
  while (!ps.layout().valid && ps.num_paths() < params.max_paths) {
    std::vector<char> mask(ps.layout().num_patches(), 0);
    for (int i = 0; i < ps.layout().num_patches(); ++i) mask[i] = ps.layout().patches[i].valid() ? 0 : 1;
    InsertResult r = ps.insert_next(mask);
    if (!r.inserted) r = ps.insert_next({});
    if (!r.inserted) return inserted;
    ++inserted;
  }
  for (int i = 0; i < extra && ps.num_paths() < params.max_paths; ++i) {
    if (!ps.insert_next({}).inserted) break;
    ++inserted;
  }
  return inserted;
}

MembraneOptions membrane_options(const DesignParams& p, double delta, double ground_height_n) {
  MembraneOptions o;
  o.delta_max = delta * p.membrane_share;
  o.w_anchor = p.w_anchor;
  o.solver = p.anchor_solver;
  o.anchor_spacing = p.anchor_spacing;
  o.ground = p.ground;
  o.ground_height = ground_height_n;
  // Determinism: the selection stops by its evaluation cap; the clock is a
  // last resort far beyond what the cap takes.
  o.time_limit_s = std::max(30.0, p.time_limit_s);
  return o;
}

DevelopOptions develop_options(const DesignParams& p) {
  DevelopOptions o;
  o.max_avg_stretch = p.max_avg_stretch;
  o.max_max_stretch = p.max_max_stretch;
  o.threads = p.threads;
  return o;
}

}  // namespace velum
