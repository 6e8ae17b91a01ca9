#include "velum/pipeline/edits.hpp"

#include <algorithm>
#include <cmath>

#include "velum/core/errors.hpp"

namespace velum {

namespace {

Vec3 position_of(const nlohmann::json& e, const std::string& where) {
  const auto it = e.find("position");
  if (it == e.end() || !it->is_array() || it->size() != 3)
    throw InvalidInputError(where + ": needs \"position\": [x, y, z]");
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    if (!(*it)[k].is_number() || !std::isfinite((*it)[k].get<double>()))
      throw InvalidInputError(where + ": the position must be 3 finite numbers");
    p[k] = (*it)[k].get<double>();
  }
  return p;
}

// Removes p from points (an earlier edit taken back); true when it was there.
bool take_back(std::vector<Vec3>& points, const Vec3& p) {
  const auto it = std::find_if(points.begin(), points.end(), [&](const Vec3& q) { return (q - p).norm() <= 1e-12 * (1 + p.norm()); });
  if (it == points.end()) return false;
  points.erase(it);
  return true;
}

void set_values(const nlohmann::json& e, DesignParams& p, const std::string& where) {
  for (const auto& [key, value] : e.items()) {
    if (key == "op") continue;
    if (key == "delta" && value.is_number()) {
      p.delta_max = value.get<double>();
    } else if (key == "edges" && value.is_string() && (value == "cable" || value == "free")) {
      p.edges = value == "free" ? EdgeModel::Free : EdgeModel::Cable;
    } else if (key == "cable_tension" && value.is_number() && value.get<double>() >= 0) {
      p.cable_tension = value.get<double>();
    } else {
      throw InvalidInputError(where + ": cannot set \"" + key + "\" to " + value.dump() +
                              " (set takes delta, a number; edges, \"cable\" or \"free\"; cable_tension, >= 0)");
    }
  }
}

}  // namespace

void apply_edits(const nlohmann::json& doc, DesignParams& params, const std::string& source) {
  if (!doc.is_object() || doc.value("schema", 0) != 1 || !doc.contains("edits") || !doc["edits"].is_array())
    throw InvalidInputError(source + ": not an edit list of velum (expected {\"schema\": 1, \"edits\": [...]})");
  DesignParams p = params;
  int k = 0;
  for (const auto& e : doc["edits"]) {
    const std::string where = source + ": edit " + std::to_string(++k);
    if (!e.is_object() || !e.contains("op") || !e["op"].is_string())
      throw InvalidInputError(where + ": needs \"op\": pin_anchor, remove_anchor or set");
    const std::string op = e["op"];
    if (op == "pin_anchor") {
      const Vec3 x = position_of(e, where);
      if (!take_back(p.removed_anchors, x)) p.pinned_anchors.push_back(x);
    } else if (op == "remove_anchor") {
      const Vec3 x = position_of(e, where);
      if (!take_back(p.pinned_anchors, x)) p.removed_anchors.push_back(x);
    } else if (op == "set") {
      set_values(e, p, where);
    } else {
      throw InvalidInputError(where + ": unknown op '" + op + "' (expected pin_anchor, remove_anchor or set)");
    }
  }
  params = std::move(p);
}

}  // namespace velum
