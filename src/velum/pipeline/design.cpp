#include "velum/pipeline/design.hpp"

#include "velum/pipeline/stages.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <system_error>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/parallel.hpp"
#include "velum/core/timing.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/surface.hpp"

namespace velum {

int Evaluation::num_unsolved() const {
  int n = 0;
  for (const auto& p : patches) n += p.solved ? 0 : 1;
  return n;
}

void validate(const DesignParams& p) {
  auto bad = [](const std::string& what) { throw InvalidInputError("design: " + what); };
  if (!(p.delta_max > 0 && p.delta_max < 1)) bad("delta_max must be in (0, 1) (a fraction of the bbox diagonal)");
  if (!(p.membrane_share > 0 && p.membrane_share <= 1)) bad("membrane_share must be in (0, 1]");
  if (!(p.max_avg_stretch > 0 && p.max_avg_stretch < 1)) bad("max_avg_stretch must be in (0, 1)");
  if (!(p.max_max_stretch >= p.max_avg_stretch && p.max_max_stretch < 1))
    bad("max_max_stretch must be in [max_avg_stretch, 1)");
  if (!(p.w_anchor >= 0)) bad("w_anchor must be >= 0");
  if (!(p.bending_length >= 0 && p.bending_length < 1)) bad("bending_length must be in [0, 1)");
  if (!(p.bending_smoothing >= 0 && p.bending_smoothing < 1)) bad("bending_smoothing must be in [0, 1)");
  if (!(p.anchor_spacing > 0 && p.anchor_spacing < 1)) bad("anchor_spacing must be in (0, 1)");
  if (p.num_seeds < 1 || p.num_seeds > 100000) bad("num_seeds must be in [1, 100000]");
  if (p.max_paths < 0) bad("max_paths must be >= 0");
  if (p.max_masts < -1) bad("max_masts must be -1 (every peak), 0 (none) or a count");
  if (p.voronoi_regions < 0 || p.voronoi_regions > 10000) bad("voronoi_regions must be in [0, 10000]");
  if (!(p.time_limit_s > 0)) bad("time_limit_s must be > 0");
  if (p.finalize_steps < 0 || p.finalize_steps > 30) bad("finalize_steps must be in [0, 30]");
  if (p.threads < 0) bad("threads must be >= 0");
  if (!(p.field_alignment >= 0)) bad("field_alignment must be >= 0");
  if (!(p.cable_tension >= 0) || !std::isfinite(p.cable_tension)) bad("cable_tension must be >= 0 (0 = fitted)");
  if (!(p.prestress > 0) || !std::isfinite(p.prestress)) bad("prestress must be > 0");
}

namespace {

// A vertex is within the bound when it is within vertex_share x delta of its
// target (the rest is room for the distance between vertices); the
// developability loop keeps it within tether_share x delta (stages.hpp).
constexpr double vertex_share = 0.97;
static_assert(tether_share < vertex_share);

// The delta the anchored membrane is chosen for (membrane_options takes its
// share of it): the working mesh's distance to the input comes out of the
// developability loop's share of delta first, out of the membrane's only
// where its share would reach beyond the loop's tether (the anchors are not
// tethered: they stay where the membrane put them).
double membrane_delta(const DesignParams& p, const Evaluation& ev) {
  return std::min(ev.delta, tether_share * ev.budget / p.membrane_share);
}

// Everything the evaluations of one design share.
struct Context {
  const DesignParams& params;
  const ProgressFn& progress;
  Clock::time_point start;
  TriMesh work;        // normalized working mesh
  Topology topo;
  std::vector<DesignStep> history;
  BoundaryConditions bc = {};  // ground, cables, loop supports and masts of the working mesh
  // The working mesh's two-sided distance to the input (normalized): the
  // part of delta the design cannot use against its target (Evaluation::budget).
  double offset = 0;
  // Warm start of the anchor selection: the anchors of the last evaluation
  // whose anchor problem was feasible (successive layouts share most of them).
  std::vector<int> warm_anchors = {};
  // Mirror symmetry of the working mesh (null: none): orbits of paths and
  // anchors, symmetric developability and mirrored patterns.
  std::shared_ptr<const SymmetryGroup> symmetry = {};

  // The anchors of the design whose layout is kept (design_on_layout): they
  // stay candidates when an added or removed seam moves the sampled ones.
  std::vector<int> kept_anchors = {};

  // The anchor problem of a layout (its required anchors from membrane_options).
  MembraneSolver solver(const TriMesh& target, const Layout& layout, MembraneOptions mo) const {
    mo.symmetry = symmetry;
    return layout_membrane_solver(target, topo, layout, mo, kept_anchors);
  }

  // Warm start of the developability loop: how far the last developed
  // evaluation's loop moved each vertex off its membrane. The next loop
  // starts from its own membrane moved as much, so the patches a layout
  // change did not touch start developed.
  Eigen::MatrixX3d warm_relaxation = {};
  // Start the developability loop within its tether (DevelopOptions::start_within_tether).
  bool warm_within_tether = false;

  void remember(const Evaluation& ev) {
    if (!ev.membrane_feasible) return;
    warm_anchors.clear();
    for (const auto& a : ev.membrane.anchors)
      if (is_selected(a.kind)) warm_anchors.push_back(a.vertex);
    if (ev.developed && params.warm_develop) warm_relaxation = ev.develop.V - ev.membrane.positions;
  }

  void say(std::string_view stage, double fraction, const std::string& message) const {
    if (progress) progress(stage, fraction, message);
  }
  bool out_of_time() const { return seconds_since(start) > params.time_limit_s; }
  // The anchor solver's descent in evaluate_layout: only for the last
  // step's evaluation (thin_anchors).
  bool descent = false;
};

// Membrane (anchors for delta) + developability + per-patch verdict of the
// layout currently held by ps, against the target positions ps.vertices().
// With develop_if_infeasible false, a layout whose anchor problem has no
// solution is judged on the membrane alone (the developability loop moves
// vertices further, so a patch beyond the membrane's share of delta cannot
// be solved): its patches beyond the bound are unsolved, the others count as
// solved for the refinement mask, and ev.developed stays false.
// progress: the anchor search's reports (null: the design's).
Evaluation evaluate_layout(const Context& ctx, const TriMesh& target, const Layout& layout,
                           const MembraneSolver* solver_in, double delta, bool develop_if_infeasible = false,
                           const ProgressFn* progress = nullptr) {
  const auto t0 = Clock::now();
  const DesignParams& p = ctx.params;
  Evaluation ev;
  ev.delta = delta;
  ev.budget = std::max(0.0, delta - ctx.offset);
  ev.target = target.V;
  ev.topology_valid = layout.valid;
  ev.patches.resize(layout.num_patches());
  for (int i = 0; i < layout.num_patches(); ++i) {
    const Patch& patch = layout.patches[i];
    auto& v = ev.patches[i];
    v.id = patch.id;
    v.faces = static_cast<int>(patch.faces.size());
    v.corners = static_cast<int>(patch.corners.size());
    v.topology_ok = patch.valid();
  }
  if (!layout.valid) {
    ev.time_s = seconds_since(t0);
    return ev;
  }
  MembraneOptions mo = membrane_options(p, membrane_delta(p, ev), ctx.bc, ctx.symmetry);
  mo.initial_anchors = ctx.warm_anchors;
  mo.progress = progress ? *progress : ctx.progress;  // a long search reports (and stops at a Ctrl-C)
  if (!ctx.descent) mo.descent_iterations = 0;
  std::optional<MembraneSolver> own;
  if (!solver_in) own.emplace(ctx.solver(target, layout, mo));
  const MembraneSolver& solver = solver_in ? *solver_in : *own;
  ev.membrane = solver.solve(mo);
  ev.membrane_feasible = ev.membrane.feasible;
  if (!ev.membrane_feasible && !develop_if_infeasible) {
    for (size_t i = 0; i < ev.patches.size(); ++i) {
      auto& v = ev.patches[i];
      v.max_error = ev.membrane.patch_max_deviation[i];
      v.solved = v.topology_ok && v.max_error <= mo.delta_max;
    }
    ev.all_solved = false;
    ev.time_s = seconds_since(t0);
    return ev;
  }
  ev.developed = true;
  ev.membrane_time_s = seconds_since(t0);

  std::vector<int> fixed;
  fixed.reserve(ev.membrane.anchors.size());
  for (const auto& a : ev.membrane.anchors) fixed.push_back(a.vertex);
  const TriMesh membrane{ev.membrane.positions, target.F};
  // Tethered to the target: a patch fails on stretch, never on deviation.
  DevelopOptions dop = develop_options(p, target, ev.budget, ctx.symmetry);
  if (ctx.warm_relaxation.rows() == membrane.num_vertices()) dop.initial_positions = membrane.V + ctx.warm_relaxation;
  dop.start_within_tether = ctx.warm_within_tether;
  ev.develop = develop(membrane, ctx.topo, layout.face_patch, fixed, dop);

  // Per-vertex deviation after developability, against the target positions.
  const double diag = bbox_diagonal(target.V);
  const Eigen::VectorXd dev = (ev.develop.V - target.V).rowwise().norm() / diag;
  std::vector<double> patch_err(layout.num_patches(), 0.0);
  for (int f = 0; f < target.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      double& e = patch_err[layout.face_patch[f]];
      e = std::max(e, dev[target.F(f, k)]);
    }
  // The vertex bound leaves a little room for the distance between vertices.
  const double vertex_delta = vertex_share * ev.budget;
  // develop() orders its maps by patch id; find each layout patch's map by id.
  std::vector<const PatchMap*> map_of(ev.patches.size(), nullptr);
  for (const PatchMap& m : ev.develop.patches)
    for (size_t i = 0; i < ev.patches.size(); ++i)
      if (ev.patches[i].id == m.id) map_of[i] = &m;
  ev.all_solved = true;
  for (size_t i = 0; i < ev.patches.size(); ++i) {
    auto& v = ev.patches[i];
    if (!map_of[i]) throw SolverError("evaluate_layout: no flat map for patch " + std::to_string(v.id));
    const PatchMap& map = *map_of[i];
    v.bijective = map.bijective;
    v.message = map.message;
    v.avg_d = map.avg_d;
    v.max_d = map.max_d;
    v.max_error = patch_err[i];
    v.smoothness = map.smoothness;
    if (!ev.develop.solver_failure.empty() && v.message.empty() && !map.within_limit)
      v.message = "the shell relaxation failed: " + ev.develop.solver_failure;
    v.solved = v.topology_ok && v.bijective && v.max_error <= vertex_delta && map.within_limit && v.smoothness.smooth;
    ev.all_solved = ev.all_solved && v.solved;
  }
  ev.time_s = seconds_since(t0);
  return ev;
}

// The layout currently held by ps, against its (smoothed) target positions.
Evaluation evaluate_layout(const Context& ctx, const PathSystem& ps, const MembraneSolver* solver_in, double delta,
                           bool develop_if_infeasible = false, const ProgressFn* progress = nullptr) {
  return evaluate_layout(ctx, ps.smoothed_mesh(), ps.layout(), solver_in, delta, develop_if_infeasible, progress);
}

// Two evaluations at once: first() on the calling thread, with the design's
// progress reports (and its Ctrl-C), second(progress) on a second thread,
// quiet. For a search whose rejected trials leave the design as it was:
// second is the trial after first, on first's base, which the search
// evaluates next when it rejects first. Returns when both have ended;
// second's result (or its exception) is the future's, for the caller to take
// only when it rejects first. When first throws, second stops at its next
// report and first's exception reaches the caller. When no thread can be
// started, first runs alone and second when the caller takes its result
// (one at a time, with the design's progress).
template <class First, class Second>
std::pair<Evaluation, std::future<Evaluation>> evaluate_both(const First& first, const Second& second) {
  struct Stopped {};
  std::atomic<bool> stop = false;
  const ProgressFn quiet = [&stop](std::string_view, double, std::string_view) {
    if (stop) throw Stopped{};
  };
  std::future<Evaluation> later;
  try {
    later = std::async(std::launch::async, [&] { return second(&quiet); });
  } catch (const std::system_error&) {
    Evaluation now = first();
    return {std::move(now), std::async(std::launch::deferred, [second] { return second(nullptr); })};
  }
  try {
    Evaluation now = first();
    later.wait();
    return {std::move(now), std::move(later)};
  } catch (...) {
    stop = true;
    later.wait();
    throw;
  }
}

// Why the unsolved patches of an evaluation fail (DesignSummary::unsolved).
UnsolvedCounts unsolved_counts(const Evaluation& ev) {
  UnsolvedCounts c;
  for (const auto& v : ev.patches) {
    if (v.solved) continue;
    if (!v.topology_ok) ++c.not_disks;
    else if (!ev.developed) ++c.beyond_delta;  // the membrane alone is beyond delta there: never flattened
    else if (!v.bijective) ++c.not_bijective;
    else if (v.max_error > vertex_share * ev.budget)
      ++c.beyond_delta;
    else if (!v.smoothness.smooth) ++c.creased;
    else ++c.stretch;
  }
  return c;
}

// The same, for the progress line and the reason of an invalid design.
std::string unsolved_reasons(const Evaluation& ev) {
  const UnsolvedCounts c = unsolved_counts(ev);
  if (c.total() == 0) return "";
  std::string s = "; unsolved:";
  if (c.beyond_delta) s += " " + std::to_string(c.beyond_delta) + " beyond delta";
  if (c.stretch) s += " " + std::to_string(c.stretch) + " stretch";
  if (c.creased) s += " " + std::to_string(c.creased) + " creased";
  if (c.not_bijective) s += " " + std::to_string(c.not_bijective) + " not bijective";
  if (c.not_disks) s += " " + std::to_string(c.not_disks) + " not disks";
  return s;
}

// 100 x f with two decimals.
std::string fixed_pct(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", 100.0 * f);
  return buf;
}

std::vector<char> unsolved_mask(const Evaluation& ev) {
  std::vector<char> mask(ev.patches.size(), 0);
  for (size_t i = 0; i < ev.patches.size(); ++i) mask[i] = ev.patches[i].solved ? 0 : 1;
  return mask;
}

void log_step(Context& ctx, const char* stage, const PathSystem& ps, const Evaluation* ev, bool accepted) {
  DesignStep s;
  s.stage = stage;
  s.paths = ps.num_paths();
  s.patches = ps.layout().num_patches();
  if (ev) {
    s.solved = static_cast<int>(ev->patches.size()) - ev->num_unsolved();
    s.anchors = ev->membrane.num_anchors();
    s.delta = ev->delta;
  }
  s.accepted = accepted;
  s.time_s = seconds_since(ctx.start);
  ctx.history.push_back(s);
  ctx.say(stage, -1,
          std::to_string(s.paths) + " paths, " + std::to_string(s.patches) + " patches, " + std::to_string(s.solved) +
              "/" + std::to_string(s.patches) + " solved, " + std::to_string(s.anchors) + " anchors" +
              (ev ? ", membrane max " + fixed_pct(ev->membrane.max_deviation) + "%" +
                        (ev->developed ? ", " + std::to_string(ev->develop.iterations) + " develop rounds" +
                                             (ev->develop.stalled ? " (stalled)" : "") + ", membrane " +
                                             fixed_pct(ev->membrane_time_s / 100.0) + " s"
                                       : " (not developed)") +
                        ", " + fixed_pct(ev->time_s / 100.0) + " s"
                  : std::string()) +
              (ev && ev->developed ? unsolved_reasons(*ev) : std::string()) + (accepted ? "" : " (rejected)"));
}

}  // namespace

// DesignSymmetry's checks of a finished design (input units).
void measure_symmetry(DesignResult& r, const Topology& topo) {
  const SymmetryGroup& group = r.symmetry.group;
  std::vector<int> seam;
  std::vector<char> on(r.membrane.num_vertices(), 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (static_cast<int>(r.layout.seam_edge.size()) == topo.num_edges() && r.layout.seam_edge[e])
      for (int c = 0; c < 2; ++c) on[topo.edges(e, c)] = 1;
  for (int v = 0; v < r.membrane.num_vertices(); ++v)
    if (on[v]) seam.push_back(v);
  double worst = 0;
  for (const auto& g : group.elements)
    for (const int v : seam) {
      const Vec3 image = g.apply(r.membrane.vertex(v));
      double nearest = std::numeric_limits<double>::infinity();
      for (const int w : seam) nearest = std::min(nearest, (r.membrane.vertex(w) - image).squaredNorm());
      worst = std::max(worst, std::sqrt(nearest));
    }
  r.symmetry.seam_mismatch = r.bbox_diagonal > 0 ? worst / r.bbox_diagonal : 0;
  std::vector<char> anchor(r.membrane.num_vertices(), 0);
  for (const auto& a : r.anchors) anchor[a.vertex] = 1;
  r.symmetry.unmatched_anchors = 0;
  for (const auto& a : r.anchors) {
    bool matched = true;
    for (const auto& g : group.elements) matched = matched && anchor[g.vertex[a.vertex]];
    r.symmetry.unmatched_anchors += !matched;
  }
}

namespace {

// What the refinement leaves: the best evaluation, why the design failed
// (empty when every patch ended solved) and how many paths it inserted.
struct RefineOutcome {
  std::optional<Evaluation> best;
  std::string failure;
  int inserted = 0;
  bool exhausted = false;  ///< failed because no candidate path was left (more seeds may help)
};

// Paths until the layout is topologically valid, then one insertion through
// the unsolved patches per evaluation until all are solved (or the caps).
// On failure ps is put back to the best evaluation's layout, developed.
RefineOutcome refine_layout(Context& ctx, PathSystem& ps) {
  RefineOutcome out;
  std::optional<Evaluation>& best = out.best;
  std::string& failure = out.failure;
  int& inserted_total = out.inserted;
  const auto out_of_time = [&] { return ctx.out_of_time(); };
  inserted_total += repair_topology(
      ps, ctx.params.max_paths, [&](bool ok) { log_step(ctx, "topology", ps, nullptr, ok); }, out_of_time);
  int best_paths = 0;              // ps.num_paths() when best was evaluated
  if (!ps.layout().valid) {
    failure = "no path set cuts the surface into disk patches within " + std::to_string(ctx.params.max_paths) +
              " paths (" + std::to_string(ps.num_paths()) + " inserted)";
  } else {
    for (;;) {
      Evaluation ev = evaluate_layout(ctx, ps, nullptr, ctx.params.delta_max);
      log_step(ctx, "refine", ps, &ev, true);
      ctx.remember(ev);
      const bool solved = ev.all_solved;
      const std::vector<char> mask = unsolved_mask(ev);
      best = std::move(ev);
      best_paths = ps.num_paths();
      if (solved) break;
      if (ctx.out_of_time()) {
        failure = "time limit of " + std::to_string(ctx.params.time_limit_s) + " s reached during refinement";
        break;
      }
      const int added = insert_through(ps, mask, ctx.params.max_paths);
      inserted_total += added;
      if (added == 0) {
        out.exhausted = ps.num_paths() < ctx.params.max_paths;
        failure = ps.num_paths() >= ctx.params.max_paths
                      ? "the path cap (" + std::to_string(ctx.params.max_paths) + ") was reached with " +
                            std::to_string(best->num_unsolved()) + " patches unsolved" + unsolved_reasons(*best)
                      : "no candidate path is left to refine " + std::to_string(best->num_unsolved()) +
                            " unsolved patches" + unsolved_reasons(*best);
        break;
      }
      // Topology may break (e.g. a path ending inside a patch): keep inserting.
      inserted_total += repair_topology(
          ps, ctx.params.max_paths,
          [&](bool ok) {
            if (ok) log_step(ctx, "topology", ps, nullptr, true);
          },
          out_of_time);
      if (!ps.layout().valid) {
        failure = "the layout could not be made topologically valid again";
        break;
      }
    }
  }
  if (!failure.empty() && best && best->topology_valid && !best->membrane_feasible) {
    // Say what the membrane alone reached, and what delta may work.
    if (best->budget <= 0) {
      failure += "; the working mesh is " + fixed_pct(ctx.offset) + "% of the diagonal from the input, delta (" +
                 fixed_pct(best->delta) +
                 "%) or more: no membrane on it keeps within delta of the input (a larger --delta, or another "
                 "--working-mesh or --remesh)";
    } else {
      const double reach = best->membrane.max_deviation, share = ctx.params.membrane_share;
      const double may = share * membrane_delta(ctx.params, *best);
      const double suggest = std::ceil(100.0 * std::max(1.5 * reach / share, 1.5 * reach + ctx.offset)) / 100.0;
      const std::string rule = may < share * best->delta ? "(delta less the working mesh's " + fixed_pct(ctx.offset) +
                                                               "% distance to the input)"
                                                         : "(delta x membrane share)";
      failure += "; with these candidates the anchors hold the membrane within " + fixed_pct(reach) +
                 "% of the diagonal at best, beyond the " + fixed_pct(may) + "% it may use " + rule +
                 ": the surface is far from a tensioned form there (sharp valleys, domes); a larger delta, "
                 "e.g. --delta " +
                 fixed_pct(suggest / 100.0) + ", may give a valid design";
    }
  }
  if (!failure.empty() && best) {
    // Give back the layout of the best evaluation (paths inserted after it,
    // e.g. to repair the topology, are the last ones), developed, so the
    // invalid design still shows its patterns.
    while (ps.num_paths() > best_paths) ps.remove_path(ps.num_paths() - 1);
    if (!best->developed && ps.layout().valid)
      best = evaluate_layout(ctx, ps, nullptr, ctx.params.delta_max, true);
  }
  return out;
}

// Removes paths (with their mirror images) in reverse order of insertion
// while the design stays valid; best follows the accepted removals.
void simplify_layout(Context& ctx, PathSystem& ps, std::optional<Evaluation>& best) {
    // Orbits (a path and its mirror images) in reverse order of insertion;
    // the crease lines (the first paths) carry cables and stay.
    std::vector<int> orbits;
    for (int i = ps.num_paths() - 1; i >= ps.num_features(); --i)
      if (std::find(orbits.begin(), orbits.end(), ps.path_orbit(i)) == orbits.end()) orbits.push_back(ps.path_orbit(i));
    const auto remove = [](PathSystem& s, int orbit) {
      int i = 0;
      while (s.path_orbit(i) != orbit) ++i;
      return s.remove_orbit(i);
    };
    // Logs the removal that left ps as it is; true (and best) when every
    // patch stays solved, else the caller puts the paths back.
    const auto keep = [&](Evaluation* ev) {
      const bool kept = ev && ev->all_solved;
      log_step(ctx, "simplify", ps, ev, kept);
      if (kept) {
        ctx.remember(*ev);
        best = std::move(*ev);
      }
      return kept;
    };
    // A rejected removal leaves the design as it was, so with two cores the
    // next removal is evaluated at the same time, on a copy of the layout
    // as the rejection would leave it: the same trials, in the same order,
    // and the same design as one at a time.
    const bool two_at_once = thread_count(ctx.params.threads) >= 2;
    for (size_t k = 0; k < orbits.size(); ++k) {
      if (ctx.out_of_time()) break;
      const std::vector<TracedPath> saved = remove(ps, orbits[k]);
      if (!ps.layout().valid) {
        keep(nullptr);
        ps.insert_orbit(saved);
        continue;
      }
      std::optional<PathSystem> next;
      std::vector<TracedPath> next_saved;
      if (two_at_once && k + 1 < orbits.size()) {
        next.emplace(ps);
        next->insert_orbit(saved);
        next_saved = remove(*next, orbits[k + 1]);
        if (!next->layout().valid) next.reset();  // nothing to evaluate: its turn comes
      }
      if (!next) {
        Evaluation ev = evaluate_layout(ctx, ps, nullptr, ctx.params.delta_max);
        if (!keep(&ev)) ps.insert_orbit(saved);
        continue;
      }
      auto [ev, ev_next] =
          evaluate_both([&] { return evaluate_layout(ctx, ps, nullptr, ctx.params.delta_max); },
                        [&](const ProgressFn* quiet) {
                          return evaluate_layout(ctx, *next, nullptr, ctx.params.delta_max, false, quiet);
                        });
      if (keep(&ev)) continue;  // the next removal is tried on the new layout
      // Rejected: next is the layout with these paths put back and the next
      // orbit removed, so it takes ps's place (once evaluated: a deferred
      // evaluation reads it).
      Evaluation e = ev_next.get();
      ps = std::move(*next);
      if (!keep(&e)) ps.insert_orbit(next_saved);
      ++k;
    }
    if (!best || !best->all_solved || best->membrane.positions.rows() == 0)
      best = evaluate_layout(ctx, ps, nullptr, ctx.params.delta_max, true);
}

// Shrinks delta_max by bisection on [delta_max / 2, delta_max] while the
// design stays valid; best follows the accepted steps.
void finalize_delta(Context& ctx, PathSystem& ps, std::optional<Evaluation>& best) {
    const MembraneSolver solver = ctx.solver(
        ps.smoothed_mesh(), ps.layout(),
        membrane_options(ctx.params, ctx.params.delta_max, ctx.bc));
    // Bisection on [delta_max / 2, delta_max]: a layout refined for
    // delta_max rarely holds at much less, and every step that holds costs
    // a developability loop.
    double lo = 0.5 * ctx.params.delta_max, hi = ctx.params.delta_max;
    const auto at = [&](double delta, const ProgressFn* progress = nullptr) {
      return evaluate_layout(ctx, ps, &solver, delta, false, progress);
    };
    // Logs the step at delta; keeps it (hi = delta) when every patch stays
    // solved, else lo = delta.
    const auto conclude = [&](double delta, Evaluation& ev) {
      const bool ok = ev.all_solved;
      log_step(ctx, "finalize", ps, &ev, ok);
      if (ok) {
        hi = delta;
        ctx.remember(ev);
        best = std::move(ev);
      } else {
        lo = delta;
      }
      return ok;
    };
    // A rejected step leaves the design as it was and moves the next one to
    // (mid + hi) / 2: with two cores that one is evaluated meanwhile (the
    // same steps and design as one at a time; most layouts refined for
    // delta_max reject every smaller delta).
    const bool two_at_once = thread_count(ctx.params.threads) >= 2;
    for (int step = 0; step < ctx.params.finalize_steps && !ctx.out_of_time(); ++step) {
      const double mid = 0.5 * (lo + hi);
      if (!two_at_once || step + 1 == ctx.params.finalize_steps) {
        Evaluation ev = at(mid);
        conclude(mid, ev);
        continue;
      }
      const double next = 0.5 * (mid + hi);
      auto [ev, ev_next] =
          evaluate_both([&] { return at(mid); }, [&](const ProgressFn* quiet) { return at(next, quiet); });
      if (conclude(mid, ev)) continue;
      Evaluation e = ev_next.get();
      conclude(next, e);
      ++step;
    }
}

// Creased edges of an evaluation's patches (the smoothness rule's count).
int creased_edges(const Evaluation& ev) {
  int n = 0;
  for (const auto& v : ev.patches) n += v.smoothness.creased;
  return n;
}

// The final layout's anchors again, with the descent (DesignParams::
// anchor_descent): kept when every patch stays solved with fewer anchors
// and no more creased edges (fewer anchors let the developability loop
// ripple a narrow patch while each patch still passes the rule).
void thin_anchors(Context& ctx, PathSystem& ps, std::optional<Evaluation>& best) {
  if (!ctx.params.anchor_descent || !best || !best->all_solved || ctx.out_of_time()) return;
  // The developability loop starts from the new membrane itself: the last
  // loop's relaxation, added to a membrane that now reaches delta in many
  // places, would start it beyond.
  const Eigen::MatrixX3d relaxation = std::move(ctx.warm_relaxation);
  ctx.warm_relaxation.resize(0, 3);
  ctx.descent = true;
  Evaluation ev = evaluate_layout(ctx, ps, nullptr, best->delta);
  ctx.descent = false;
  const bool ok = ev.all_solved && ev.membrane.num_anchors() < best->membrane.num_anchors() &&
                  creased_edges(ev) <= creased_edges(*best);
  log_step(ctx, "anchors", ps, &ev, ok);
  if (!ok) {
    ctx.warm_relaxation = relaxation;
    return;
  }
  ctx.remember(ev);
  best = std::move(ev);
}

// The prepared surface's facts in the result: boundary loops, working mesh,
// symmetry, supports (input units).
void describe_surface(const PreparedSurface& prep, const Context& ctx, DesignResult& result) {
  const double diag = prep.diag;
  result.boundary_loops = prep.input_loops;
  for (BoundaryLoop& b : result.boundary_loops) b.length *= diag;
  result.summary.cable_tension = ctx.bc.cable_ratio_n * diag * ctx.params.prestress;
  result.summary.seam_cables = static_cast<int>(ctx.bc.seam_cables.size());
  result.bbox_diagonal = diag;
  result.remeshed = prep.remeshed;
  result.working_mesh_reason = prep.working_reason;
  result.summary.working_mesh_distance_pct = 100.0 * prep.working_distance;
  result.timings.working_mesh = prep.time_working_s;
  result.symmetry.message = prep.symmetry_message;
  if (prep.symmetry) {
    result.symmetry.planes = planes_to_input(prep, prep.symmetry_detection.planes);
    result.symmetry.distance = prep.symmetry_detection.distance;
    result.symmetry.rebuilt = prep.symmetry_rebuilt;
    result.symmetry.working_change = prep.symmetry_change;
    result.symmetry.group = group_to_input(prep, *prep.symmetry);
    result.summary.symmetry_planes = static_cast<int>(result.symmetry.planes.size());
  }
  result.timings.field = prep.time_field_s;
}

// What the layout search leaves: the best evaluation and its layout.
struct SearchOutcome {
  std::optional<Evaluation> best;
  std::string failure;        // empty when every patch ended solved
  Eigen::MatrixX3d vertices;  // target positions of the final layout (normalized)
  Layout layout;
  std::vector<TracedPath> paths;
  int features = 0;           // the first paths that are feature lines
  bool solved = false;
};

// The final layout of ps, on the target positions its best evaluation was
// designed against: a path taken out and put back (a removal the
// simplification rejected) is smoothed again, and may move the vertices
// (aquadom: by 1.4% of the diagonal) while the seams stay the same.
void take_layout(const PathSystem& ps, SearchOutcome& out) {
  const bool evaluated = out.best && out.best->target.rows() == ps.vertices().rows();
  out.vertices = evaluated ? out.best->target : ps.vertices();
  out.layout = ps.layout();
  out.paths = ps.paths();
  out.features = ps.num_features();
}

// Baseline of the paper's Figure 9: a geodesic Voronoi partition with the
// same membrane derivation, no refinement.
SearchOutcome voronoi_search(Context& ctx, DesignResult& result) {
  SearchOutcome out;
  auto t = Clock::now();
  VoronoiOptions vo;
  vo.regions = ctx.params.voronoi_regions;
  vo.seed = ctx.params.seed;
  out.layout = voronoi_layout(ctx.work, ctx.topo, vo);
  out.vertices = ctx.work.V;
  result.timings.candidates = seconds_since(t);
  t = Clock::now();
  out.best = evaluate_layout(ctx, ctx.work, out.layout, nullptr, ctx.params.delta_max, true);
  result.timings.refine = seconds_since(t);
  const Evaluation& best = *out.best;
  out.solved = best.all_solved;
  if (!out.layout.valid) out.failure = "the Voronoi layout has patches that are not disks";
  else if (!out.solved) out.failure = std::to_string(best.num_unsolved()) + " Voronoi patches are not solved";
  ctx.say("voronoi", -1, std::to_string(out.layout.num_patches()) + " patches, " +
                             std::to_string(out.layout.num_patches() - best.num_unsolved()) + " solved, " +
                             std::to_string(best.membrane.num_anchors()) + " anchors");
  return out;
}

// The field-guided layout: candidates, then the refinement (topology first,
// then the geometric verdict; when the candidates run out before every
// patch is solved, all again with twice the seeds, at most twice), the
// simplification (paths removed in reverse insertion order while valid) and
// the finalization (delta_max shrunk by bisection while valid).
SearchOutcome field_search(Context& ctx, const PreparedSurface& prep, DesignResult& result) {
  const DesignParams& params = ctx.params;
  DesignParams layout_params = params;
  std::unique_ptr<PathSystem> ps_owner;
  RefineOutcome refined;
  result.timings.candidates = result.timings.refine = 0;
  for (int round = 0;; ++round) {
    auto t = Clock::now();
    ps_owner = make_path_system(prep, layout_params);
    result.timings.candidates += seconds_since(t);
    ctx.say("paths", -1,
            std::to_string(ps_owner->candidates().size()) + " candidate paths (" +
                std::to_string(layout_params.num_seeds) + " seeds)");
    t = Clock::now();
    refined = refine_layout(ctx, *ps_owner);
    result.timings.refine += seconds_since(t);
    if (!refined.exhausted || round == 2 || ctx.out_of_time()) break;
    layout_params.num_seeds *= 2;
    ctx.say("paths", -1, refined.failure + ": again with " + std::to_string(layout_params.num_seeds) + " seeds");
  }
  PathSystem& ps = *ps_owner;
  result.summary.candidate_seeds = layout_params.num_seeds;
  result.summary.paths_inserted = refined.inserted;
  SearchOutcome out;
  out.best = std::move(refined.best);
  out.failure = std::move(refined.failure);
  out.solved = out.failure.empty() && out.best && out.best->all_solved;

  auto t = Clock::now();
  if (out.solved && params.simplify) simplify_layout(ctx, ps, out.best);
  result.timings.simplify = seconds_since(t);
  t = Clock::now();
  if (out.solved && params.finalize && params.finalize_steps > 0) finalize_delta(ctx, ps, out.best);
  if (out.solved) thin_anchors(ctx, ps, out.best);
  result.timings.finalize = seconds_since(t);
  take_layout(ps, out);
  return out;
}

// The layout of previous again (its feature lines must be the ones of prep),
// evaluated and finalized; nullopt, with why, when it is not the same
// surface or no longer holds.
std::optional<SearchOutcome> layout_search(Context& ctx, const PreparedSurface& prep, const DesignResult& previous,
                                           DesignResult& result, std::string& why) {
  const auto t = Clock::now();
  DesignParams one_seed = ctx.params;  // the candidates are not used: no path is searched for
  one_seed.num_seeds = 1;
  std::unique_ptr<PathSystem> ps = make_path_system(prep, one_seed);
  const int nf = ps->num_features(), nf_before = previous.feature_paths;
  const bool same_mesh = previous.target.num_vertices() == ctx.work.num_vertices() &&
                         previous.target.num_faces() == ctx.work.num_faces() && previous.target.F == ctx.work.F;
  // Every feature line of previous is one here; the new ones (added seams)
  // cut its other paths, which then run on through them.
  std::set<std::vector<int>> features;
  for (int i = 0; i < nf; ++i) features.insert(ps->paths()[i].vertices);
  bool kept_features = same_mesh && nf >= nf_before && static_cast<int>(previous.paths.size()) >= nf_before;
  for (int i = 0; kept_features && i < nf_before; ++i) kept_features = features.count(previous.paths[i].vertices) > 0;
  if (!kept_features) {
    why = "the working mesh or its feature lines changed";
    return std::nullopt;
  }
  // Its other paths, but those through the vertices of the removed seams.
  std::vector<char> removed(ctx.work.num_vertices(), 0);
  for (const int v : removed_seam_vertices(prep, ctx.params)) removed[v] = 1;
  std::vector<TracedPath> kept;
  for (auto p = previous.paths.begin() + nf_before; p != previous.paths.end(); ++p)
    if (std::none_of(p->vertices.begin(), p->vertices.end(), [&](int v) { return removed[v] != 0; })) kept.push_back(*p);
  const int taken_out = static_cast<int>(previous.paths.size()) - nf_before - static_cast<int>(kept.size());
  try {  // as one orbit: one layout update
    ps->insert_orbit(kept, nf > nf_before);
  } catch (const InvalidInputError& e) {
    why = std::string("its paths do not fit: ") + e.what();
    return std::nullopt;
  }
  if (!ps->layout().valid) {
    why = "its patches are not disks here";
    return std::nullopt;
  }
  // First the design before as it was: at its (finalized) delta, warm-started
  // from the anchors it selected and from how far its developability loop
  // moved each vertex off its membrane (the loop's result depends on where it
  // starts). Then, when that does not hold, at delta_max from the membrane.
  // The solver keeps as candidates those on a side of this layout only
  // (layout_membrane_solver), and the warm start skips the others.
  for (const Anchor& a : previous.anchors)
    if (is_selected(a.kind)) ctx.warm_anchors.push_back(a.vertex);
  if (nf > nf_before || taken_out > 0) ctx.kept_anchors = ctx.warm_anchors;  // the layout changed
  if (previous.membrane.num_vertices() == ctx.work.num_vertices() &&
      previous.equilibrium.num_vertices() == ctx.work.num_vertices())
    ctx.warm_relaxation = (previous.membrane.V - previous.equilibrium.V) / prep.diag;
  const double delta_before = std::min(ctx.params.delta_max, previous.summary.delta_pct / 100);
  result.timings.candidates = seconds_since(t);
  const auto t2 = Clock::now();
  // A cut layout's new membrane may carry the relaxation before beyond
  // delta near the new seams: its loop starts within the tether. When that
  // fails (or the layout is not cut), the other start is tried.
  ctx.warm_within_tether = nf > nf_before;
  Evaluation ev = evaluate_layout(ctx, *ps, nullptr, delta_before > 0 ? delta_before : ctx.params.delta_max);
  log_step(ctx, "relayout", *ps, &ev, ev.all_solved);
  if (!ev.all_solved && ev.developed && ctx.warm_relaxation.rows() > 0) {
    ctx.warm_within_tether = !ctx.warm_within_tether;
    ev = evaluate_layout(ctx, *ps, nullptr, delta_before > 0 ? delta_before : ctx.params.delta_max);
    log_step(ctx, "relayout", *ps, &ev, ev.all_solved);
  }
  ctx.warm_within_tether = false;
  const bool as_before = ev.all_solved;
  if (!as_before && delta_before < ctx.params.delta_max) {
    ctx.warm_relaxation.resize(0, 3);
    ev = evaluate_layout(ctx, *ps, nullptr, ctx.params.delta_max);
    log_step(ctx, "relayout", *ps, &ev, ev.all_solved);
  }
  result.timings.refine = seconds_since(t2);
  if (!ev.all_solved) {
    why = ev.membrane_feasible ? std::to_string(ev.num_unsolved()) + " of its patches are not solved any more" +
                                     unsolved_reasons(ev)
                               : "its anchors cannot hold the membrane within delta any more";
    return std::nullopt;
  }
  ctx.remember(ev);
  SearchOutcome out;
  out.best = std::move(ev);
  out.solved = true;
  // At the delta before, the finalization has been done; at delta_max, again.
  const auto t3 = Clock::now();
  if (!as_before && ctx.params.finalize && ctx.params.finalize_steps > 0) finalize_delta(ctx, *ps, out.best);
  thin_anchors(ctx, *ps, out.best);
  result.timings.finalize = seconds_since(t3);
  take_layout(*ps, out);
  result.summary.candidate_seeds = previous.summary.candidate_seeds;
  std::string how;
  if (nf > nf_before) how += ", cut by the added seams";
  if (taken_out > 0) how += ", less " + std::to_string(taken_out) + (taken_out == 1 ? " removed seam" : " removed seams");
  result.layout_note = "the layout of the design before" + how + (how.empty() ? ", its" : "; its") + " anchors and patterns solved again";
  return out;
}

// How far the anchor count can be from the best for this layout.
void bound_anchor_count(const Context& ctx, const SearchOutcome& found, DesignResult& result) {
  const DesignParams& params = ctx.params;
  if (params.bound_checks <= 0 || !found.best || !found.best->membrane_feasible || !found.layout.valid) return;
  MembraneOptions mo = membrane_options(params, membrane_delta(params, *found.best), ctx.bc, ctx.symmetry);
  mo.bound_checks = params.bound_checks;
  mo.progress = ctx.progress;
  const MembraneSolver solver = ctx.solver(TriMesh{found.vertices, ctx.work.F}, found.layout, mo);
  const MembraneStats st = solver.bound(found.best->membrane, mo);
  result.summary.anchor_lower_bound = st.lower_bound;
  result.summary.anchors_proven_optimal = st.proven_optimal;
  ctx.say("anchors", -1, "at least " + std::to_string(st.lower_bound) + " anchors for this layout (" +
                             std::to_string(found.best->membrane.num_anchors()) + " used)");
}

// Both cloths of every seam cut to one length, edge by edge (normalized units).
void match_seam_lengths(const Context& ctx, const Evaluation& ev, DesignResult& result) {
  SeamMatchOptions so;
  so.max_avg_stretch = ctx.params.max_avg_stretch;
  so.max_max_stretch = ctx.params.max_max_stretch;
  result.seam_match = match_seams(ev.develop.V, result.patterns, so);
  for (SeamMatch& m : result.seam_match.seams) m.length *= result.bbox_diagonal;
  ctx.say("patterns", -1,
          "seams matched: worst length mismatch between the two cloths " +
              fixed_pct(result.seam_match.worst_before_pct / 100) + "% -> " +
              fixed_pct(result.seam_match.worst_after_pct / 100) + "% (" +
              std::to_string(result.seam_match.patterns_matched) + " patterns moved, " +
              std::to_string(result.seam_match.patterns_kept) + " kept)");
}

// The final membrane's equations on the normalized target tn: its cables
// (input units) and the residual of the surface we export (after the
// developability loop) next to the membrane stage's.
void membrane_equations(const Context& ctx, const Evaluation& ev, const TriMesh& tn, DesignResult& result) {
  const double diag = result.bbox_diagonal, force = diag * ctx.params.prestress;
  const MembraneOptions final_mo = membrane_options(ctx.params, ev.delta, ctx.bc);
  std::vector<int> anchor_ids;
  for (const auto& a : ev.membrane.anchors) anchor_ids.push_back(a.vertex);
  result.cables = cable_spans(tn, ctx.topo, final_mo.model, anchor_ids, ev.develop.V);
  for (auto& c : result.cables) {
    c.length *= diag;
    c.chord *= diag;
    c.sag *= diag;
    c.nominal_tension *= force;
    c.max_tension *= force;
    c.mean_tension *= force;
    for (double& x : c.tension) x *= force;
  }
  result.summary.equilibrium_residual = ev.membrane.residual;
  const MembraneModel model = build_membrane_model(tn, ctx.topo, final_mo.model);
  std::vector<char> is_anchor(tn.num_vertices(), 0);
  for (const auto& a : ev.membrane.anchors) is_anchor[a.vertex] = 1;
  result.summary.exported_residual = equilibrium_residual(model, ev.develop.V, is_anchor, mean_edge_length(tn, ctx.topo));
}

// Distortion of the patterns as cut (seams matched): per patch, and the
// face-weighted mean and max as the developability loop counts them.
void measure_distortion(const Evaluation& ev, DesignResult& result) {
  double sum = 0, worst = 0;
  long faces = 0;
  for (const PatchMap& pm : result.patterns) {
    if (pm.uv.rows() == 0) continue;
    sum += pm.avg_d * pm.F.rows();
    worst = std::max(worst, pm.max_d);
    faces += pm.F.rows();
    for (PatchVerdict& v : result.patch_verdicts)
      if (v.id == pm.id) v.avg_d = pm.avg_d, v.max_d = pm.max_d;
  }
  result.summary.avg_distortion_pct = faces > 0 ? sum / faces : ev.develop.avg_d;
  result.summary.max_distortion_pct = faces > 0 ? worst : ev.develop.max_d;
}

// The best evaluation back in input units: membrane, patterns, anchors,
// cables, and what they measure (distortion, two-sided error).
void export_design(const Context& ctx, const PreparedSurface& prep, const SearchOutcome& found, DesignResult& result) {
  const DesignParams& params = ctx.params;
  const double diag = prep.diag;
  result.target = TriMesh{prep.to_input(found.vertices), ctx.work.F};
  result.layout = found.layout;
  result.layout.seam_length *= diag;
  result.paths = found.paths;
  result.feature_paths = found.features;
  if (!found.best || found.best->membrane.positions.rows() == 0) {
    result.membrane = result.target;
    result.equilibrium = result.target;
    result.patch_verdicts = found.best ? found.best->patches : std::vector<PatchVerdict>{};
    return;
  }
  const Evaluation& ev = *found.best;
  result.membrane = TriMesh{prep.to_input(ev.develop.V), ctx.work.F};
  result.equilibrium = TriMesh{prep.to_input(ev.membrane.positions), ctx.work.F};
  result.patterns = ev.develop.patches;
  if (params.match_seams) {
    const auto t = Clock::now();
    match_seam_lengths(ctx, ev, result);
    result.timings.seam_match = seconds_since(t);
  }
  for (auto& pm : result.patterns) pm.uv *= diag;
  result.anchors = ev.membrane.anchors;
  for (auto& a : result.anchors) {
    a.position = (a.position * diag + prep.centre.transpose()).eval();
    a.force *= diag;
  }
  result.patch_verdicts = ev.patches;
  membrane_equations(ctx, ev, TriMesh{found.vertices, ctx.work.F}, result);
  result.summary.delta_pct = 100.0 * ev.delta;
  result.summary.smoothness = ev.develop.smoothness.surface;
  result.summary.crease_allowance_deg = SmoothnessOptions{}.crease_allowance_deg;  // develop_options keeps the default
  result.summary.max_displacement_pct = ev.develop.max_displacement;
  measure_distortion(ev, result);
  // Two-sided error of the final membrane against the input surface.
  DistanceOptions dopt;
  dopt.threads = params.threads;
  const HausdorffResult h = two_sided_distance(TriMesh{ev.develop.V, ctx.work.F}, prep.input_n, dopt);
  result.summary.avg_error_pct = 100.0 * 0.5 * (h.a_to_b.mean + h.b_to_a.mean);
  result.summary.max_error_pct = 100.0 * h.hausdorff;
  result.summary.all_patches_valid = ev.all_solved;
}

// The counts, the verdict and its reason.
void summarize(const Context& ctx, const TriMesh& input, const SearchOutcome& found, DesignResult& result) {
  const DesignParams& params = ctx.params;
  result.summary.patches = result.layout.num_patches();
  if (!result.symmetry.group.empty()) measure_symmetry(result, ctx.topo);
  result.summary.distinct_patterns = 0;
  for (const PatchMap& pm : result.patterns) result.summary.distinct_patterns += pm.mirror_of < 0;
  result.summary.anchors = 0;
  for (const Anchor& a : result.anchors) result.summary.anchors += a.kind != AnchorKind::Edge;
  result.summary.edge_vertices = static_cast<int>(result.anchors.size()) - result.summary.anchors;
  result.summary.masts = 0;
  for (const Anchor& a : result.anchors) result.summary.masts += a.kind == AnchorKind::Mast;
  result.ground_z = params.ground == GroundMode::Height ? params.ground_height : input.V.col(2).minCoeff();
  result.summary.seam_length = result.layout.seam_length / result.bbox_diagonal;
  result.summary.paths_final = static_cast<int>(result.paths.size());
  result.summary.unsolved = found.best ? unsolved_counts(*found.best) : UnsolvedCounts{};
  result.valid = found.solved && result.summary.all_patches_valid &&
                 result.summary.max_error_pct <= 100.0 * params.delta_max * (1 + 1e-9);
  if (!result.valid) {
    result.reason = !found.failure.empty() ? found.failure
                    : !result.summary.all_patches_valid
                        ? "some patches are not solved after simplification"
                        : "the membrane deviates " + std::to_string(result.summary.max_error_pct) +
                              "% from the input, more than delta_max";
  }
}

// One design: prepare the surface, search a layout (refine, simplify,
// finalize), bound the anchor count, export the result in input units.
DesignResult design_once(const TriMesh& input, const DesignParams& params, const ProgressFn& progress,
                         const DesignResult* previous = nullptr, std::string* why_not = nullptr) {
  if (input.num_faces() == 0) throw InvalidInputError("design: the input mesh has no faces");
  Context ctx{params, progress, Clock::now(), {}, {}, {}};
  DesignResult result;
  // An edit that keeps the surface (the anchor edits) keeps its preparation;
  // one that adds a seam keeps its working mesh and field.
  const PreparedSurface* before = previous && previous->surface ? previous->surface.get() : nullptr;
  const bool reuse = before && same_prepared_surface(before->params, params);
  const bool same_mesh = reuse || (before && same_surface_but_seams(before->params, params));
  if (reuse)
    result.surface = previous->surface;
  else if (same_mesh)
    result.surface = std::make_shared<const PreparedSurface>(with_seams(*before, params));
  else
    result.surface = std::make_shared<const PreparedSurface>(prepare_surface(input, params, progress));
  const PreparedSurface& prep = *result.surface;
  ctx.work = prep.work;
  ctx.offset = prep.working_distance;
  ctx.topo = prep.topo;
  ctx.bc = boundary_conditions(prep, params);
  ctx.symmetry = prep.symmetry;
  describe_surface(prep, ctx, result);
  if (same_mesh) result.timings.working_mesh = result.timings.field = 0;

  SearchOutcome found;
  if (previous) {
    std::optional<SearchOutcome> kept = layout_search(ctx, prep, *previous, result, *why_not);
    if (!kept) return result;  // the caller designs anew
    found = std::move(*kept);
  } else {
    found = params.voronoi_regions > 0 ? voronoi_search(ctx, result) : field_search(ctx, prep, result);
  }
  bound_anchor_count(ctx, found, result);
  const auto t = Clock::now();
  export_design(ctx, prep, found, result);
  result.timings.measure = seconds_since(t);
  summarize(ctx, input, found, result);
  result.history = std::move(ctx.history);
  result.timings.total = seconds_since(ctx.start);
  result.summary.time_s = result.timings.total;
  return result;
}

}  // namespace

DesignResult design(const TriMesh& input, const DesignParams& params, const ProgressFn& progress) {
  validate(params);
  if (params.voronoi_regions > 0) {  // the baseline's Voronoi layout is not symmetric
    DesignParams plain = params;
    plain.symmetry.mode = SymmetryMode::None;
    DesignResult r = design_once(input, plain, progress);
    r.symmetry.message = "not used: a Voronoi layout is not symmetric";
    return r;
  }
  DesignResult r = design_once(input, params, progress);
  if (r.valid || r.symmetry.planes.empty()) return r;
  // Symmetry restricts the paths to orbits that keep the rules; when that
  // leaves no valid layout, an asymmetric design is better than none.
  if (progress) progress("symmetry", -1, "the symmetric design failed (" + r.reason + "); designing without symmetry");
  DesignParams plain = params;
  plain.symmetry.mode = SymmetryMode::None;
  DesignResult q = design_once(input, plain, progress);
  if (!q.valid) return r;
  q.symmetry.message = r.symmetry.message + "; not used: the symmetric design failed (" + r.reason + ")";
  q.timings.total += r.timings.total;
  q.summary.time_s = q.timings.total;
  return q;
}

DesignResult design_on_layout(const TriMesh& input, const DesignParams& params, const DesignResult& previous,
                              const ProgressFn& progress) {
  validate(params);
  const auto start = Clock::now();
  if (params.voronoi_regions == 0) {
    // The layout lives on the surface of the design before, with its symmetry
    // (none when that design dropped it).
    DesignParams p = params;
    if (previous.surface) p.symmetry = previous.surface->params.symmetry;
    std::string why;
    DesignResult r = design_once(input, p, progress, &previous, &why);
    if (why.empty()) {
      if (r.surface && previous.surface && r.surface->symmetry == previous.surface->symmetry)
        r.symmetry.message = previous.symmetry.message;
      return r;  // layout_note set by layout_search
    }
    if (progress) progress("relayout", -1, "the layout before does not hold (" + why + "); designing anew");
    DesignResult q = design(input, params, progress);
    q.layout_note = "designed anew: the layout before does not hold (" + why + ")";
    q.timings.total = seconds_since(start);
    q.summary.time_s = q.timings.total;
    return q;
  }
  DesignResult q = design(input, params, progress);
  q.layout_note = "designed anew: a Voronoi layout is not kept";
  return q;
}

AnchoredMembrane anchored_membrane(const DesignResult& d, const DesignParams& params, const std::vector<int>& selected) {
  const auto start = Clock::now();
  if (!d.surface) throw InvalidInputError("anchored_membrane: the design has no prepared surface");
  const PreparedSurface& s = *d.surface;
  const int nv = s.work.num_vertices();
  if (d.target.F != s.work.F || d.membrane.num_vertices() != nv || d.equilibrium.num_vertices() != nv)
    throw InvalidInputError("anchored_membrane: the design's membrane is not on its working mesh");
  // role: 0 none, 1 held by d (ground, rigid edge), 2 selected by d.
  std::vector<char> role(nv, 0);
  std::vector<AnchorKind> kind(nv, AnchorKind::Free);
  for (int m : s.masts) kind[m] = AnchorKind::Mast;
  for (const Anchor& a : d.anchors) role[a.vertex] = is_selected(a.kind) ? 2 : 1, kind[a.vertex] = a.kind;
  std::vector<char> keep(nv, 0);
  for (int v : selected) {
    if (v < 0 || v >= nv)
      throw InvalidInputError("anchored_membrane: vertex " + std::to_string(v) + " is not a vertex of the working mesh");
    for (int w : s.symmetry ? s.symmetry->vertex_orbit(v) : std::vector<int>{v}) keep[w] = 1;
  }
  // d's anchors stay where d holds them; the new ones are free (least squares).
  std::vector<int> anchors;
  std::vector<char> fixed;
  for (int v = 0; v < nv; ++v)
    if (role[v] == 1 || (role[v] == 2 && keep[v])) anchors.push_back(v), fixed.push_back(1);
  for (int v = 0; v < nv; ++v)
    if (keep[v] && role[v] == 0) anchors.push_back(v), fixed.push_back(0);

  const BoundaryConditions bc = boundary_conditions(s, params);
  const MembraneOptions mo = membrane_options(params, params.delta_max, bc, s.symmetry);
  // On the design's target (its seams may have moved the working mesh's vertices), normalized.
  const TriMesh tn{(d.target.V.rowwise() - s.centre) / s.diag, d.target.F};
  const Eigen::MatrixX3d held = (d.equilibrium.V.rowwise() - s.centre) / s.diag;
  const EquilibriumResult eq = equilibrium(tn, s.topo, anchors, fixed, mo.model, held);
  AnchoredMembrane out;
  out.positions = s.to_input(eq.positions) + (d.membrane.V - d.equilibrium.V);
  for (size_t k = 0; k < anchors.size(); ++k) {
    Anchor a;
    a.vertex = anchors[k];
    a.kind = kind[a.vertex];
    a.position = out.positions.row(a.vertex).transpose();
    a.force = eq.anchor_forces[k] * s.diag;
    out.anchors.push_back(a);
  }
  std::stable_partition(out.anchors.begin(), out.anchors.end(), [](const Anchor& a) { return !is_selected(a.kind); });
  out.max_deviation = d.bbox_diagonal > 0 ? (out.positions - d.target.V).rowwise().norm().maxCoeff() / d.bbox_diagonal : 0;
  out.time_s = seconds_since(start);
  return out;
}

}  // namespace velum
