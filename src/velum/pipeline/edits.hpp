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
//     {"op": "remove_seam", "points": [[x, y, z], ...]}, takes back the added seam with these points
//     {"op": "set", "delta": 0.03, "edges": "free", "cable_tension": 2.5}
//   ]}
//
// Positions are in input units (DesignParams::pinned_anchors, removed_anchors,
// added_seams say what they do). Pinning a removed position (or removing a
// pinned one) takes the earlier edit back. Seams the design itself chose are
// not removed by an edit (yet): their layout changes with every other edit.
#include <nlohmann/json.hpp>
#include <string>

#include "velum/pipeline/design.hpp"

namespace velum {

/// Applies the edits of doc to params in order. Throws InvalidInputError
/// naming source and the edit ("edits.json: edit 2: unknown op 'drop'")
/// when doc is not an edit list; params is then unchanged.
void apply_edits(const nlohmann::json& doc, DesignParams& params, const std::string& source);

}  // namespace velum
