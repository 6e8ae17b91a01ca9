// Per-stage commands: velum membrane and velum flatten run the pipeline's
// first stages with a fixed number of greedy paths, so each stage can be
// inspected on its own.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/membrane/edge_cables.hpp"
#include "velum/pipeline/stages.hpp"
#include "velum/report/design_files.hpp"

namespace velum::app {

namespace {

struct StageArgs {
  InputArgs input;
  std::string output;
  std::string ground = "none";
  std::string symmetry = "auto";
  std::string boundary = "auto";
  std::string masts = "auto";
  std::string creases = "25";
  int paths = 0;
  bool json = false, force = false, quiet = false, exact = false;
  DesignParams params;
  // Boundary model (velum membrane and velum flatten).
  std::string edges = "free";
  double cable_tension = -1;  ///< kN; < 0: not given (fitted, as in velum design)
  double prestress = 1.0;     ///< kN/m
};

void add_edge_options(CLI::App* sub, StageArgs& a) {
  sub->add_option("--edges", a.edges,
                  "Free boundary model: free (every boundary vertex is the average of its neighbours, "
                  "the paper's model) or cable (an edge cable in a sleeve along every boundary loop)")
      ->check(CLI::IsMember({"free", "cable"}))
      ->capture_default_str();
  sub->add_option("--cable-tension", a.cable_tension,
                  "Edge cable tension, force units of the prestress times the input's length units "
                  "(kN with kN/m and metres; default: fitted to the boundary's curvature, as in velum design); "
                  "needs --edges cable")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--prestress", a.prestress, "Membrane prestress, force per length (kN/m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void add_stage_options(CLI::App* sub, StageArgs& a) {
  add_input_options(sub, a.input);
  sub->add_option("-o,--output", a.output, "Output folder")->required();
  sub->add_option("--paths", a.paths, "Paths to insert after the layout is topologically valid")->capture_default_str();
  sub->add_option("--delta", a.params.delta_max, "Allowed deviation, fraction of the bbox diagonal")
      ->capture_default_str();
  add_ground_option(sub, a.ground);
  add_boundary_option(sub, a.boundary);
  add_masts_option(sub, a.masts);
  add_creases_option(sub, a.creases);
  add_symmetry_option(sub, a.symmetry);
  sub->add_flag("--exact", a.exact,
                "Exact anchor selection: prove the smallest anchor count (Benders search with Clp and CBC, "
                "from the fast answer; stops after 60 s with the best bound)");
  sub->add_option("--anchor-spacing", a.params.anchor_spacing,
                  "Spacing of anchor candidates along patch sides, fraction of the bbox diagonal")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--bound-checks", a.params.bound_checks,
                  "Fast solver: feasibility LPs spent on a lower bound for the anchor count (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--seed", a.params.seed, "Seed of the candidate paths")->capture_default_str();
  sub->add_option("--threads", a.params.threads, "Threads (0 = all cores)")->capture_default_str();
  sub->add_flag("--json", a.json, "Print the summary as JSON on stdout");
  sub->add_flag("--force", a.force, "Replace an existing output folder");
  sub->add_flag("-q,--quiet", a.quiet, "No progress on stderr");
}

// Shared: prepare, insert paths, solve the membrane (full delta: the stage
// commands show the anchor problem itself, without the design's margin).
struct StageRun {
  PreparedSurface prep;
  std::unique_ptr<PathSystem> ps;
  MembraneResult membrane;
  TriMesh target;  // normalized
  MembraneModelOptions model;  // on the normalized target
};

// The boundary model on the diagonal-1 copy: T/p is a length, divided by
// the diagonal; without --cable-tension, fitted to the boundary as in
// `velum design`.
MembraneModelOptions model_options(const StageArgs& a, const PreparedSurface& prep) {
  MembraneModelOptions m;
  if (a.edges == "cable") {
    m.edges = EdgeModel::Cable;
  } else if (a.edges == "free") {
    if (a.cable_tension >= 0) throw InvalidInputError("--cable-tension needs --edges cable");
  } else {
    throw InvalidInputError("--edges " + a.edges + ": expected free or cable");
  }
  m.loops = prep.loops;
  DesignParams p;
  p.edges = m.edges;
  p.cable_tension = a.cable_tension < 0 ? 0.0 : a.cable_tension;
  p.prestress = a.prestress;
  m.cable_tension = design_cable_ratio(prep, p);
  return m;
}

StageRun run_membrane_stage(const StageArgs& a, DesignParams& params, const ProgressFn& progress) {
  parse_ground(a.ground, params);
  if (a.paths < 0) throw InvalidInputError("--paths must be >= 0");
  params.symmetry = parse_symmetry(a.symmetry);
  params.boundary = parse_boundary(a.boundary);
  params.max_masts = parse_masts(a.masts);
  params.crease_angle_deg = parse_creases(a.creases);
  params.anchor_solver = a.exact ? AnchorSolver::Exact : AnchorSolver::Fast;
  params.membrane_share = 1.0;
  validate(params);
  const Surface surface = load_input(a.input);
  StageRun run;
  run.prep = prepare_surface(surface.mesh, params, progress);
  run.ps = make_path_system(run.prep, params);
  insert_paths(*run.ps, a.paths, params);
  if (!run.ps->layout().valid)
    throw InvalidInputError("the layout is not topologically valid after " + std::to_string(run.ps->num_paths()) +
                            " paths (patches must be disks); try more --paths");
  run.target = run.ps->smoothed_mesh();
  if (progress) progress("membrane", -1, "selecting anchors");
  const BoundaryConditions bc = boundary_conditions(run.prep, params);
  MembraneOptions mo = membrane_options(params, params.delta_max, bc, run.prep.symmetry);
  mo.model = model_options(a, run.prep);
  mo.model.seam_cables = bc.seam_cables;
  mo.bound_checks = params.bound_checks;
  if (a.exact) mo.time_limit_s = 60;  // as --exact's help says
  // As in `velum design`, mo.required_anchors (ear tips, seam cable ends) are always anchors.
  run.membrane = layout_membrane_solver(run.target, run.prep.topo, run.ps->layout(), mo).solve(mo);
  run.model = mo.model;
  return run;
}

// Cable polylines between anchors: one `g cable_K` and `l` line per span;
// the tension (kN) and sag in a comment.
void write_edges_obj(const std::string& path, const std::vector<CableSpan>& spans, const PreparedSurface& prep,
                     const Eigen::MatrixX3d& positions, double prestress) {
  std::ofstream out(path);
  out.precision(10);
  out << "# velum edge cables: one polyline per span between consecutive anchors\n";
  int next = 1;
  for (size_t k = 0; k < spans.size(); ++k) {
    const CableSpan& s = spans[k];
    out << "g cable_" << k << "\n# loop " << s.loop << ", anchors " << s.start_anchor << " -> " << s.end_anchor
        << ", tension " << prestress * prep.diag * s.max_tension << " kN (nominal "
        << prestress * prep.diag * s.nominal_tension << "), length " << prep.diag * s.length << ", sag "
        << prep.diag * s.sag << "\n";
    for (int v : s.vertices) {
      const Eigen::RowVector3d p = prep.to_input(positions.row(v)).row(0);
      out << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    out << "l";
    for (size_t i = 0; i < s.vertices.size(); ++i) out << " " << next + static_cast<int>(i);
    out << "\n";
    next += static_cast<int>(s.vertices.size());
  }
  out.flush();
  if (!out) throw IOError("cannot write " + path);
}

/// Per anchor: the largest tension (kN) of the cable spans ending at it, 0 without cable.
std::vector<double> anchor_cable_tension(const std::vector<Anchor>& anchors, const std::vector<CableSpan>& spans,
                                         double to_kN) {
  std::vector<double> out(anchors.size(), 0.0);
  for (size_t i = 0; i < anchors.size(); ++i)
    for (const CableSpan& s : spans) {
      if (s.tension.empty()) continue;
      if (s.start_anchor == anchors[i].vertex) out[i] = std::max(out[i], to_kN * s.tension.front());
      if (s.end_anchor == anchors[i].vertex) out[i] = std::max(out[i], to_kN * s.tension.back());
    }
  return out;
}

/// Forces in kN: prestress (kN/m) x the force per unit prestress (a length) in input units.
void write_anchors_csv(const std::string& path, const std::vector<Anchor>& anchors, const PreparedSurface& prep,
                       double prestress, const std::vector<double>& cable_tension = {}) {
  std::ofstream out(path);
  out << "id,vertex,x,y,z,kind,fx,fy,fz,force" << (cable_tension.empty() ? "" : ",cable_tension") << "\n";
  out.precision(10);
  for (size_t i = 0; i < anchors.size(); ++i) {
    const Anchor& an = anchors[i];
    const Vec3 p = prep.to_input(an.position.transpose()).row(0).transpose();
    const Vec3 f = an.force * (prestress * prep.diag);
    out << i << "," << an.vertex << "," << p.x() << "," << p.y() << "," << p.z() << ","
        << anchor_kind_name(an.kind) << "," << f.x() << "," << f.y() << "," << f.z() << ","
        << f.norm();
    if (!cable_tension.empty()) out << "," << cable_tension[i];
    out << "\n";
  }
  out.flush();
  if (!out) throw IOError("cannot write " + path);
}

}  // namespace

void register_stage_commands(CLI::App& app, Registry& registry) {
  {
    auto a = std::make_shared<StageArgs>();
    auto* sub = app.add_subcommand("membrane", "Layout with N paths, then the tensile membrane and its anchors");
    add_stage_options(sub, *a);
    add_edge_options(sub, *a);
    registry.add(sub, [a]() {
      const auto t0 = Clock::now();
      DesignParams params = a->params;
      OutputDir dir(a->output, a->force);
      StageRun run = run_membrane_stage(*a, params, stderr_progress(a->quiet));
      const MembraneResult& m = run.membrane;
      std::vector<int> groups(run.target.num_faces());
      for (int f = 0; f < run.target.num_faces(); ++f) groups[f] = run.ps->layout().face_patch[f];
      ObjWriteOptions oo;
      oo.face_groups = &groups;
      write_obj(dir.file("membrane.obj"), TriMesh{run.prep.to_input(m.positions), run.target.F}, oo);
      std::vector<int> anchor_vertices;
      for (const Anchor& an : m.anchors) anchor_vertices.push_back(an.vertex);
      const std::vector<CableSpan> spans =
          cable_spans(run.target, run.prep.topo, run.model, anchor_vertices, m.positions);
      const bool cable = !spans.empty();
      // Tension per unit prestress is a length on the diagonal-1 copy: x diagonal x prestress = kN.
      const double to_kN = a->prestress * run.prep.diag;
      write_anchors_csv(dir.file("anchors.csv"), m.anchors, run.prep, a->prestress,
                        cable ? anchor_cable_tension(m.anchors, spans, to_kN) : std::vector<double>{});
      if (cable) write_edges_obj(dir.file("edges.obj"), spans, run.prep, m.positions, a->prestress);
      double max_sag = 0, max_tension = 0;
      for (const CableSpan& s : spans) {
        max_sag = std::max(max_sag, s.sag);
        max_tension = std::max(max_tension, s.max_tension);
      }
      nlohmann::json edges = {{"model", cable ? "cable" : "free"}};
      if (cable)
        edges.update({{"cable_tension_kN", to_kN * run.model.cable_tension},
                      {"prestress_kN_per_m", a->prestress},
                      {"cable_tension_over_prestress", run.prep.diag * run.model.cable_tension},
                      {"spans", static_cast<int>(spans.size())},
                      {"max_span_tension_kN", to_kN * max_tension},
                      {"max_sag_pct", 100.0 * max_sag}});
      const double t = seconds_since(t0);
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
                          {"solver", a->exact ? "exact" : "fast"},
                          {"edges", edges},
                          {"evaluations", m.stats.evaluations},
                          {"full_evaluations", m.stats.full_evaluations},
                          {"setup_time_s", m.stats.setup_time_s},
                          {"selection_time_s", m.stats.time_s},
                          {"hit_limit", m.stats.hit_limit},
                          {"time_s", t}};
      if (m.stats.lower_bound > 0 || m.stats.proven_infeasible)
        j.update({{"lower_bound", m.stats.lower_bound},
                  {"gap", m.feasible && m.num_anchors() > 0
                              ? double(m.num_anchors() - m.stats.lower_bound) / m.num_anchors()
                              : 0.0},
                  {"proven_optimal", m.stats.proven_optimal},
                  {"proven_infeasible", m.stats.proven_infeasible},
                  {"bound_cuts", m.stats.bound_cuts},
                  {"bound_time_s", m.stats.bound_time_s}});
      write_json(dir.file("membrane.json"), j);
      dir.commit();
      if (a->json) print_json(j);
      else
        std::cout << (m.feasible ? "feasible" : "infeasible") << ": " << m.num_anchors() << " anchors, max deviation "
                  << 100.0 * m.max_deviation << "% (delta " << 100.0 * params.delta_max << "%), residual "
                  << m.residual << ", " << (cable ? "edge cables" : "free edges") << "\n";
      if (!m.feasible) {
        std::cerr << "velum membrane: no anchor set holds the membrane within delta (the best is written, marked "
                     "infeasible)\n";
        return int(kNoDesign);
      }
      return int(kOk);
    });
  }
  {
    auto a = std::make_shared<StageArgs>();
    auto* sub = app.add_subcommand("flatten", "Layout, membrane, then the developability loop and flat patterns");
    add_stage_options(sub, *a);
    add_edge_options(sub, *a);
    registry.add(sub, [a]() {
      const auto t0 = Clock::now();
      DesignParams params = a->params;
      OutputDir dir(a->output, a->force);
      auto progress = stderr_progress(a->quiet);
      StageRun run = run_membrane_stage(*a, params, progress);
      std::vector<int> fixed;
      for (const auto& an : run.membrane.anchors) fixed.push_back(an.vertex);
      if (progress) progress("develop", -1, "flattening and developability loop");
      // As in `velum design`: the loop is tethered to the target.
      const DevelopOptions dop = develop_options(params, run.target, params.delta_max, run.prep.symmetry);
      DevelopResult dev = develop(TriMesh{run.membrane.positions, run.target.F}, run.prep.topo,
                                  run.ps->layout().face_patch, fixed, dop);
      const double max_dev = (dev.V - run.target.V).rowwise().norm().maxCoeff() / bbox_diagonal(run.target.V);
      // Reuse the design-folder uv layout for patterns.obj.
      DesignResult r;
      r.bbox_diagonal = run.prep.diag;
      r.membrane = TriMesh{run.prep.to_input(dev.V), run.target.F};
      r.patterns = dev.patches;
      for (auto& pm : r.patterns) pm.uv *= run.prep.diag;
      Eigen::MatrixX2d uv;
      Eigen::MatrixX3i uv_faces;
      pattern_uv_layout(r, uv, uv_faces);
      std::vector<int> groups(run.target.num_faces());
      for (int f = 0; f < run.target.num_faces(); ++f) groups[f] = run.ps->layout().face_patch[f];
      ObjWriteOptions oo;
      oo.face_groups = &groups;
      oo.uv = &uv;
      oo.uv_faces = &uv_faces;
      write_obj(dir.file("patterns.obj"), r.membrane, oo);
      write_outline_svg(dir.file("patterns.svg"), r);
      bool bijective = true;
      for (const auto& pm : dev.patches) bijective = bijective && pm.bijective;
      const double t = seconds_since(t0);
      nlohmann::json j = {{"patches", static_cast<int>(dev.patches.size())},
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
                          {"time_s", t}};
      write_json(dir.file("flatten.json"), j);
      dir.commit();
      if (a->json) print_json(j);
      else
        std::cout << dev.patches.size() << " patches, " << (bijective ? "all bijective" : "NOT all bijective")
                  << ", Avg D " << dev.avg_d << "%, Max D " << dev.max_d << "% (before: " << dev.avg_d_initial
                  << "% / " << dev.max_d_initial << "%), max displacement " << dev.max_displacement << "%\n";
      if (!bijective || !dev.converged || !run.membrane.feasible) {
        std::cerr << "velum flatten: "
                  << (!run.membrane.feasible ? "the anchor problem is infeasible"
                      : !bijective           ? "some flat maps are not bijective"
                                             : "some patches stay beyond the stretch limits or crease")
                  << " (written, marked in flatten.json)\n";
        return int(kNoDesign);
      }
      return int(kOk);
    });
  }
}

}  // namespace velum::app
