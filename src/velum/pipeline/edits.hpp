#pragma once
// The designer's edits of a design (issue 23): an ordered list, saved in the
// design folder as edits.json and replayed by `velum design --edits FILE`, so
// that edits are reproducible and scriptable.
//
//   {"schema": 1, "edits": [
//     {"op": "pin_anchor",    "position": [x, y, z]},   an anchor at the vertex nearest to it
//     {"op": "remove_anchor", "position": [x, y, z]},   no anchor at the vertex nearest to it
//     {"op": "move_anchor", "from": [x, y, z], "to": [x, y, z]},  remove_anchor from, pin_anchor to
//     {"op": "add_seam", "points": [[x, y, z], ...]},    a seam through them, boundary to boundary
//                                        ("trace": "field": along the cross field between them)
//     {"op": "remove_seam", "points": [[x, y, z], ...]}, takes back the added seam with these points
//     {"op": "remove_seam", "position": [x, y, z]},      no seam of the design through the vertex nearest to it
//     {"op": "set", "delta": 0.03, "edges": "free", "cable_tension": 2.5}
//   ]}
//
// The anchor edits (pin_anchor, remove_anchor, move_anchor, and a set of
// cable_tension alone), add_seam and remove_seam of a design's seam (by
// "position") keep the layout: the seams stay where the last other edit (or
// the first design) put them, an added seam cuts the patches it crosses, a
// removed one merges the two beside it, and only the anchors, the membrane
// and the patterns are solved again (design_on_layout), unless that layout no
// longer holds. The other edits (remove_seam of an added seam, a set of delta
// or edges) lay the surface out anew.
//
// Positions are in input units (DesignParams::pinned_anchors, removed_anchors,
// added_seams say what they do). Pinning a removed position (or removing a
// pinned one) takes the earlier edit back.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "velum/pipeline/design.hpp"

namespace velum {

/// Applies the edits of doc to params in order. Throws InvalidInputError
/// naming source and the edit ("edits.json: edit 2: unknown op 'drop'")
/// when doc is not an edit list; params is then unchanged.
void apply_edits(const nlohmann::json& doc, DesignParams& params, const std::string& source);

/// True for the edits that keep the layout (see above).
bool keeps_layout(const nlohmann::json& edit);

/// The parameters after the edits up to the last one that lays the surface
/// out anew, when edits that keep the layout follow it: the design of these
/// parameters gives the layout the following edits keep. nullopt when the
/// list is empty or ends with an edit that lays the surface out anew. Throws
/// as apply_edits.
std::optional<DesignParams> layout_params(const nlohmann::json& doc, const DesignParams& params,
                                          const std::string& source);

}  // namespace velum
