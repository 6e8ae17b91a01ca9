#include "velum/report/design_files.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>

#include "velum/core/errors.hpp"
#include "velum/mesh/io.hpp"

namespace velum {

using nlohmann::json;

void write_json(const std::string& path, const json& j) { write_file(path, j.dump(2) + "\n", "write_json"); }

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

namespace {

const char* ground_name(GroundMode g) {
  switch (g) {
    case GroundMode::None: return "none";
    case GroundMode::Auto: return "auto";
    case GroundMode::Height: return "height";
  }
  return "none";
}


const char* symmetry_mode_name(SymmetryMode m) {
  switch (m) {
    case SymmetryMode::Auto: return "auto";
    case SymmetryMode::None: return "none";
    case SymmetryMode::X: return "x";
    case SymmetryMode::Y: return "y";
    case SymmetryMode::XY: return "xy";
    case SymmetryMode::Planes: return "planes";
  }
  return "auto";
}

json symmetry_json(const DesignResult& r) {
  const DesignSymmetry& s = r.symmetry;
  json planes = json::array();
  for (size_t i = 0; i < s.planes.size(); ++i)
    planes.push_back({{"normal", vec_json(s.planes[i].normal)},
                      {"offset", s.planes[i].offset},
                      {"input_mirror_distance_pct", i < s.distance.size() ? 100.0 * s.distance[i] : 0.0}});
  json pairs = json::array();  // [patch, its image, mirrored]
  for (const auto& pm : r.patterns)
    if (pm.mirror_of >= 0) pairs.push_back({pm.mirror_of, pm.id, pm.mirrored});
  return {{"planes", planes},
          {"message", s.message},
          {"working_mesh_rebuilt", s.rebuilt},
          {"working_mesh_change_pct", 100.0 * s.working_change},
          {"seam_mismatch_pct", 100.0 * s.seam_mismatch},
          {"unmatched_anchors", s.unmatched_anchors},
          {"distinct_patterns", r.summary.distinct_patterns},
          {"mirror_pairs", pairs}};
}

json boundary_spec_json(const BoundarySpec& b) {
  json given = json::object();
  for (const auto& [loop, support] : b.loops) given[std::to_string(loop)] = loop_support_name(support);
  return {{"auto", b.auto_rings}, {"ring_size", b.ring_size}, {"loops", given}};
}

json boundary_loops_json(const std::vector<BoundaryLoop>& loops) {
  json out = json::array();
  for (const BoundaryLoop& b : loops)
    out.push_back({{"loop", b.index},
                   {"vertices", b.vertices},
                   {"length", b.length},
                   {"size_pct", 100.0 * b.size},
                   {"outer", b.outer},
                   {"on_ground", b.on_ground},
                   {"support", loop_support_name(b.support)},
                   {"reason", b.reason}});
  return out;
}

json points_json(const std::vector<Vec3>& points) {
  json a = json::array();
  for (const Vec3& x : points) a.push_back(vec_json(x));
  return a;
}

json params_json(const DesignParams& p) {
  return {
      {"delta_max", p.delta_max},
      {"membrane_share", p.membrane_share},
      {"max_avg_stretch", p.max_avg_stretch},
      {"max_max_stretch", p.max_max_stretch},
      {"bending_length", p.bending_length},
      {"bending_smoothing", p.bending_smoothing},
      {"w_anchor", p.w_anchor},
      {"bound_checks", p.bound_checks},
      {"anchor_spacing", p.anchor_spacing},
      {"ground", ground_name(p.ground)},
      {"ground_height", p.ground_height},
      {"edges", p.edges == EdgeModel::Cable ? "cable" : "free"},
      {"boundary", boundary_spec_json(p.boundary)},
      {"crease_angle_deg", p.crease_angle_deg},
      {"match_seams", p.match_seams},
      {"cable_tension", p.cable_tension},
      {"prestress", p.prestress},
      {"anchor_solver", p.anchor_solver == AnchorSolver::Exact ? "exact" : "fast"},
      {"field_alignment", p.field_alignment},
      {"num_seeds", p.num_seeds},
      {"seed", p.seed},
      {"max_paths", p.max_paths},
      {"voronoi_regions", p.voronoi_regions},
      {"time_limit_s", p.time_limit_s},
      {"simplify", p.simplify},
      {"finalize", p.finalize},
      {"finalize_steps", p.finalize_steps},
      {"anchor_descent", p.anchor_descent},
      {"threads", p.threads},
      {"symmetry", symmetry_mode_name(p.symmetry.mode)},
      {"pinned_anchors", points_json(p.pinned_anchors)},
      {"removed_anchors", points_json(p.removed_anchors)},
      {"added_seams",
       [&] {
         json seams = json::array();
         for (const auto& seam : p.added_seams) seams.push_back(points_json(seam.points));
         return seams;
       }()},
      {"added_seam_traces",
       [&] {
         json traces = json::array();
         for (const auto& seam : p.added_seams) traces.push_back(seam.along_field ? "field" : "straight");
         return traces;
       }()},
      {"removed_seams", points_json(p.removed_seams)},
      {"working_mesh",
       {{"mode", p.working.mode == WorkingMeshMode::force  ? "force"
                 : p.working.mode == WorkingMeshMode::skip ? "skip"
                                                           : "auto"},
        {"max_vertices", p.working.max_vertices},
        {"edge_length_rel", p.working.edge_length_rel}}},
  };
}

void check(std::ostream& out, const std::string& path) {
  out.flush();
  if (!out) throw IOError("write_design_files: cannot write " + path);
}

}  // namespace

Eigen::Vector3i patch_color(int i) {
  // Golden-ratio hues, alternating lightness; deterministic.
  const double h = std::fmod(0.13 + 0.618033988749895 * i, 1.0);
  const double s = 0.55, v = (i % 2) ? 0.80 : 0.95;
  const double c = v * s, x = c * (1 - std::fabs(std::fmod(h * 6, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h * 6) % 6) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {int(std::lround(255 * (r + m))), int(std::lround(255 * (g + m))), int(std::lround(255 * (b + m)))};
}

json smoothness_json(const SmoothnessStats& s) {
  return {{"smooth", s.smooth},
          {"mean_bend_deg", s.mean_deg},
          {"p99_bend_deg", s.p99_deg},
          {"max_bend_deg", s.max_deg},
          {"reference_mean_bend_deg", s.reference_mean_deg},
          {"reference_p99_bend_deg", s.reference_p99_deg},
          {"mean_limit_deg", s.mean_limit_deg},
          {"creased_edges", s.creased},
          {"interior_edges", s.edges},
          {"feature_edges", s.feature_edges},
          {"creased_share", s.crease_share}};
}

json summary_json(const DesignSummary& s) {
  return {
      {"patches", s.patches},
      {"anchors", s.anchors},
      {"edge_vertices", s.edge_vertices},
      {"masts", s.masts},
      {"seam_cables", s.seam_cables},
      {"avg_error_pct", s.avg_error_pct},
      {"max_error_pct", s.max_error_pct},
      {"avg_distortion_pct", s.avg_distortion_pct},
      {"max_distortion_pct", s.max_distortion_pct},
      {"delta_pct", s.delta_pct},
      {"seam_length", s.seam_length},
      {"all_patches_valid", s.all_patches_valid},
      {"equilibrium_residual", s.equilibrium_residual},
      {"exported_surface_residual", s.exported_residual},
      {"smoothness", smoothness_json(s.smoothness)},
      {"crease_allowance_deg", s.crease_allowance_deg},
      {"max_displacement_pct", s.max_displacement_pct},
      {"paths_inserted", s.paths_inserted},
      {"paths_final", s.paths_final},
      {"unsolved",
       {{"not_disks", s.unsolved.not_disks},
        {"beyond_delta", s.unsolved.beyond_delta},
        {"not_bijective", s.unsolved.not_bijective},
        {"creased", s.unsolved.creased},
        {"stretch", s.unsolved.stretch}}},
      {"candidate_seeds", s.candidate_seeds},
      {"working_mesh_distance_pct", s.working_mesh_distance_pct},
      {"cable_tension", s.cable_tension},
      {"symmetry_planes", s.symmetry_planes},
      {"distinct_patterns", s.distinct_patterns},
      {"anchor_lower_bound", s.anchor_lower_bound},
      // null without a bound (--bound-checks 0): a gap of 0 would read as proven
      {"anchor_gap", s.anchor_lower_bound > 0 && s.anchors > 0
                         ? json(double(s.anchors - s.anchor_lower_bound) / s.anchors)
                         : json(nullptr)},
      {"anchors_proven_optimal", s.anchors_proven_optimal},
      {"time_s", s.time_s},
  };
}

json design_json(const DesignResult& r, const DesignInput& input, const DesignParams& params,
                 const std::string& version) {
  json patches = json::array();
  for (const auto& p : r.patch_verdicts)
    patches.push_back({{"id", p.id},
                       {"faces", p.faces},
                       {"corners", p.corners},
                       {"valid", p.solved},
                       {"topology_ok", p.topology_ok},
                       {"bijective", p.bijective},
                       {"avg_distortion_pct", p.avg_d},
                       {"max_distortion_pct", p.max_d},
                       {"max_vertex_deviation_pct", 100.0 * p.max_error},  // vs the working mesh, not two-sided
                       {"smoothness", smoothness_json(p.smoothness)},
                       {"message", p.message}});
  json anchors = json::array();
  for (const auto& a : r.anchors)
    anchors.push_back({{"vertex", a.vertex},
                       {"position", vec_json(a.position)},
                       {"kind", anchor_kind_name(a.kind)},
                       {"force", vec_json(a.force)},
                       {"force_norm", a.force.norm()}});
  json cables = json::array();
  for (const auto& c : r.cables)
    cables.push_back({{"kind", c.seam_cable >= 0 ? "seam" : "edge"},
                      {"loop", c.loop},
                      {"seam_cable", c.seam_cable},
                      {"start_anchor_vertex", c.start_anchor},
                      {"end_anchor_vertex", c.end_anchor},
                      {"vertices", c.vertices.size()},
                      {"vertex_ids", c.vertices},
                      {"length", c.length},
                      {"chord", c.chord},
                      {"sag", c.sag},
                      {"tension", c.nominal_tension},
                      {"max_tension", c.max_tension}});
  json matched = json::array();
  for (const SeamMatch& m : r.seam_match.seams)
    matched.push_back({{"patches", {m.patch_a, m.patch_b}},
                       {"edges", m.edges},
                       {"length", m.length},
                       {"length_mismatch_before_pct", m.length_mismatch_before_pct},
                       {"length_mismatch_pct", m.length_mismatch_after_pct},
                       {"edge_mismatch_before_pct", m.edge_mismatch_before_pct},
                       {"edge_mismatch_pct", m.edge_mismatch_after_pct}});
  const json seam_match = {{"worst_length_mismatch_before_pct", r.seam_match.worst_before_pct},
                           {"worst_length_mismatch_pct", r.seam_match.worst_after_pct},
                           {"patterns_matched", r.seam_match.patterns_matched},
                           {"patterns_kept", r.seam_match.patterns_kept},
                           {"seams", std::move(matched)}};
  json history = json::array();
  for (const auto& s : r.history)
    history.push_back({{"stage", s.stage},
                       {"paths", s.paths},
                       {"patches", s.patches},
                       {"solved", s.solved},
                       {"anchors", s.anchors},
                       {"delta_pct", 100.0 * s.delta},
                       {"accepted", s.accepted}});
  json timings = {{"working_mesh", r.timings.working_mesh}, {"field", r.timings.field},
                  {"candidates", r.timings.candidates},     {"refine", r.timings.refine},
                  {"simplify", r.timings.simplify},         {"finalize", r.timings.finalize},
                  {"measure", r.timings.measure},           {"seam_match", r.timings.seam_match},
                  {"total", r.timings.total}};
  json history_times = json::array();
  for (const auto& s : r.history) history_times.push_back(s.time_s);
  timings["history"] = history_times;
  json doc = {
      {"schema", 1},
      {"version", version},
      {"valid", r.valid},
      {"reason", r.reason},
      {"input",
       {{"path", input.path},
        {"vertices", input.vertices},
        {"faces", input.faces},
        {"bbox_diagonal", input.bbox_diagonal},
        {"units", input.units},
        {"warnings", input.warnings}}},
      {"working_mesh",
       {{"remeshed", r.remeshed},
        {"reason", r.working_mesh_reason},
        {"vertices", r.target.num_vertices()},
        {"faces", r.target.num_faces()},
        {"distance_to_input_pct", r.summary.working_mesh_distance_pct}}},
      {"symmetry", symmetry_json(r)},
      {"params", params_json(params)},
      {"summary", summary_json(r.summary)},
      {"patches", patches},
      {"anchors", anchors},
      {"cables", cables},
      {"seam_match", seam_match},
      {"boundary_loops", boundary_loops_json(r.boundary_loops)},
      {"history", history},
      {"timings_s", timings},
  };
  if (!input.command.empty()) doc["input"]["command"] = input.command;
  return doc;
}

void pattern_uv_layout(const DesignResult& r, Eigen::MatrixX2d& uv, Eigen::MatrixX3i& uv_faces) {
  int total = 0;
  for (const auto& p : r.patterns) total += static_cast<int>(p.uv.rows());
  uv.resize(total, 2);
  uv_faces.setConstant(r.membrane.num_faces(), 3, 0);
  int offset = 0;
  double x = 0;
  const double gap = 0.02 * std::max(r.bbox_diagonal, 1e-12);
  for (const auto& p : r.patterns) {
    const int n = static_cast<int>(p.uv.rows());
    if (n == 0) continue;
    const Eigen::RowVector2d lo = p.uv.colwise().minCoeff(), hi = p.uv.colwise().maxCoeff();
    for (int i = 0; i < n; ++i) uv.row(offset + i) = p.uv.row(i) - lo + Eigen::RowVector2d(x, 0);
    for (int f = 0; f < static_cast<int>(p.faces.size()); ++f)
      for (int k = 0; k < 3; ++k) uv_faces(p.faces[f], k) = offset + p.F(f, k);
    x += (hi - lo).x() + gap;
    offset += n;
  }
}

void write_design_files(const std::string& dir, const DesignResult& r, const json& design_doc) {
  {
    const std::string path = dir + "/design.json";
    std::ofstream out(path);
    out << design_doc.dump(2) << "\n";
    check(out, path);
  }
  // membrane.obj: final surface with the flat patterns as vt.
  std::vector<int> groups(r.membrane.num_faces(), 0);
  for (int f = 0; f < r.membrane.num_faces() && f < r.layout.face_patch.size(); ++f) groups[f] = r.layout.face_patch[f];
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i uv_faces;
  ObjWriteOptions oo;
  oo.face_groups = &groups;
  if (!r.patterns.empty()) {
    pattern_uv_layout(r, uv, uv_faces);
    oo.uv = &uv;
    oo.uv_faces = &uv_faces;
  }
  write_obj(dir + "/membrane.obj", r.membrane, oo);
  // layout.ply: target coloured by patch.
  Eigen::MatrixX3i colors(r.target.num_faces(), 3);
  for (int f = 0; f < r.target.num_faces(); ++f)
    colors.row(f) = patch_color(f < r.layout.face_patch.size() ? r.layout.face_patch[f] : 0).transpose();
  write_ply(dir + "/layout.ply", r.target, &colors);
  // seams.obj: one polyline per path on the target.
  {
    std::vector<std::vector<int>> lines;
    for (const auto& p : r.paths) {
      std::vector<int> l = p.vertices;
      if (p.closed && !l.empty()) l.push_back(l.front());
      lines.push_back(std::move(l));
    }
    ObjWriteOptions so;
    so.lines = &lines;
    TriMesh points{r.target.V, Eigen::MatrixX3i(0, 3)};
    write_obj(dir + "/seams.obj", points, so);
  }
  // edges.obj: the edge cables, one polyline per span between anchors, on the membrane.
  if (!r.cables.empty()) {
    std::vector<std::vector<int>> lines;
    for (const auto& c : r.cables) lines.push_back(c.vertices);
    ObjWriteOptions eo;
    eo.lines = &lines;
    write_obj(dir + "/edges.obj", TriMesh{r.membrane.V, Eigen::MatrixX3i(0, 3)}, eo);
  }
  // masts.csv: the anchors held by masts, head at the anchor, foot straight
  // below on the ground; the load the membrane puts on the head (down and
  // sideways, the latter for the guys), in the units of anchors.csv.
  if (r.summary.masts > 0) {
    const std::string path = dir + "/masts.csv";
    std::ofstream out(path);
    out << "id,anchor,vertex,head_x,head_y,head_z,foot_x,foot_y,foot_z,length,load_down,load_sideways\n"
        << std::setprecision(10);
    int id = 0;
    for (size_t i = 0; i < r.anchors.size(); ++i) {
      const Anchor& a = r.anchors[i];
      if (a.kind != AnchorKind::Mast) continue;
      const Vec3& h = a.position;
      out << id++ << "," << i << "," << a.vertex << "," << h.x() << "," << h.y() << "," << h.z() << "," << h.x()
          << "," << h.y() << "," << r.ground_z << "," << h.z() - r.ground_z << "," << -a.force.z() << ","
          << a.force.head<2>().norm() << "\n";
    }
    check(out, path);
  }
  // anchors.csv; cable_tension: the largest tension of the edge cables ending at the anchor (empty: none).
  {
    std::map<int, double> cable_at;
    for (const auto& c : r.cables)
      for (const int v : {c.start_anchor, c.end_anchor})
        if (v >= 0) cable_at[v] = std::max(cable_at[v], c.max_tension);
    const std::string path = dir + "/anchors.csv";
    std::ofstream out(path);
    out << "id,vertex,x,y,z,kind,fx,fy,fz,force,cable_tension\n" << std::setprecision(10);
    for (size_t i = 0; i < r.anchors.size(); ++i) {
      const Anchor& a = r.anchors[i];
      out << i << "," << a.vertex << "," << a.position.x() << "," << a.position.y() << "," << a.position.z() << ","
          << anchor_kind_name(a.kind) << "," << a.force.x() << "," << a.force.y() << "," << a.force.z() << ","
          << a.force.norm() << ",";
      if (const auto it = cable_at.find(a.vertex); it != cable_at.end()) out << it->second;
      out << "\n";
    }
    check(out, path);
  }
}

void write_outline_svg(const std::string& path, const DesignResult& r) {
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i uv_faces;
  pattern_uv_layout(r, uv, uv_faces);
  const Eigen::RowVector2d lo = uv.rows() ? Eigen::RowVector2d(uv.colwise().minCoeff()) : Eigen::RowVector2d::Zero();
  const Eigen::RowVector2d hi = uv.rows() ? Eigen::RowVector2d(uv.colwise().maxCoeff()) : Eigen::RowVector2d::Ones();
  const double w = std::max(hi.x() - lo.x(), 1e-9), h = std::max(hi.y() - lo.y(), 1e-9);
  const double margin = 0.02 * std::max(w, h);
  std::ofstream out(path);
  out << std::setprecision(9);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\""
      << lo.x() - margin << " " << -hi.y() - margin << " " << w + 2 * margin << " " << h + 2 * margin << "\">\n";
  int offset = 0;
  for (size_t i = 0; i < r.patterns.size(); ++i) {
    const PatchMap& p = r.patterns[i];
    // Boundary edges of the patch: edges of its local faces used once.
    std::map<std::pair<int, int>, int> count;
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = p.F(f, k), b = p.F(f, (k + 1) % 3);
        ++count[{std::min(a, b), std::max(a, b)}];
      }
    const Eigen::Vector3i c = patch_color(p.id);
    out << "<g id=\"patch_" << p.id << "\" fill=\"none\" stroke=\"rgb(" << c.x() << "," << c.y() << "," << c.z()
        << ")\" stroke-width=\"" << 0.002 * std::max(w, h) << "\">\n";
    for (const auto& [e, n] : count) {
      if (n != 1) continue;
      const auto a = uv.row(offset + e.first), b = uv.row(offset + e.second);
      out << "<line x1=\"" << a.x() << "\" y1=\"" << -a.y() << "\" x2=\"" << b.x() << "\" y2=\"" << -b.y() << "\"/>\n";
    }
    out << "</g>\n";
    offset += static_cast<int>(p.uv.rows());
  }
  out << "</svg>\n";
  check(out, path);
}

json simulation_json(const SimulationResult& r, const SimulateOptions& o, const SimulationInput& in) {
  const FabricResult& eq = r.equilibrium;
  nlohmann::json anchors = nlohmann::json::array();
  for (size_t k = 0; k < r.anchor_forces.size(); ++k)
    anchors.push_back({{"vertex", in.anchors[k]},
                       {"force_kN", vec_json(r.anchor_forces[k])},
                       {"force_norm_kN", r.anchor_forces[k].norm()}});
  double max_anchor = 0;
  for (const Vec3& f : r.anchor_forces) max_anchor = std::max(max_anchor, f.norm());
  nlohmann::json cables = nlohmann::json::array();
  for (size_t c = 0; c < r.cable_max.size(); ++c)
    cables.push_back({{"design_tension_kN", in.cables[c].tension},
                      {"max_tension_kN", r.cable_max[c]},
                      {"mean_tension_kN", r.cable_mean[c]}});
  const Material& m = o.material;
  return {
      {"schema", 1},
      {"valid", r.valid},
      {"reason", r.reason},
      {"converged", r.converged},
      {"material",
       {{"name", m.name},
        {"description", m.description},
        {"source", m.source},
        {"stiffness_kN_per_m", m.stiffness},
        {"orthotropic", m.orthotropic()},
        {"stiffness_weft_kN_per_m", m.orthotropic() ? m.stiffness_weft : m.stiffness},
        {"shear_stiffness_kN_per_m", m.orthotropic() ? m.shear_stiffness : m.stiffness / (2 * (1 + m.poisson))},
        {"poisson", m.poisson},
        {"thickness_mm", m.thickness_mm},
        {"weight_kg_per_m2", m.weight},
        {"strength_kN_per_m", m.strength}}},
      {"loads",
       {{"gravity", o.gravity},
        {"wind_pressure_kPa", o.wind_pressure},
        {"wind_direction", vec_json(o.wind_direction)},
        {"snow_kPa", o.snow},
        {"total_vertical_kN", r.load_total}}},
      {"compensation_percent", {100 * in.warp_shrink, 100 * in.weft_shrink}},
      {"metres_per_unit", in.metres_per_unit},
      {"delta_pct", 100 * o.delta},
      {"max_slack_pct", o.max_slack_pct},
      {"deviation",
       {{"target_avg_pct", r.target_avg_pct},
        {"target_max_pct", r.target_max_pct},
        {"design_avg_pct", r.design_avg_pct},
        {"design_max_pct", r.design_max_pct},
        {"max_displacement_pct", r.max_displacement_pct}}},
      {"strain", {{"avg_pct", r.strain_avg_pct}, {"max_pct", r.strain_max_pct}}},
      {"stress",
       {{"avg_kN_per_m", r.stress_avg}, {"max_kN_per_m", r.stress_max}, {"strength_ratio", r.strength_ratio}}},
      {"slack_pct", r.slack_pct},
      {"wrinkled_pct", r.wrinkled_pct},
      {"element_slack_pct", r.element_slack_pct},
      {"element_wrinkled_pct", r.element_wrinkled_pct},
      {"max_anchor_force_kN", max_anchor},
      {"anchors", anchors},
      {"cables", cables},
      {"solver",
       {{"iterations", eq.iterations},
        {"residual_kN", eq.residual},
        {"force_scale_kN", eq.force_scale},
        {"failure", eq.failure},
        {"time_s", r.time_s}}},
  };
}

}  // namespace velum
