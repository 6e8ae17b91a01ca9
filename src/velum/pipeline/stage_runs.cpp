// The per-stage runs (stage_runs.hpp).
#include "velum/pipeline/stage_runs.hpp"

#include <algorithm>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/layout/layout.hpp"

namespace velum {

namespace {

// The boundary model on the diagonal-1 copy: T/p is a length, divided by
// the diagonal; without a tension, fitted to the boundary as in `velum design`.
MembraneModelOptions model_options(const StageEdges& e, const PreparedSurface& prep) {
  if (e.edges == EdgeModel::Free && e.cable_tension > 0)
    throw InvalidInputError("--cable-tension needs --edges cable");
  if (!(e.cable_tension >= 0) || !(e.prestress > 0))
    throw InvalidInputError("the cable tension must be >= 0 and the prestress > 0");
  MembraneModelOptions m;
  m.edges = e.edges;
  m.loops = prep.loops;
  DesignParams p;
  p.edges = m.edges;
  p.cable_tension = e.cable_tension;
  p.prestress = e.prestress;
  m.cable_tension = design_cable_ratio(prep, p);
  return m;
}

}  // namespace

LayoutStage run_layout_stage(const TriMesh& input, const LayoutStageOptions& o, const ProgressFn& progress) {
  if ((o.paths < 0) == (o.voronoi <= 0)) throw InvalidInputError("give exactly one of --paths N or --voronoi K");
  // The mesh every stage command works on: the design's working mesh
  // (remeshed when needed, made symmetric; prepare_surface), in input units.
  DesignParams params;
  params.num_seeds = o.seeds;
  params.seed = o.seed;
  params.symmetry = o.symmetry;
  if (o.voronoi > 0) params.symmetry.mode = SymmetryMode::None;  // a Voronoi layout is not symmetric
  const PreparedSurface prep = prepare_surface(input, params, progress);
  LayoutStage out;
  out.mesh = TriMesh{prep.to_input(prep.work.V), prep.work.F};
  nlohmann::json method;
  if (o.voronoi > 0) {
    VoronoiOptions vo;
    vo.regions = o.voronoi;
    vo.seed = o.seed;
    out.layout = voronoi_layout(prep.work, prep.topo, vo);
    out.seams = seam_polylines(prep.topo, out.layout.seam_edge);
    method = {{"name", "voronoi"}, {"regions", o.voronoi}};
  } else {
    PathSystemOptions po;
    po.num_seeds = o.seeds;
    po.seed = o.seed;
    po.smooth = o.smooth;
    po.symmetry = prep.symmetry;
    if (progress) progress("layout", 0, "tracing candidates");
    PathSystem ps(prep.work, prep.topo, prep.field, po);
    // As velum membrane and flatten: paths until every patch is a disk, then `paths` more.
    const int inserted = insert_paths(ps, o.paths, params);
    int failed = 0;
    for (const auto& c : ps.candidates()) failed += c.status != TraceStatus::ok;
    out.layout = ps.layout();
    out.mesh = TriMesh{prep.to_input(ps.vertices()), prep.work.F};
    for (const auto& p : ps.paths()) {
      out.seams.push_back(p.vertices);
      if (p.closed) out.seams.back().push_back(p.vertices.front());
    }
    method = {{"name", "paths"},
              {"extra", o.paths},
              {"inserted", inserted},
              {"candidates", ps.candidates().size()},
              {"failed_candidates", failed},
              {"singularities", prep.field.singularities.size()},
              {"symmetry_planes", prep.symmetry ? prep.symmetry->planes.size() : 0}};
  }
  nlohmann::json patches = nlohmann::json::array();
  for (const auto& p : out.layout.patches)
    patches.push_back({{"id", p.id},
                       {"faces", p.faces.size()},
                       {"corners", p.corners.size()},
                       {"euler_characteristic", p.euler_characteristic},
                       {"boundary_loops", p.boundary_loops},
                       {"disk", p.disk},
                       {"self_glued", p.self_glued}});
  out.summary = {{"vertices", prep.work.num_vertices()},
                 {"faces", prep.work.num_faces()},
                 {"method", method},
                 {"seed", o.seed},
                 {"patches", out.layout.num_patches()},
                 {"valid", out.layout.valid},
                 {"seam_length", out.layout.seam_length},  // the working mesh has diagonal 1
                 {"working_mesh", prep.working_reason},
                 {"patch_list", patches}};
  return out;
}

StageRun run_membrane_stage(const TriMesh& input, DesignParams params, int paths, const StageEdges& edges,
                            const ProgressFn& progress) {
  if (paths < 0) throw InvalidInputError("--paths must be >= 0");
  params.membrane_share = 1.0;
  validate(params);
  StageRun run;
  run.edges = edges;
  run.prep = prepare_surface(input, params, progress);
  run.ps = make_path_system(run.prep, params);
  insert_paths(*run.ps, paths, params);
  if (!run.ps->layout().valid)
    throw InvalidInputError("the layout is not topologically valid after " + std::to_string(run.ps->num_paths()) +
                            " paths (patches must be disks); try more --paths");
  run.target = run.ps->smoothed_mesh();
  if (progress) progress("membrane", -1, "selecting anchors");
  const BoundaryConditions bc = boundary_conditions(run.prep, params);
  MembraneOptions mo = membrane_options(params, params.delta_max, bc, run.prep.symmetry);
  mo.model = model_options(edges, run.prep);
  mo.model.seam_cables = bc.seam_cables;
  mo.bound_checks = params.bound_checks;
  if (params.anchor_solver == AnchorSolver::Exact) mo.time_limit_s = 60;  // as --exact's help says
  mo.progress = progress;                                                 // where the search stands; Ctrl-C stops it
  // As in `velum design`, mo.required_anchors (ear tips, seam cable ends) are always anchors.
  run.membrane = layout_membrane_solver(run.target, run.prep.topo, run.ps->layout(), mo).solve(mo);
  run.model = mo.model;
  std::vector<int> anchor_vertices;
  for (const Anchor& an : run.membrane.anchors) anchor_vertices.push_back(an.vertex);
  run.spans = cable_spans(run.target, run.prep.topo, run.model, anchor_vertices, run.membrane.positions);
  return run;
}

nlohmann::json membrane_stage_json(const StageRun& run, const DesignParams& params, double time_s) {
  const MembraneResult& m = run.membrane;
  const bool cable = !run.spans.empty();
  // Tension per unit prestress is a length on the diagonal-1 copy: x diagonal x prestress = kN.
  const double to_kN = run.edges.prestress * run.prep.diag;
  double max_sag = 0, max_tension = 0;
  for (const CableSpan& s : run.spans) {
    max_sag = std::max(max_sag, s.sag);
    max_tension = std::max(max_tension, s.max_tension);
  }
  nlohmann::json edges = {{"model", cable ? "cable" : "free"}};
  if (cable)
    edges.update({{"cable_tension_kN", to_kN * run.model.cable_tension},
                  {"prestress_kN_per_m", run.edges.prestress},
                  {"cable_tension_over_prestress", run.prep.diag * run.model.cable_tension},
                  {"spans", static_cast<int>(run.spans.size())},
                  {"max_span_tension_kN", to_kN * max_tension},
                  {"max_sag_pct", 100.0 * max_sag}});
  const bool exact = params.anchor_solver == AnchorSolver::Exact;
  nlohmann::json j = {{"feasible", m.feasible},
                      {"anchors", m.num_anchors()},
                      {"edge_vertices", m.num_edge_held()},
                      {"masts", m.num_masts()},
                      {"candidates", m.num_candidates},
                      {"patches", run.ps->layout().num_patches()},
                      {"paths", run.ps->num_paths()},
                      {"max_deviation_pct", 100.0 * m.max_deviation},
                      {"avg_deviation_pct", 100.0 * m.mean_deviation},
                      {"delta_pct", 100.0 * params.delta_max},
                      {"equilibrium_residual", m.residual},
                      {"solver", exact ? "exact" : "fast"},
                      {"edges", edges},
                      {"evaluations", m.stats.evaluations},
                      {"full_evaluations", m.stats.full_evaluations},
                      {"setup_time_s", m.stats.setup_time_s},
                      {"selection_time_s", m.stats.time_s},
                      {"hit_limit", m.stats.hit_limit},
                      {"time_s", time_s}};
  if (m.stats.lower_bound > 0 || m.stats.proven_infeasible)
    j.update({{"lower_bound", m.stats.lower_bound},
              {"gap", m.feasible && m.num_anchors() > 0
                          ? nlohmann::json(double(m.num_anchors() - m.stats.lower_bound) / m.num_anchors())
                          : nlohmann::json(nullptr)},  // no count to compare with
              {"proven_optimal", m.stats.proven_optimal},
              {"proven_infeasible", m.stats.proven_infeasible},
              {"bound_cuts", m.stats.bound_cuts},
              {"bound_time_s", m.stats.bound_time_s}});
  return j;
}

DevelopResult run_flatten_stage(const StageRun& run, const DesignParams& params) {
  std::vector<int> fixed;
  for (const auto& an : run.membrane.anchors) fixed.push_back(an.vertex);
  // As in `velum design`: the loop is tethered to the target.
  const DevelopOptions dop = develop_options(params, run.target, params.delta_max, run.prep.symmetry);
  return develop(TriMesh{run.membrane.positions, run.target.F}, run.prep.topo, run.ps->layout().face_patch, fixed,
                 dop);
}

nlohmann::json flatten_stage_json(const StageRun& run, const DevelopResult& dev, const DesignParams& params,
                                  double time_s) {
  const double max_dev = (dev.V - run.target.V).rowwise().norm().maxCoeff() / bbox_diagonal(run.target.V);
  bool bijective = true;
  for (const auto& pm : dev.patches) bijective = bijective && pm.bijective;
  return {{"patches", static_cast<int>(dev.patches.size())},
          {"bijective", bijective},
          {"converged", dev.converged},
          {"iterations", dev.iterations},
          {"avg_distortion_pct", dev.avg_d},
          {"max_distortion_pct", dev.max_d},
          {"avg_distortion_initial_pct", dev.avg_d_initial},
          {"max_distortion_initial_pct", dev.max_d_initial},
          {"max_displacement_pct", dev.max_displacement},
          {"max_deviation_pct", 100.0 * max_dev},
          {"smooth", dev.smoothness.surface.smooth},
          {"mean_bend_deg", dev.smoothness.surface.mean_deg},
          {"reference_mean_bend_deg", dev.smoothness.surface.reference_mean_deg},
          {"creased_edges", dev.smoothness.surface.creased},
          {"delta_pct", 100.0 * params.delta_max},
          {"edges", run.model.edges == EdgeModel::Cable ? "cable" : "free"},
          {"anchors", run.membrane.num_anchors()},
          {"membrane_feasible", run.membrane.feasible},
          {"time_s", time_s}};
}

}  // namespace velum
