#pragma once
// Text outputs of the supports stage (paper section 6.1; DESIGN.md
// "Supports"): ropes.csv, poles.csv, ropes.obj and the "supports" section of
// design.json. The functions return the text; the app writes the files.
#include <string>

#include <nlohmann/json.hpp>

#include "velum/support/supports.hpp"

namespace velum {

/// ropes.csv: one line per rope: anchor index, anchor vertex, pole index, pole
/// vertex (-1 = centre pole), attachment height above the ground, tension,
/// length, start xyz (anchor) and end xyz (attachment point). Mesh units;
/// tension in prestress x mesh units (kN for kN/m and metres).
std::string ropes_csv(const SupportResult& r);

/// poles.csv: one line per pole: index, vertex (-1 = centre pole), foot xyz,
/// height above the foot (top = highest attachment), rope count.
std::string poles_csv(const SupportResult& r);

/// ropes.obj: the poles (foot to top) and the ropes as `l` polylines, in the
/// groups "poles" and "ropes". Unused poles are drawn up to their vertex.
std::string ropes_obj(const SupportResult& r);

/// The "supports" section of design.json: options, totals, poles, ropes and
/// per-anchor kind / force / residual.
nlohmann::json supports_json(const SupportResult& r, const SupportOptions& options);

}  // namespace velum
