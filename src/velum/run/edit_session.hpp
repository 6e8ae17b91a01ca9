#pragma once
// The designer's editing session over one design (issue 23), as `velum serve`
// runs it: the input, the options before any edit, the edit list with its
// undo and redo stacks, and the design of the whole list. Every edit goes
// through apply_edits (pipeline/edits.hpp), the same code `velum design
// --edits` replays, so the editor page never computes anything itself.
//
// While editing, each edit is answered by a preview design (the design and
// its measures, without cut patterns, simulation or supports): an anchor edit
// keeps the layout and solves the anchors, membrane and patterns again
// (design_on_layout), the other edits design anew. Saving runs the whole
// `velum design` check (design_and_check) on the edited options, keeping the
// same layout, as `velum design --edits` does.
#include <nlohmann/json.hpp>
#include <vector>

#include "velum/run/checked_design.hpp"

namespace velum {

struct EditSession {
  TriMesh input;                         ///< the cleaned input surface
  CheckedDesignOptions base;             ///< the options before any edit (base.edits is not used)
  std::vector<nlohmann::json> edits;     ///< applied, oldest first, positions in input units
  std::vector<nlohmann::json> undone;    ///< the redo stack, the latest undo last
  CheckedDesign current;                 ///< the preview design of base with every edit
  /// The designs before each edit (undo; the last 32) and after each undone
  /// one (redo), so that undo and redo give them back at once and exactly.
  std::vector<CheckedDesign> before, after;
  /// The design whose layout the anchor edits keep (pipeline/edits.hpp), and
  /// the edits it is the design of.
  std::shared_ptr<const DesignResult> layout_design;
  std::vector<nlohmann::json> layout_edits;
  int revision = 0;                      ///< counts the designs shown (0 = the first)
  double solve_s = 0;                    ///< the last preview design's time
};

/// Starts a session from an edit list ({"schema": 1, "edits": [...]}, null for
/// none) and computes its first preview design. Throws InvalidInputError for a
/// bad list or options.
EditSession open_edit_session(TriMesh input, const CheckedDesignOptions& base, const nlohmann::json& edits,
                              const ProgressFn& progress = {});

/// The edit with the page's vertex indices turned into positions in input
/// units: "vertex": i (pin_anchor, remove_anchor, and remove_seam of a seam
/// the design chose), "from"/"to" vertices
/// (move_anchor), "vertices": [i, ...] (add_seam) index the current design's
/// working mesh. Throws InvalidInputError naming what is wrong.
nlohmann::json resolved_edit(const EditSession& s, const nlohmann::json& edit);

/// Appends one edit (resolved_edit first), clears the redo stack and designs
/// again. A bad edit, or one the design refuses, throws InvalidInputError and
/// leaves the session as it was.
void apply_edit(EditSession& s, const nlohmann::json& edit, const ProgressFn& progress = {});

/// Takes the last edit back (moved to the redo stack) / applies the last undone
/// one again: the design it had comes back, without designing again (undoing
/// an edit of the list the session started from designs again). False (and
/// nothing done) when there is none.
bool undo_edit(EditSession& s, const ProgressFn& progress = {});
bool redo_edit(EditSession& s, const ProgressFn& progress = {});

/// What an anchor edit would do to the membrane, at once and without
/// designing or changing the session (anchored_membrane: the current anchors
/// with the edit, no new selection, no developing): the page shows it while
/// the edit itself is designed, and while an anchor is dragged. The edit is
/// {"op": "pin_anchor" | "remove_anchor", "vertex": i} or {"op":
/// "move_anchor", "from_vertex": i, "to_vertex": j} (working-mesh vertices).
/// Answers "membrane" (3 per vertex, normalized as the state's view),
/// "vertex_error_pct", "anchor_positions" (normalized), "anchor_kind" (as the
/// view's), "anchor_vertex", "max_vertex_error_pct" (max |v - t|), "delta_pct", "within_delta",
/// "solve_s" and "revision" (of the design it previews from). Throws
/// InvalidInputError for any other edit, naming what is wrong.
nlohmann::json preview_edit(const EditSession& s, const nlohmann::json& edit);

/// The applied edits as an edit list (edits.json).
nlohmann::json edit_list(const EditSession& s);

/// What the editor page shows: "view" (report/html viewer_data of the preview,
/// coordinates normalized), "vertices" (the working mesh in input units, 3 per
/// vertex, for picking), "anchor_vertex" (per anchor), "valid", "reason",
/// "summary", "patches" (design.json's per-patch verdicts), "edits",
/// "can_undo", "can_redo", "revision", "solve_s", "layout" (design_on_layout's
/// note: whether the layout was kept).
nlohmann::json session_state(const EditSession& s);

/// The whole `velum design` run on the edited options (patterns, simulation,
/// supports as base asks), with the edit list; write it with
/// write_design_folder.
CheckedDesign checked_session_design(const EditSession& s, const ProgressFn& progress = {}, const LogFn& log = {});

}  // namespace velum
