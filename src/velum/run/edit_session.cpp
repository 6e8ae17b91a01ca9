#include "velum/run/edit_session.hpp"

#include <algorithm>
#include <cmath>

#include "velum/core/errors.hpp"
#include "velum/core/timing.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/pipeline/stages.hpp"
#include "velum/report/html.hpp"

namespace velum {

namespace {

constexpr size_t kKeptDesigns = 32;  // designs kept for undo (each a few MB on 16k faces)

nlohmann::json list_of(const std::vector<nlohmann::json>& edits) {
  return {{"schema", 1}, {"edits", edits}};
}

// The edits before the trailing ones that keep the layout.
std::vector<nlohmann::json> layout_prefix(const std::vector<nlohmann::json>& edits) {
  size_t k = edits.size();
  while (k > 0 && keeps_layout(edits[k - 1])) --k;
  return {edits.begin(), edits.begin() + static_cast<long>(k)};
}

// The options of edits applied to base; edits that keep the layout keep the
// one the session has for the edits before them, when it has it.
CheckedDesignOptions edited_options(const EditSession& s, const std::vector<nlohmann::json>& edits) {
  CheckedDesignOptions o = s.base;
  o.params = s.base.params;
  o.edits = list_of(edits);
  apply_edits(o.edits, o.params, "edit list");
  o.layout_params = layout_params(o.edits, s.base.params, "edit list");
  if (o.layout_params && s.layout_design && s.layout_edits == layout_prefix(edits)) o.layout_design = s.layout_design;
  return o;
}

// The preview design of edits: the design and its measures only.
void redesign(EditSession& s, const std::vector<nlohmann::json>& edits, const ProgressFn& progress) {
  CheckedDesignOptions o = edited_options(s, edits);
  o.patterns = false;
  o.simulate = false;
  o.supports = false;
  validate(o);
  const auto start = Clock::now();
  CheckedDesign d = design_and_check(s.input, o, progress);
  s.solve_s = seconds_since(start);
  // The layout the next anchor edits keep: this design's own after an edit
  // that laid the surface out anew, else the one it kept.
  s.layout_design = d.layout_design ? d.layout_design : std::make_shared<const DesignResult>(d.result);
  s.layout_edits = layout_prefix(edits);
  s.current = std::move(d);
  s.edits = edits;
  ++s.revision;
}

int vertex_index(const EditSession& s, const nlohmann::json& v, const std::string& where) {
  const int n = s.current.result.target.num_vertices();
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() >= n)
    throw InvalidInputError(where + ": a vertex is an index from 0 to " + std::to_string(n - 1) + ", not " + v.dump());
  return v.get<int>();
}

nlohmann::json position_json(const EditSession& s, int v) {
  const Vec3 p = s.current.result.target.vertex(v);
  return {p.x(), p.y(), p.z()};
}

}  // namespace

EditSession open_edit_session(TriMesh input, const CheckedDesignOptions& base, const nlohmann::json& edits,
                              const ProgressFn& progress) {
  EditSession s;
  s.input = std::move(input);
  s.base = base;
  s.base.edits = nullptr;
  std::vector<nlohmann::json> list;
  if (!edits.is_null()) {
    DesignParams check = base.params;
    apply_edits(edits, check, "edits.json");  // names the bad edit
    list = edits["edits"].get<std::vector<nlohmann::json>>();
  }
  redesign(s, list, progress);
  s.revision = 0;
  return s;
}

nlohmann::json resolved_edit(const EditSession& s, const nlohmann::json& edit) {
  if (!edit.is_object() || !edit.contains("op") || !edit["op"].is_string())
    throw InvalidInputError("edit: expected an object with \"op\"");
  nlohmann::json e = edit;
  const std::string op = e["op"];
  const std::string where = "edit " + op;
  auto replace = [&](const char* from, const char* to) {
    if (!e.contains(from)) return;
    if (e.contains(to)) throw InvalidInputError(where + ": give \"" + std::string(from) + "\" or \"" + to + "\", not both");
    e[to] = position_json(s, vertex_index(s, e[from], where));
    e.erase(from);
  };
  if (op == "pin_anchor" || op == "remove_anchor" || (op == "remove_seam" && e.contains("vertex"))) {
    replace("vertex", "position");
  } else if (op == "move_anchor") {
    replace("from_vertex", "from");
    replace("to_vertex", "to");
  } else if ((op == "add_seam" || op == "remove_seam") && e.contains("vertices")) {
    if (e.contains("points")) throw InvalidInputError(where + ": give \"vertices\" or \"points\", not both");
    if (!e["vertices"].is_array()) throw InvalidInputError(where + ": \"vertices\" is a list of vertex indices");
    nlohmann::json points = nlohmann::json::array();
    for (const auto& v : e["vertices"]) points.push_back(position_json(s, vertex_index(s, v, where)));
    e["points"] = points;
    e.erase("vertices");
  }
  return e;
}

void apply_edit(EditSession& s, const nlohmann::json& edit, const ProgressFn& progress) {
  std::vector<nlohmann::json> edits = s.edits;
  edits.push_back(resolved_edit(s, edit));
  DesignParams check = s.base.params;
  apply_edits(list_of(edits), check, "edit list");  // before the long work; names the bad edit
  CheckedDesign previous = s.current;
  redesign(s, edits, progress);                     // throws before changing s
  s.before.push_back(std::move(previous));
  // The oldest designs go first: undoing past them designs again.
  if (s.before.size() > kKeptDesigns) s.before.erase(s.before.begin());
  s.undone.clear();
  s.after.clear();
}

bool undo_edit(EditSession& s, const ProgressFn& progress) {
  if (s.edits.empty()) return false;
  std::vector<nlohmann::json> edits = s.edits;
  nlohmann::json last = edits.back();
  edits.pop_back();
  CheckedDesign now = s.current;
  if (s.before.empty()) {  // an edit of the list the session started from: designed again
    redesign(s, edits, progress);
  } else {
    s.current = std::move(s.before.back());
    s.before.pop_back();
    s.edits = std::move(edits);
    s.solve_s = 0;
    ++s.revision;
  }
  s.after.push_back(std::move(now));
  s.undone.push_back(std::move(last));
  return true;
}

bool redo_edit(EditSession& s, const ProgressFn&) {
  if (s.undone.empty()) return false;
  s.edits.push_back(s.undone.back());
  s.undone.pop_back();
  s.before.push_back(std::move(s.current));
  s.current = std::move(s.after.back());
  s.after.pop_back();
  s.solve_s = 0;
  ++s.revision;
  return true;
}

nlohmann::json preview_edit(const EditSession& s, const nlohmann::json& edit) {
  if (!edit.is_object() || !edit.contains("op") || !edit["op"].is_string())
    throw InvalidInputError("preview: expected an object with \"op\"");
  const std::string op = edit["op"];
  const std::string where = "preview " + op;
  const DesignResult& r = s.current.result;
  std::vector<int> selected;
  for (const Anchor& a : r.anchors)
    if (is_selected(a.kind)) selected.push_back(a.vertex);
  auto vertex = [&](const char* key) {
    if (!edit.contains(key)) throw InvalidInputError(where + ": \"" + std::string(key) + "\" (a vertex index) is missing");
    return vertex_index(s, edit[key], where);
  };
  auto drop = [&](int v) {
    std::vector<int> orbit{v};
    if (r.surface && r.surface->symmetry) orbit = r.surface->symmetry->vertex_orbit(v);
    selected.erase(std::remove_if(selected.begin(), selected.end(),
                                  [&](int a) { return std::find(orbit.begin(), orbit.end(), a) != orbit.end(); }),
                   selected.end());
  };
  if (op == "pin_anchor") {
    selected.push_back(vertex("vertex"));
  } else if (op == "remove_anchor") {
    drop(vertex("vertex"));
  } else if (op == "move_anchor") {
    const int from = vertex("from_vertex"), to = vertex("to_vertex");
    drop(from);
    selected.push_back(to);
  } else {
    throw InvalidInputError(where + ": a preview is of an anchor edit (pin_anchor, remove_anchor, move_anchor)");
  }
  const DesignParams params = edited_options(s, s.edits).params;
  const AnchoredMembrane m = anchored_membrane(r, params, selected);
  const ViewerFrame frame = viewer_frame(r.target);  // the state's view's (report/html viewer_data)
  nlohmann::json membrane = nlohmann::json::array(), error = nlohmann::json::array();
  for (int v = 0; v < m.positions.rows(); ++v) {
    frame.append(m.positions.row(v).transpose(), membrane);
    error.push_back(std::round(1e6 * (m.positions.row(v) - r.target.V.row(v)).norm() / r.bbox_diagonal) / 1e4);
  }
  nlohmann::json positions = nlohmann::json::array(), kinds = nlohmann::json::array(), vertices = nlohmann::json::array();
  for (const Anchor& a : m.anchors) {
    frame.append(a.position, positions);
    kinds.push_back(viewer_anchor_kind(a.kind));
    vertices.push_back(a.vertex);
  }
  const double delta = params.delta_max;
  return {{"membrane", std::move(membrane)},
          {"vertex_error_pct", std::move(error)},
          {"anchor_positions", std::move(positions)},
          {"anchor_kind", std::move(kinds)},
          {"anchor_vertex", std::move(vertices)},
          {"max_vertex_error_pct", 100 * m.max_deviation},
          {"delta_pct", 100 * delta},
          {"within_delta", m.max_deviation <= delta},
          {"solve_s", m.time_s},
          {"revision", s.revision}};
}

nlohmann::json edit_list(const EditSession& s) { return list_of(s.edits); }

nlohmann::json session_state(const EditSession& s) {
  const DesignResult& r = s.current.result;
  const nlohmann::json& doc = s.current.doc;
  nlohmann::json vertices = nlohmann::json::array(), anchor_vertex = nlohmann::json::array();
  for (int v = 0; v < r.target.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) vertices.push_back(r.target.V(v, k));
  for (const Anchor& a : r.anchors) anchor_vertex.push_back(a.vertex);
  const nlohmann::json& params = doc["params"];
  return {
      {"view", viewer_data(r)},
      {"vertices", std::move(vertices)},
      {"anchor_vertex", std::move(anchor_vertex)},
      {"valid", r.valid},
      {"reason", r.reason},
      {"summary", doc["summary"]},
      {"patches", doc["patches"]},
      {"params",
       {{"delta", params["delta_max"]},
        {"edges", params["edges"]},
        {"cable_tension", params["cable_tension"]},
        {"pinned_anchors", params["pinned_anchors"]},
        {"removed_anchors", params["removed_anchors"]},
        {"added_seams", params["added_seams"]},
        {"removed_seams", params["removed_seams"]}}},
      {"edits", s.edits},
      {"can_undo", !s.edits.empty()},
      {"can_redo", !s.undone.empty()},
      {"revision", s.revision},
      {"solve_s", s.solve_s},
      {"layout", s.current.doc.value("layout", "")},
  };
}

CheckedDesign checked_session_design(const EditSession& s, const ProgressFn& progress, const LogFn& log) {
  return design_and_check(s.input, edited_options(s, s.edits), progress, log);
}

}  // namespace velum
