#include "design_args.hpp"

#include <filesystem>
#include <set>

#include "velum/core/errors.hpp"

namespace velum::app {

void add_design_options(CLI::App* sub, DesignArgs& a) {
  add_input_options(sub, a.input);
  DesignParams& p = a.params;
  sub->add_option("--delta", p.delta_max, "Allowed deviation from the input, fraction of the bbox diagonal")
      ->capture_default_str();
  sub->add_option("--max-stretch", p.max_avg_stretch, "Allowed mean edge stretch of the patterns (fraction)")
      ->capture_default_str();
  sub->add_option("--max-stretch-peak", p.max_max_stretch, "Allowed max edge stretch of the patterns (fraction)")
      ->capture_default_str();
  sub->add_option("--bending-length", p.bending_length,
                  "Bending length of the developability loop (fraction of the diagonal): larger keeps the membrane "
                  "smoother and leaves more stretch; 0 lets it pleat")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  sub->add_option("--w-anchor", p.w_anchor, "Cost of one anchor (paper eq. 3)")->capture_default_str();
  sub->add_option("--bound-checks", p.bound_checks,
                  "Feasibility LPs spent on a proven lower bound for the final layout's anchor count (0 = none; "
                  "design.json summary.anchor_lower_bound)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--membrane-share", p.membrane_share,
                  "Share of delta the anchored membrane may use; the rest is the developability loop's room")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  sub->add_option("--anchor-spacing", p.anchor_spacing, "Spacing of anchor candidates along patch sides (fraction)")
      ->capture_default_str();
  add_ground_option(sub, a.ground);
  add_boundary_option(sub, a.boundary);
  add_masts_option(sub, a.masts);
  add_creases_option(sub, a.creases);
  sub->add_flag("--exact", a.exact, "Select anchors with the exact search (proves the smallest count, Clp + CBC; small meshes)");
  sub->add_option("--edges", a.edges,
                  "Free boundaries: cable (an edge cable in a sleeve along every boundary loop) or free (the paper's "
                  "model: each boundary vertex is the average of its neighbours, so edges sag between anchors)")
      ->check(CLI::IsMember({"cable", "free"}))
      ->capture_default_str();
  sub->add_option("--cable-tension", p.cable_tension,
                  "Edge cable tension in force units (kN with --prestress in kN/m and metres); 0 = fitted to the "
                  "curvature of the input's free edges")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--alignment", p.field_alignment, "Cross-field alignment to curvature")->capture_default_str();
  sub->add_option("--candidates,--seeds", p.num_seeds,
                  "Farthest-point seed vertices for candidate paths (2 candidates each; as velum layout)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--seed", p.seed, "Random seed of the candidate seeds")->capture_default_str();
  sub->add_option("--max-paths", p.max_paths, "Cap on inserted paths")->capture_default_str();
  sub->add_option("--voronoi", p.voronoi_regions,
                  "Baseline (paper Fig. 9): K geodesic Voronoi patches instead of the field-guided layout, no refinement")
      ->check(CLI::Range(1, 10000));
  sub->add_option("--time-limit", p.time_limit_s,
                  "Time limit of a design's layout search in seconds (refinement, simplification, finalization; "
                  "checked between evaluations); a design made again without symmetry, with softer bending or a "
                  "tighter delta has a limit of its own")
      ->capture_default_str();
  sub->add_flag("--no-simplify", a.no_simplify, "Skip the simplification (path removal)");
  sub->add_flag("--no-match-seams", a.no_match_seams,
                "Keep each pattern as flattened: skip matching the two cloths' lengths along every seam");
  sub->add_flag("--no-finalize", a.no_finalize, "Skip the finalization (shrinking delta)");
  sub->add_flag("--no-anchor-descent", a.no_anchor_descent,
                "Keep the anchors at their least-squares positions: no descent that leaves anchors out where the "
                "others, moved within delta, still hold the membrane (tried on the final layout)");
  sub->add_option("--threads", p.threads, "Threads (0 = all cores)")->capture_default_str();
  sub->add_option("--working-mesh", a.working, "Remesh the input: auto, force or skip")
      ->check(CLI::IsMember({"auto", "force", "skip"}))
      ->capture_default_str();
  add_symmetry_option(sub, a.symmetry);
  add_fabrication_options(sub, a.fab);
  sub->add_flag("--no-patterns", a.no_patterns, "Do not write the cutting patterns (SVG, DXF, PDF)");
  sub->add_flag("--ropes", a.ropes, "Derive poles, ropes and ground anchors (ropes.csv, poles.csv, ropes.obj)");
  sub->add_option("--poles", a.supports.max_poles, "Boundary poles at most (with --ropes)")->capture_default_str();
  sub->add_flag("--centre-pole", a.supports.centre_pole, "Add a pole at the centre of the anchors (with --ropes)");
  sub->add_option("--max-height", a.supports.max_height,
                  "Cap on rope attachment heights above the ground, input units (0 = 1.5 x the height)")
      ->capture_default_str();
  sub->add_option("--prestress", a.supports.prestress, "Membrane prestress, force per length (kN/m)")
      ->capture_default_str();
  sub->add_option("--residual", a.supports.residual, "Allowed residual anchor force, fraction of |f|")
      ->capture_default_str();
  sub->add_option("--rope-lambda", a.supports.lambda, "Cost of one rope (paper eq. 6)")->capture_default_str();
  add_simulation_options(sub, a.sim);
  sub->add_option("--edits", a.edits,
                  "Replay the designer's edits (an edit list, as the folder's edits.json): pinned and removed "
                  "anchors, changed delta, edges or cable tension; applied after the other options");
  sub->add_flag("--no-simulate", a.no_simulate,
                "Skip the simulation of the cut patterns (prestress + loads), which a valid design must pass");

}

DesignParams design_params(const DesignArgs& a) {
  DesignParams params = a.params;
  parse_ground(a.ground, params);
  params.symmetry = parse_symmetry(a.symmetry);
  params.boundary = parse_boundary(a.boundary);
  params.max_masts = parse_masts(a.masts);
  params.crease_angle_deg = parse_creases(a.creases);
  params.edges = a.edges == "free" ? EdgeModel::Free : EdgeModel::Cable;
  params.prestress = a.supports.prestress;
  params.anchor_solver = a.exact ? AnchorSolver::Exact : AnchorSolver::Fast;
  params.simplify = !a.no_simplify;
  params.match_seams = !a.no_match_seams;
  params.finalize = !a.no_finalize;
  params.anchor_descent = !a.no_anchor_descent;
  if (a.working == "auto")
    params.working.mode = WorkingMeshMode::automatic;
  else if (a.working == "force")
    params.working.mode = WorkingMeshMode::force;
  else if (a.working == "skip")
    params.working.mode = WorkingMeshMode::skip;
  else
    throw InvalidInputError("--working-mesh " + a.working + ": expected auto, force or skip");
  return params;
}

CheckedDesignOptions checked_design_options(const DesignArgs& a, const DesignParams& params,
                                            const nlohmann::json& edits) {
  CheckedDesignOptions o;
  o.edits = edits;
  o.params = params;
  o.input.path = a.input.example.empty() ? a.input.file : "example:" + a.input.example;
  o.input.units = a.fab.units;
  o.version = VELUM_VERSION;
  o.patterns = !a.no_patterns;
  o.fabrication = fabrication_options(a.fab);
  o.auto_compensation = a.fab.compensation == "auto";
  o.simulate = !a.no_simulate;
  o.simulation = simulate_options(a.sim, params.delta_max, params.threads);
  o.supports = a.ropes;
  o.support = a.supports;
  validate(o);  // before the long work
  return o;
}

std::vector<std::string> design_command(const CLI::App& sub) {
  static const std::set<std::string> own = {"output", "json", "force", "quiet", "edits", "port", "web", "help"};
  std::vector<std::string> args;
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0) continue;
    if (!opt->nonpositional()) {  // the input file
      for (const std::string& r : opt->results()) args.push_back(std::filesystem::absolute(r).string());
      continue;
    }
    if (opt->get_lnames().empty() || own.count(opt->get_lnames().front())) continue;
    const std::string name = "--" + opt->get_lnames().front();
    if (opt->get_expected_max() == 0) {  // a flag
      args.push_back(name);
      continue;
    }
    for (const std::string& r : opt->results()) args.push_back(name), args.push_back(r);
  }
  return args;
}

}  // namespace velum::app
