#include "velum/pipeline/edits.hpp"

#include <algorithm>
#include <cmath>

#include "velum/core/errors.hpp"

namespace velum {

namespace {

Vec3 point_of(const nlohmann::json& x, const std::string& where) {
  if (!x.is_array() || x.size() != 3) throw InvalidInputError(where + ": a point is [x, y, z]");
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    if (!x[k].is_number() || !std::isfinite(x[k].get<double>()))
      throw InvalidInputError(where + ": a point must be 3 finite numbers");
    p[k] = x[k].get<double>();
  }
  return p;
}

Vec3 position_of(const nlohmann::json& e, const std::string& where) {
  if (!e.contains("position") || !e["position"].is_array() || e["position"].size() != 3)
    throw InvalidInputError(where + ": needs \"position\": [x, y, z]");
  return point_of(e["position"], where);
}

std::vector<Vec3> points_of(const nlohmann::json& e, const std::string& where) {
  if (!e.contains("points") || !e["points"].is_array() || e["points"].size() < 2)
    throw InvalidInputError(where + ": needs \"points\": [[x, y, z], ...], two or more, from boundary to boundary");
  std::vector<Vec3> points;
  for (const auto& x : e["points"]) points.push_back(point_of(x, where));
  return points;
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
      throw InvalidInputError(where + ": needs \"op\": pin_anchor, remove_anchor, move_anchor, add_seam, remove_seam or set");
    const std::string op = e["op"];
    if (op == "pin_anchor") {
      const Vec3 x = position_of(e, where);
      if (!take_back(p.removed_anchors, x)) p.pinned_anchors.push_back(x);
    } else if (op == "remove_anchor") {
      const Vec3 x = position_of(e, where);
      if (!take_back(p.pinned_anchors, x)) p.removed_anchors.push_back(x);
    } else if (op == "move_anchor") {  // no anchor at from (or its pin taken back), one at to
      const Vec3 from = point_of(e.value("from", nlohmann::json()), where + ": \"from\"");
      const Vec3 to = point_of(e.value("to", nlohmann::json()), where + ": \"to\"");
      if (!take_back(p.pinned_anchors, from)) p.removed_anchors.push_back(from);
      if (!take_back(p.removed_anchors, to)) p.pinned_anchors.push_back(to);
    } else if (op == "add_seam") {
      const std::string trace = e.value("trace", "straight");
      if (trace != "straight" && trace != "field")
        throw InvalidInputError(where + ": \"trace\" is \"straight\" (the shortest path, the default) or \"field\"");
      p.added_seams.push_back({points_of(e, where), trace == "field"});
    } else if (op == "remove_seam" && e.contains("position")) {  // a seam the design chose: none through here
      p.removed_seams.push_back(position_of(e, where));
    } else if (op == "remove_seam") {  // takes back an added seam: the one with these points
      const std::vector<Vec3> points = points_of(e, where);
      const auto same = [&](const AddedSeam& seam) {
        const std::vector<Vec3>& q = seam.points;
        return q.size() == points.size() &&
               std::equal(q.begin(), q.end(), points.begin(), [](const Vec3& a, const Vec3& b) { return (a - b).norm() <= 1e-12 * (1 + a.norm()); });
      };
      const auto it = std::find_if(p.added_seams.begin(), p.added_seams.end(), same);
      if (it == p.added_seams.end())
        throw InvalidInputError(where + ": remove_seam takes back an added seam; no added seam has these points");
      p.added_seams.erase(it);
    } else if (op == "set") {
      set_values(e, p, where);
    } else {
      throw InvalidInputError(where + ": unknown op '" + op + "' (expected pin_anchor, remove_anchor, move_anchor, add_seam, remove_seam or set)");
    }
  }
  params = std::move(p);
}

bool keeps_layout(const nlohmann::json& edit) {
  if (!edit.is_object()) return false;
  const std::string op = edit.value("op", "");
  if (op == "pin_anchor" || op == "remove_anchor" || op == "move_anchor" || op == "add_seam") return true;
  if (op == "remove_seam") return edit.contains("position");  // a seam of the kept layout, not an added one
  if (op != "set") return false;
  for (const auto& [key, value] : edit.items())
    if (key != "op" && key != "cable_tension") return false;
  return true;
}

std::optional<DesignParams> layout_params(const nlohmann::json& doc, const DesignParams& params,
                                          const std::string& source) {
  DesignParams check = params;
  apply_edits(doc, check, source);  // a bad list throws here, naming the edit
  const nlohmann::json& edits = doc["edits"];
  size_t prefix = edits.size();  // the edits before the trailing layout-keeping ones
  while (prefix > 0 && keeps_layout(edits[prefix - 1])) --prefix;
  if (prefix == edits.size()) return std::nullopt;
  nlohmann::json head = doc;
  head["edits"] = nlohmann::json(std::vector<nlohmann::json>(edits.begin(), edits.begin() + static_cast<long>(prefix)));
  DesignParams p = params;
  apply_edits(head, p, source);
  return p;
}

}  // namespace velum
