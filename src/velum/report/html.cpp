#include "velum/core/text.hpp"
#include "velum/report/html.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"
#include "velum/report/design_files.hpp"
#include "velum/report/html_viewer.hpp"

namespace velum {

using nlohmann::json;

namespace {

std::string escape_html(const std::string& s) { return xml_escape(s); }

/// JSON text safe inside <script>: "</" never appears (it only occurs inside
/// JSON strings, where "<\/" is the same string).
std::string script_safe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string hex_color(int i) {
  const Eigen::Vector3i c = patch_color(i);
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.x(), c.y(), c.z());
  return buf;
}

std::string cell(const json& v) {
  if (v.is_string()) return escape_html(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_float()) return escape_html(format_double("%.6g", v.get<double>()));
  return escape_html(v.dump());
}

/// Rows "key | value" of a JSON object, nested objects with dotted keys.
void key_value_rows(std::ostringstream& o, const json& j, const std::string& prefix) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      key_value_rows(o, *it, key);
    } else {
      o << "<tr><td class=\"l\">" << escape_html(key) << "</td><td class=\"l\">" << cell(*it) << "</td></tr>\n";
    }
  }
}

double rounded(double x, double q) { return std::round(x / q) * q; }

}  // namespace

std::string base64_encode(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += table[(v >> 18) & 63], out += table[(v >> 12) & 63], out += table[(v >> 6) & 63], out += table[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = bytes[i] << 16;
    out += table[(v >> 18) & 63], out += table[(v >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += table[(v >> 18) & 63], out += table[(v >> 12) & 63], out += table[(v >> 6) & 63], out += '=';
  }
  return out;
}

void ViewerFrame::append(const Vec3& p, json& out) const {
  const Vec3 n = (p - centre) / diagonal;
  for (int k = 0; k < 3; ++k) out.push_back(rounded(n[k], resolution));
}

ViewerFrame viewer_frame(const TriMesh& target, const ReportHtmlOptions& options) {
  if (!(options.coordinate_resolution > 0))
    throw InvalidInputError("viewer_frame: coordinate_resolution must be > 0");
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (target.num_vertices())
    lo = target.V.colwise().minCoeff().transpose(), hi = target.V.colwise().maxCoeff().transpose();
  return {0.5 * (lo + hi), std::max((hi - lo).norm(), 1e-300), options.coordinate_resolution};
}

json viewer_data(const DesignResult& r, const ReportHtmlOptions& options, const PreviewSupports& supports) {
  const int nv = r.target.num_vertices(), nf = r.target.num_faces();
  if (r.membrane.num_vertices() != nv || r.membrane.num_faces() != nf)
    throw InvalidInputError("viewer_data: membrane and target differ in size");
  const ViewerFrame frame = viewer_frame(r.target, options);
  json target = json::array(), membrane = json::array(), faces = json::array(), face_patch = json::array();
  for (int v = 0; v < nv; ++v) frame.append(r.target.vertex(v), target), frame.append(r.membrane.vertex(v), membrane);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) faces.push_back(r.target.F(f, k));
    face_patch.push_back(f < r.layout.face_patch.size() ? r.layout.face_patch[f] : 0);
  }
  int np = 0;
  for (int f = 0; f < r.layout.face_patch.size(); ++f) np = std::max(np, r.layout.face_patch[f] + 1);
  json colors = json::array();
  for (int i = 0; i < np; ++i) colors.push_back(hex_color(i));

  json seams = json::array(), boundary = json::array();
  if (nf > 0) {
    const Topology t = build_topology(r.target);
    const bool have_seams = static_cast<int>(r.layout.seam_edge.size()) == t.num_edges();
    for (int e = 0; e < t.num_edges(); ++e) {
      if (t.is_boundary_edge(e)) {
        boundary.push_back(t.edges(e, 0)), boundary.push_back(t.edges(e, 1));
      } else if (have_seams && r.layout.seam_edge[e]) {
        seams.push_back(t.edges(e, 0)), seams.push_back(t.edges(e, 1));
      }
    }
  }
  // Ridge and valley cables: vertex pairs, drawn over the seams.
  json cables = json::array();
  for (const auto& [a, b] : seam_cable_pairs(r)) cables.push_back(a), cables.push_back(b);
  // anchor_kind (viewer_anchor_kind): web/report-viewer.js draws each kind its way.
  json anchor_positions = json::array(), anchor_kind = json::array();
  for (const Anchor& a : r.anchors) {
    frame.append(a.position, anchor_positions);
    anchor_kind.push_back(viewer_anchor_kind(a.kind));
  }
  json err = json::array(), stretch = json::array();
  const Eigen::VectorXd e = vertex_deviation_pct(r), d = face_stretch_pct(r);
  for (int v = 0; v < e.size(); ++v) err.push_back(rounded(e[v], 1e-4));
  for (int f = 0; f < d.size(); ++f) {
    if (d[f] == d[f])
      stretch.push_back(std::isfinite(d[f]) ? rounded(d[f], 1e-4) : 1e6);
    else
      stretch.push_back(nullptr);
  }
  json poles = json::array(), ropes = json::array();
  for (const auto& s : supports.poles) frame.append(s[0], poles), frame.append(s[1], poles);
  for (const auto& s : supports.ropes) frame.append(s[0], ropes), frame.append(s[1], ropes);
  json planes = json::array();  // mirror planes: the edges of their sections with the bounding box
  for (const SymmetryPlane& pl : r.symmetry.planes) {
    const std::vector<Vec3> poly = plane_section(r.membrane, pl);
    for (size_t i = 0; i < poly.size(); ++i) {
      frame.append(poly[i], planes);
      frame.append(poly[(i + 1) % poly.size()], planes);
    }
  }
  return {
      {"center", {frame.centre.x(), frame.centre.y(), frame.centre.z()}},
      {"diagonal", frame.diagonal},
      {"target", std::move(target)},
      {"membrane", std::move(membrane)},
      {"faces", std::move(faces)},
      {"face_patch", std::move(face_patch)},
      {"patch_colors", std::move(colors)},
      {"seams", std::move(seams)},
      {"cables", std::move(cables)},
      {"boundary", std::move(boundary)},
      {"anchor_positions", std::move(anchor_positions)},
      {"anchor_kind", std::move(anchor_kind)},
      {"vertex_error_pct", std::move(err)},
      {"face_stretch_pct", std::move(stretch)},
      {"error_red_pct", options.error_red_pct},
      {"distortion_red_pct", options.distortion_red_pct},
      {"poles", std::move(poles)},
      {"ropes", std::move(ropes)},
      {"planes", std::move(planes)},
      {"summary", summary_json(r.summary)},
  };
}

namespace {

/// The "Simulation" section from design.json's simulation object (simulation_json of the app)
/// "0.215% warp, 0.271% weft" (or one figure when both are equal).
std::string compensation_text(const json& sim) {
  const json c = sim.value("compensation_percent", json::array({0, 0}));
  const double warp = c.size() > 0 ? c[0].get<double>() : 0, weft = c.size() > 1 ? c[1].get<double>() : warp;
  if (warp == weft) return format_double("%.3f", warp) + "%";
  return format_double("%.3f", warp) + "% warp, " + format_double("%.3f", weft) + "% weft";
}

/// and its time (timings_s.simulation of design.json).
std::string simulation_section(const json& sim, double time_s) {
  std::ostringstream o;
  const auto num = [&](const json& j, const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0; };
  const json dev = sim.value("deviation", json::object()), strain = sim.value("strain", json::object()),
             stress = sim.value("stress", json::object()), mat = sim.value("material", json::object()),
             solver = sim.value("solver", json::object()), loads = sim.value("loads", json::object());
  const bool valid = sim.value("valid", false);
  o << "<section id=\"velum-simulation\"><h2>Simulation: the cut patterns, welded, pinned and tensioned</h2>\n"
    << "<p>" << (valid ? "Valid" : "<strong>Invalid</strong>: " + escape_html(sim.value("reason", std::string())))
    << ". Material " << escape_html(mat.value("name", std::string())) << " (E t " << format_double("%.0f", num(mat, "stiffness_kN_per_m"))
    << (mat.value("orthotropic", false) ? "/" + format_double("%.0f", num(mat, "stiffness_weft_kN_per_m")) +
                                              " kN/m warp/weft, G t " + format_double("%.0f", num(mat, "shear_stiffness_kN_per_m"))
                                        : std::string())
    << " kN/m, &nu; " << format_double("%.2f", num(mat, "poisson")) << ", " << format_double("%.2f", num(mat, "weight_kg_per_m2"))
    << " kg/m&sup2;), compensation " << compensation_text(sim) << ", loads: " << (loads.value("gravity", false) ? "self-weight" : "no self-weight");
  if (num(loads, "wind_pressure_kPa") > 0) o << ", wind " << format_double("%.3g", num(loads, "wind_pressure_kPa")) << " kPa";
  if (num(loads, "snow_kPa") > 0) o << ", snow " << format_double("%.3g", num(loads, "snow_kPa")) << " kPa";
  o << ".</p>\n<table>\n<tr><th>Max E %</th><th>Avg E %</th><th>vs design max %</th><th>slack %</th>"
    << "<th>wrinkled %</th><th>strain avg / max %</th><th>stress avg / max kN/m</th><th>max / strength</th>"
    << "<th>max anchor force kN</th><th>iterations</th><th>time s</th></tr>\n<tr><td>"
    << format_double("%.2f", num(dev, "target_max_pct")) << "</td><td>" << format_double("%.2f", num(dev, "target_avg_pct")) << "</td><td>"
    << format_double("%.2f", num(dev, "design_max_pct")) << "</td><td>" << format_double("%.2f", num(sim, "slack_pct")) << "</td><td>"
    << format_double("%.1f", num(sim, "wrinkled_pct")) << "</td><td>" << format_double("%.3f", num(strain, "avg_pct")) << " / "
    << format_double("%.2f", num(strain, "max_pct")) << "</td><td>" << format_double("%.2f", num(stress, "avg_kN_per_m")) << " / "
    << format_double("%.2f", num(stress, "max_kN_per_m")) << "</td><td>" << format_double("%.2f", num(stress, "strength_ratio"))
    << "</td><td>" << format_double("%.3g", num(sim, "max_anchor_force_kN")) << "</td><td>"
    << static_cast<int>(num(solver, "iterations")) << "</td><td>" << format_double("%.2f", time_s)
    << "</td></tr>\n</table>\n<p>E: two-sided distance of the simulated shape to the target, % of its diagonal "
       "(valid within &delta; = "
    << format_double("%.2f", num(sim, "delta_pct")) << "% and at most " << format_double("%.2f", num(sim, "max_slack_pct"))
    << "% slack). Slack: no tension in any direction; wrinkled: tension in one direction only (tension-field "
       "theory). Anchor forces and cable tensions are in simulation.json.</p>\n</section>\n";
  return o.str();
}

/// The "Symmetry" section: the planes, how well the input matches its
/// mirror images, the checks of the result and the mirrored pattern pairs.
std::string symmetry_section(const DesignResult& r) {
  std::ostringstream o;
  const DesignSymmetry& y = r.symmetry;
  o << "<section id=\"velum-symmetry\"><h2>Symmetry</h2>\n<p>" << escape_html(y.message) << ".</p>\n";
  if (!y.planes.empty()) {
    o << "<table>\n<tr><th class=\"l\">plane</th><th>normal</th><th>offset</th><th>input vs its mirror %</th></tr>\n";
    for (size_t i = 0; i < y.planes.size(); ++i) {
      const SymmetryPlane& p = y.planes[i];
      o << "<tr><td class=\"l\">M" << i + 1 << "</td><td>(" << format_double("%.4f", p.normal.x()) << ", "
        << format_double("%.4f", p.normal.y()) << ", " << format_double("%.4f", p.normal.z()) << ")</td><td>" << format_double("%.4g", p.offset)
        << "</td><td>" << format_double("%.3f", i < y.distance.size() ? 100.0 * y.distance[i] : 0.0) << "</td></tr>\n";
    }
    int pairs = 0;
    std::ostringstream list;
    for (const PatchMap& pm : r.patterns)
      if (pm.mirror_of >= 0) {
        list << (pairs++ ? ", " : "") << "P" << pm.id << " = P" << pm.mirror_of << (pm.mirrored ? " mirrored" : "");
      }
    o << "</table>\n<p>" << r.summary.distinct_patterns << " distinct patterns for " << r.summary.patches
      << " patches" << (pairs ? " (" + list.str() + ")" : "") << ". Seams match their mirror images within "
      << format_double("%.3f", 100.0 * y.seam_mismatch) << "% of the diagonal; " << y.unmatched_anchors
      << " anchors without a mirror anchor. The working mesh was "
      << (y.rebuilt ? "rebuilt by mirroring one side" : "kept (only its vertices moved)") << ", changing it by "
      << format_double("%.3f", 100.0 * y.working_change) << "% of the diagonal. The planes are dashed in preview-layout.png.</p>\n";
  }
  o << "</section>\n";
  return o.str();
}

}  // namespace

std::string report_html(const DesignResult& r, const json& doc, const std::vector<PreviewFile>& pictures,
                        const ReportHtmlOptions& options, const PreviewSupports& supports) {
  const DesignSummary& s = r.summary;
  const std::string input = doc.contains("input") && doc["input"].contains("path") && doc["input"]["path"].is_string()
                                ? doc["input"]["path"].get<std::string>()
                                : std::string("design");
  const std::string version = doc.contains("version") && doc["version"].is_string() ? doc["version"].get<std::string>()
                                                                                      : std::string("?");
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<meta name=\"generator\" content=\"velum " << escape_html(version) << "\">\n"
    << "<title>Velum design: " << escape_html(input) << "</title>\n<style>" << report_detail::kReportCss
    << "</style>\n</head>\n<body>\n";
  o << "<header><h1>Tensile structure for " << escape_html(input) << " ";
  if (r.valid)
    o << "<span class=\"badge ok\" id=\"velum-valid\">valid</span>";
  else
    o << "<span class=\"badge bad\" id=\"velum-valid\">no valid design</span>";
  o << "</h1>\n<div class=\"sub\">";
  if (!r.valid && !r.reason.empty()) o << "Reason: " << escape_html(r.reason) << ". ";
  o << s.patches << " patches, " << s.anchors << " anchors; target " << r.target.num_vertices() << " vertices, "
    << r.target.num_faces() << " faces" << (r.remeshed ? " (remeshed working mesh)" : "") << ".</div></header>\n<main>\n";

  // Table-1 row.
  o << "<section id=\"velum-summary\"><h2>Summary (the paper's Table 1 row)</h2>\n<table>\n"
    << "<tr><th>#P</th><th>#A</th><th>Avg E %</th><th>Max E %</th><th>Avg D %</th><th>Max D %</th>"
    << "<th>&delta; %</th><th>seams (diagonals)</th><th>time s</th></tr>\n<tr>"
    << "<td>" << s.patches << "</td><td>" << s.anchors << "</td><td>" << format_double("%.2f", s.avg_error_pct) << "</td><td>"
    << format_double("%.2f", s.max_error_pct) << "</td><td>" << format_double("%.2f", s.avg_distortion_pct) << "</td><td>"
    << format_double("%.2f", s.max_distortion_pct) << "</td><td>" << format_double("%.2f", s.delta_pct) << "</td><td>"
    << format_double("%.2f", s.seam_length) << "</td><td>" << format_double("%.2f", s.time_s) << "</td></tr>\n</table>\n"
    << "<p>E: two-sided distance membrane vs input, % of the bbox diagonal; D: edge stretch |l3D/l2D &minus; 1| of "
       "the flat patterns, %. Equilibrium residual "
    << format_double("%.3g", s.equilibrium_residual) << " (membrane stage; " << format_double("%.3g", s.exported_residual)
    << " on the exported, developed surface), developability displacement max "
    << format_double("%.2f", s.max_displacement_pct) << "%, paths inserted " << s.paths_inserted << ", kept "
    << s.paths_final << ", working mesh vs input " << format_double("%.3f", s.working_mesh_distance_pct) << "%.</p>\n"
    << "<p id=\"velum-smoothness\">Smoothness: " << (s.smoothness.smooth ? "smooth" : "<strong>creased</strong>")
    << " &mdash; mean bend " << format_double("%.2f", s.smoothness.mean_deg) << "&deg; (reference "
    << format_double("%.2f", s.smoothness.reference_mean_deg) << "&deg;, limit " << format_double("%.2f", s.smoothness.mean_limit_deg)
    << "&deg;), p99 " << format_double("%.1f", s.smoothness.p99_deg) << "&deg;, max " << format_double("%.1f", s.smoothness.max_deg)
    << "&deg;; " << s.smoothness.creased << " of " << s.smoothness.edges << " interior edges creased (bend over the reference by more than max("
    << format_double("%.0f", s.crease_allowance_deg) << "&deg;, " << format_double("%g", SmoothnessOptions{}.crease_ratio)
    << " &times; the reference)). The bend of an edge is the angle between its faces' normals; the "
       "reference is the target's or, where larger, the equilibrium membrane's.</p>\n";
  const json params = doc.value("params", json::object());
  if (doc.contains("softer_bending") && params.contains("design_bending_length"))
    o << "<p id=\"velum-softer-bending\">Designed with bending length "
      << format_double("%g", 100 * params["design_bending_length"].get<double>()) << "% of the diagonal (asked "
      << format_double("%g", 100 * params["bending_length"].get<double>())
      << "%): the first design failed, " << escape_html(doc["softer_bending"].value("first_reason", "")) << ".</p>\n";
  if (doc.contains("retries") && params.contains("design_delta_max"))
    o << "<p id=\"velum-retries\">Designed again with delta "
      << format_double("%g", 100 * params["design_delta_max"].get<double>()) << "% and mean stretch "
      << format_double("%g", 100 * params.value("design_max_avg_stretch", 0.0))
      << "%: the first design failed its simulation, " << escape_html(doc["retries"].value("first_reason", ""))
      << ".</p>\n";
  o << "</section>\n";
  if (doc.contains("simulation")) {
    const json t = doc.value("timings_s", json::object());
    o << simulation_section(doc["simulation"], t.contains("simulation") && t["simulation"].is_number()
                                                   ? t["simulation"].get<double>()
                                                   : 0.0);
  }

  // 3D view.
  o << "<section id=\"velum-3d\"><h2>3D view</h2>\n<div class=\"controls\">"
    << "<strong>Layers:</strong>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-membrane\" checked> membrane</label>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-target\"> target</label>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-seams\" checked> seams</label>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-boundary\" checked> boundary</label>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-anchors\" checked> anchors</label>"
    << "<label><input type=\"checkbox\" id=\"velum-layer-supports\" checked> poles &amp; ropes</label>"
    << "</div>\n<div class=\"controls\"><strong>Colour:</strong>"
    << "<label><input type=\"radio\" name=\"velum-color\" id=\"velum-color-patches\" checked> patches</label>"
    << "<label><input type=\"radio\" name=\"velum-color\" id=\"velum-color-error\"> deviation from the target</label>"
    << "<label><input type=\"radio\" name=\"velum-color\" id=\"velum-color-distortion\"> pattern distortion</label>"
    << "<label><input type=\"radio\" name=\"velum-color\" id=\"velum-color-plain\"> plain</label>"
    << "<button type=\"button\" id=\"velum-reset\">reset view</button></div>\n"
    << "<canvas id=\"velum-view\" width=\"1200\" height=\"620\"></canvas>\n"
    << "<div class=\"legend\" id=\"velum-legend\"></div>\n"
    << "<p class=\"sub\">Drag to orbit, right-drag or shift-drag to pan, wheel to zoom, double-click to reset. "
       "With both surfaces on, the target is drawn blue-grey: where it shows through, the membrane lies behind it. "
       "Square anchors are fixed to the ground.</p>\n"
    << "<noscript><p>The 3D view needs JavaScript; the pictures below show the same.</p></noscript>\n"
    << "</section>\n";

  // Pictures.
  if (!pictures.empty()) {
    o << "<section id=\"velum-pictures\"><h2>Pictures</h2>\n";
    for (const PreviewFile& p : pictures)
      o << "<figure><img alt=\"" << escape_html(p.name) << "\" src=\"data:image/png;base64," << base64_encode(p.png)
        << "\"><figcaption>" << escape_html(p.title) << " (" << escape_html(p.name) << ")</figcaption></figure>\n";
    o << "</section>\n";
  }

  // Patches.
  if (!r.symmetry.message.empty()) o << symmetry_section(r);  // after the 3D view: it stays in the first screen
  o << "<section id=\"velum-patches\"><h2>Patches</h2>\n<div class=\"scroll\"><table>\n"
    << "<tr><th>patch</th><th>faces</th><th>corners</th><th>disk</th><th>bijective</th><th>Avg D %</th>"
    << "<th>Max D %</th><th>max vertex deviation %</th><th>mean bend &deg; (limit)</th><th>creased edges</th>"
    << "<th>solved</th></tr>\n";
  for (const PatchVerdict& p : r.patch_verdicts)
    o << "<tr><td class=\"l\"><span style=\"display:inline-block;width:12px;height:12px;background:"
      << hex_color(p.id) << ";border:1px solid #666;margin-right:6px\"></span>P" << p.id << "</td><td>" << p.faces
      << "</td><td>" << p.corners << "</td><td>" << (p.topology_ok ? "yes" : "no") << "</td><td>"
      << (p.bijective ? "yes" : "no") << "</td><td>" << format_double("%.2f", p.avg_d) << "</td><td>" << format_double("%.2f", p.max_d)
      << "</td><td>" << format_double("%.2f", 100.0 * p.max_error) << "</td><td>" << format_double("%.2f", p.smoothness.mean_deg) << " ("
      << format_double("%.2f", p.smoothness.mean_limit_deg) << ")</td><td>" << p.smoothness.creased << "</td><td>"
      << (p.solved ? "yes" : "no")
      << "</td></tr>\n";
  o << "</table></div></section>\n";

  // Parameters, input, working mesh, history.
  o << "<section id=\"velum-params\"><div class=\"grid2\"><div><h2>Parameters</h2><table>\n";
  if (doc.contains("params")) key_value_rows(o, doc["params"], "");
  o << "</table></div><div><h2>Input</h2><table>\n";
  if (doc.contains("input")) key_value_rows(o, doc["input"], "");
  if (doc.contains("working_mesh")) key_value_rows(o, doc["working_mesh"], "working_mesh");
  o << "</table>\n";
  if (!r.history.empty()) {
    o << "<h2>Refinement history</h2><div class=\"scroll\"><table>\n<tr><th class=\"l\">stage</th><th>paths</th>"
      << "<th>patches</th><th>solved</th><th>anchors</th><th>&delta; %</th><th>accepted</th></tr>\n";
    for (const DesignStep& h : r.history)
      o << "<tr><td class=\"l\">" << escape_html(h.stage) << "</td><td>" << h.paths << "</td><td>" << h.patches
        << "</td><td>" << h.solved << "</td><td>" << h.anchors << "</td><td>" << format_double("%.2f", 100.0 * h.delta)
        << "</td><td>" << (h.accepted ? "yes" : "no") << "</td></tr>\n";
    o << "</table></div>\n";
  }
  o << "</div></div></section>\n</main>\n<footer>velum " << escape_html(version)
    << ", design.json schema " << (doc.contains("schema") ? cell(doc["schema"]) : std::string("?"))
    << ". This page is self-contained: it works offline.</footer>\n";

  o << "<script type=\"application/json\" id=\"velum-data\">" << script_safe(viewer_data(r, options, supports).dump())
    << "</script>\n<script>" << report_detail::kViewerJs << "</script>\n</body>\n</html>\n";
  return o.str();
}

PreviewSupports supports_from_design_json(const json& doc, const DesignResult& r) {
  PreviewSupports out;
  if (!doc.is_object() || !doc.contains("supports") || !doc["supports"].is_object()) return out;
  const json& s = doc["supports"];
  auto vec3 = [](const json& j, Vec3& v) {
    if (!j.is_array() || j.size() != 3) return false;
    for (int k = 0; k < 3; ++k) {
      if (!j[k].is_number()) return false;
      v[k] = j[k].get<double>();
    }
    return v.allFinite();
  };
  std::vector<Vec3> feet;
  std::vector<char> ok;
  if (s.contains("poles") && s["poles"].is_array())
    for (const json& p : s["poles"]) {
      Vec3 foot;
      const bool good = p.is_object() && p.contains("foot") && vec3(p["foot"], foot) && p.contains("height") &&
                        p["height"].is_number();
      feet.push_back(good ? foot : Vec3::Zero());
      ok.push_back(good);
      if (good) out.poles.push_back({foot, foot + Vec3(0, 0, p["height"].get<double>())});
    }
  if (s.contains("ropes") && s["ropes"].is_array())
    for (const json& rope : s["ropes"]) {
      if (!rope.is_object() || !rope.contains("anchor") || !rope.contains("pole") || !rope.contains("height") ||
          !rope["anchor"].is_number_integer() || !rope["pole"].is_number_integer() || !rope["height"].is_number())
        continue;
      const int a = rope["anchor"].get<int>(), p = rope["pole"].get<int>();
      if (a < 0 || a >= static_cast<int>(r.anchors.size()) || p < 0 || p >= static_cast<int>(feet.size()) || !ok[p])
        continue;
      out.ropes.push_back({r.anchors[a].position, feet[p] + Vec3(0, 0, rope["height"].get<double>())});
    }
  return out;
}

void write_report(const std::string& dir, const DesignResult& r, const json& design_doc,
                  const PreviewOptions& previews, const PreviewSupports& given, const PatternsResult* roll,
                  const std::vector<PreviewFile>& extra_pictures) {
  const PreviewSupports supports =
      given.poles.empty() && given.ropes.empty() ? supports_from_design_json(design_doc, r) : given;
  std::vector<PreviewFile> pictures = write_previews(dir, r, previews, supports, roll);
  pictures.insert(pictures.end(), extra_pictures.begin(), extra_pictures.end());
  ReportHtmlOptions ho;
  ho.error_red_pct = previews.error_red_pct;
  ho.distortion_red_pct = previews.distortion_red_pct;
  const std::string html = report_html(r, design_doc, pictures, ho, supports);
  const std::string path = dir + "/report.html";
  std::ofstream out(path, std::ios::binary);
  out << html;
  out.flush();
  if (!out) throw IOError("write_report: cannot write " + path);
}

}  // namespace velum
