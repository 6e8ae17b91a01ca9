#include "velum/run/checked_design.hpp"

#include <algorithm>

#include "velum/core/errors.hpp"
#include "velum/core/text.hpp"
#include "velum/core/timing.hpp"
#include "velum/mesh/io.hpp"
#include "velum/pipeline/pattern_pieces.hpp"
#include "velum/report/html.hpp"
#include "velum/run/simulation_check.hpp"
#include "velum/support/support_files.hpp"

namespace velum {

namespace {

// One design with its patterns and simulation.
struct Attempt {
  CheckedDesign out;
  DesignParams used;               // the parameters it was designed with
  bool simulation_failed = false;  // a valid design whose cut patterns failed the simulation ...
  bool moved_out = false;          // ... because the simulated shape left the requested delta
  double simulated_max_pct = 0;    // the simulated shape's deviation from the input (0: not simulated)
  bool valid() const { return out.result.valid; }
  const std::string& reason() const { return out.result.reason; }
};

double metres_per_unit(const PatternOptions& p) { return p.scale * millimetres_per(p.units) / 1000.0; }

// The options with what the run derives filled in: the compensation from the
// material's strain at the prestress, the simulation's references.
CheckedDesignOptions completed(const CheckedDesignOptions& given) {
  CheckedDesignOptions o = given;
  if (o.auto_compensation) {
    const Shrink shrink = prestress_shrink(o.simulation.material, o.params.prestress);
    o.fabrication.patterns.warp_shrink_percent = 100 * shrink.warp;
    o.fabrication.patterns.weft_shrink_percent = 100 * shrink.weft;
  }
  // The simulation is held to the requested delta, however tight a retry designs.
  o.simulation.delta = o.params.delta_max;
  o.simulation.prestress_reference = o.params.prestress;
  o.simulation.threads = o.params.threads;
  return o;
}

void log_line(const LogFn& log, bool warning, const std::string& line) {
  if (log) log(warning, line);
}

// layout: the design whose layout this one keeps (design_on_layout), or null.
Attempt attempt(const TriMesh& input, const CheckedDesignOptions& o, const DesignParams& params,
                const ProgressFn& progress, const LogFn& log, const DesignResult* layout = nullptr) {
  Attempt at;
  at.used = params;
  CheckedDesign& out = at.out;
  DesignResult& r = out.result;
  r = layout ? design_on_layout(input, params, *layout, progress) : design(input, params, progress);
  DesignInput in = o.input;
  in.vertices = input.num_vertices();
  in.faces = input.num_faces();
  in.bbox_diagonal = r.bbox_diagonal;
  nlohmann::json& doc = out.doc;
  doc = design_json(r, in, params, o.version);
  if (!r.layout_note.empty()) doc["layout"] = r.layout_note;
  if (o.patterns && !r.patterns.empty() && r.valid) {
    try {
      // The pieces carry the curvature's warp; make_fabrication applies the option's warp.
      out.fabrication = make_fabrication(pattern_pieces(r), o.fabrication);
      doc["fabrication"] = out.fabrication->summary;
      for (const std::string& note : out.fabrication->notes) log_line(log, false, "note: " + note);
    } catch (const InvalidInputError& e) {
      doc["fabrication"] = {{"error", e.what()}};
      log_line(log, true, std::string("no cutting patterns: ") + e.what());
    }
  }
  // The check: the cut patterns welded, pinned, tensioned and loaded.
  if (r.valid && o.simulate && !r.anchors.empty()) {
    const PatternOptions& po = o.fabrication.patterns;
    const PatternsResult* roll = out.fabrication ? &out.fabrication->patterns : nullptr;
    SimulationInput sin = cut_simulation_input(r, roll, po.warp_shrink_percent / 100, po.weft_shrink_percent / 100,
                                               params.prestress, metres_per_unit(po));
    sin.target = input;  // measured against the input, as the design's Max E
    if (progress) progress("simulate", -1, "simulating the cut patterns");
    const SimulationResult sr = simulate(sin, o.simulation);
    const nlohmann::json sj = simulation_json(sr, o.simulation, sin);
    at.simulated_max_pct = sr.target_max_pct;
    out.extra_previews.push_back(simulation_preview(sr, o.simulation));
    // design.json keeps its timings under timings_s only (deterministic otherwise).
    doc["simulation"] = sj;
    doc["simulation"]["solver"].erase("time_s");
    doc["timings_s"]["simulation"] = sr.time_s;
    doc["summary"]["simulation"] = {{"valid", sr.valid},
                                    {"max_error_pct", sr.target_max_pct},
                                    {"slack_pct", sr.slack_pct},
                                    {"max_strain_pct", sr.strain_max_pct},
                                    {"max_anchor_force_kN", sj["max_anchor_force_kN"]}};
    if (!sr.valid) {
      at.simulation_failed = true;
      at.moved_out = sr.converged && sr.target_max_pct > 100 * o.params.delta_max;
      r.valid = false;
      r.reason = "simulation: " + sr.reason;
      doc["valid"] = false;
      doc["reason"] = r.reason;
    }
    out.simulation = sr;
    out.simulation_doc = sj;
  }
  if (params.delta_max != o.params.delta_max) {
    doc["params"]["delta_max"] = o.params.delta_max;
    doc["params"]["design_delta_max"] = params.delta_max;
    doc["params"]["max_avg_stretch"] = o.params.max_avg_stretch;
    doc["params"]["design_max_avg_stretch"] = params.max_avg_stretch;
  }
  if (params.bending_length != o.params.bending_length) {
    doc["params"]["bending_length"] = o.params.bending_length;
    doc["params"]["design_bending_length"] = params.bending_length;
  }
  return at;
}

// A design that failed only because some patches stayed beyond the stretch
// limits (bijective, within delta; some also creased), in the time it had:
// the bending that keeps the membrane smooth held them stiffer than their
// curvature allows. Half the bending length may solve them.
bool softer_bending_may_help(const Attempt& at, const DesignParams& params) {
  const DesignResult& r = at.out.result;
  const UnsolvedCounts& u = r.summary.unsolved;
  return !r.valid && !at.simulation_failed && params.bending_length > 0 && u.stretch > 0 && u.beyond_delta == 0 &&
         u.not_disks == 0 && u.not_bijective == 0 && r.summary.time_s < params.time_limit_s;
}

// Poles, ropes and ground anchors for the anchors of d, balancing the forces
// the simulated cloth puts on them (else those of the membrane's equilibrium).
void add_supports(CheckedDesign& d, const CheckedDesignOptions& o) {
  const DesignResult& r = d.result;
  SupportOptions so = o.support;
  so.threads = o.params.threads;
  if (!r.symmetry.group.empty()) so.symmetry = std::make_shared<const SymmetryGroup>(r.symmetry.group);
  std::vector<Anchor> held = r.anchors;
  const bool simulated = d.simulation && d.simulation->converged && d.simulation->anchor_forces.size() == held.size();
  if (simulated)
    for (size_t i = 0; i < held.size(); ++i)
      held[i].force = d.simulation->anchor_forces[i] / (o.params.prestress * metres_per_unit(o.fabrication.patterns));
  d.supports = design_supports(r.membrane, held, so);
  d.doc["supports"] = supports_json(*d.supports, so);
  d.doc["supports"]["anchor_forces_from"] = simulated ? "simulation" : "membrane equilibrium";
}

}  // namespace

void validate(const CheckedDesignOptions& o) {
  validate(o.params);
  if (o.patterns) validate(o.fabrication);
  if (o.supports) validate(o.support);
}

CheckedDesign design_and_check(const TriMesh& input, const CheckedDesignOptions& given, const ProgressFn& progress,
                               const LogFn& log) {
  validate(given);
  CheckedDesignOptions o = completed(given);
  const Clock::time_point start = Clock::now();
  if (o.layout_params && !o.layout_design) {
    if (progress) progress("relayout", -1, "designing the layout the last edits keep");
    o.layout_design = std::make_shared<const DesignResult>(design(input, *o.layout_params, progress));
  }
  int attempts = 1;
  Attempt at = attempt(input, o, o.params, progress, log, o.layout_design.get());
  if (!o.layout_design && softer_bending_may_help(at, o.params)) {
    DesignParams softer = o.params;
    softer.bending_length *= 0.5;
    log_line(log, false,
             std::to_string(at.out.result.summary.unsolved.stretch) +
                 " patches stayed beyond the stretch limits; designing again with bending length " +
                 format_double("%g", 100 * softer.bending_length) + "% (was " +
                 format_double("%g", 100 * o.params.bending_length) + "%)");
    Attempt next = attempt(input, o, softer, progress, log);
    ++attempts;
    if (next.valid() || next.simulation_failed) {
      next.out.doc["softer_bending"] = {{"first_reason", at.reason()},
                                        {"bending_length", softer.bending_length}};
      at = std::move(next);
    }
  }
  if (at.simulation_failed && !at.out.result.symmetry.planes.empty()) {
    // The symmetric anchors did not hold the simulated cloth within delta:
    // an asymmetric design is better than none.
    log_line(log, false, "the symmetric design failed its " + at.reason() + "; designing without symmetry");
    DesignParams plain = o.params;
    plain.symmetry.mode = SymmetryMode::None;
    Attempt second = attempt(input, o, plain, progress, log);
    ++attempts;
    if (second.valid()) {
      const std::string message =
          at.out.result.symmetry.message + "; not used: the symmetric design failed (" + at.reason() + ")";
      second.out.doc["symmetry"]["message"] = message;
      second.out.result.symmetry.message = message;
      at = std::move(second);
    }
  }
  // The simulated cloth left delta although the design kept within it: the
  // cut patterns, tensioned, move the surface. Design again with delta
  // tightened by the overshoot (and 5% more) and less mean stretch, at most
  // twice; keep the first valid one, else the first design.
  if (at.moved_out) {
    DesignParams tighter = at.used;
    double moved = at.simulated_max_pct;
    for (int retry = 1; retry <= 2; ++retry) {
      tighter.delta_max *= std::clamp(0.95 * 100 * o.params.delta_max / moved, 0.5, 0.9);
      tighter.max_avg_stretch *= 0.7;  // less stretch to take up: fewer wrinkles where the cloth is too long
      log_line(log, false,
               "the simulated cloth moved " + format_double("%g", moved) + "% from the input; designing again with " +
                   "delta " + format_double("%g", 100 * tighter.delta_max) + "% and mean stretch " +
                   format_double("%g", 100 * tighter.max_avg_stretch) + "%");
      Attempt next = attempt(input, o, tighter, progress, log);
      ++attempts;
      if (next.valid()) {
        next.out.doc["retries"] = {{"count", retry}, {"first_reason", at.reason()}};
        at = std::move(next);
        break;
      }
      if (!next.moved_out) break;
      moved = next.simulated_max_pct;
    }
  }
  CheckedDesign d = std::move(at.out);
  // What the whole run took, with the designs it discarded (symmetry, retries).
  d.attempts = attempts;
  d.edits = o.edits;
  d.layout_design = o.layout_design;
  d.doc["timings_s"]["attempts"] = attempts;
  d.doc["timings_s"]["all_attempts"] = seconds_since(start);
  if (o.supports && !d.result.anchors.empty()) add_supports(d, o);
  return d;
}

void write_design_folder(const std::string& dir, const CheckedDesign& d) {
  if (d.fabrication) write_fabrication_files(dir, *d.fabrication);
  if (d.simulation) write_simulation_files(dir, *d.simulation, d.simulation_doc, d.extra_previews.at(0));
  if (d.supports) {
    write_file(dir + "/ropes.csv", ropes_csv(*d.supports), "write_design_folder");
    write_file(dir + "/poles.csv", poles_csv(*d.supports), "write_design_folder");
    write_file(dir + "/ropes.obj", ropes_obj(*d.supports), "write_design_folder");
  }
  if (!d.edits.is_null()) write_json(dir + "/edits.json", d.edits);
  write_design_files(dir, d.result, d.doc);
  const PatternsResult* roll = d.fabrication ? &d.fabrication->patterns : nullptr;
  write_report(dir, d.result, d.doc, {}, {}, roll, d.extra_previews);  // preview-*.png, report.html
}

}  // namespace velum
