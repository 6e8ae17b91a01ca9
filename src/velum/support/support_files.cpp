// Text and JSON outputs of the supports stage.
#include "velum/support/support_files.hpp"

#include "velum/core/text.hpp"

namespace velum {

namespace {

std::string num(double a) { return format_double("%.9g", a); }
std::string xyz(const Vec3& p) { return num(p.x()) + "," + num(p.y()) + "," + num(p.z()); }
nlohmann::json vec(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

std::string ropes_csv(const SupportResult& r) {
  std::string s = "anchor,anchor_vertex,pole,pole_vertex,height,tension,length,x0,y0,z0,x1,y1,z1\n";
  for (const auto& rope : r.ropes) {
    s += std::to_string(rope.anchor) + "," + std::to_string(r.anchors[rope.anchor].vertex) + "," +
         std::to_string(rope.pole) + "," + std::to_string(r.poles[rope.pole].vertex) + "," + num(rope.height) + "," +
         num(rope.tension) + "," + num(rope.length()) + "," + xyz(rope.start) + "," + xyz(rope.end) + "\n";
  }
  return s;
}

std::string poles_csv(const SupportResult& r) {
  std::string s = "pole,vertex,x,y,z,height,ropes\n";
  for (size_t k = 0; k < r.poles.size(); ++k) {
    const auto& p = r.poles[k];
    s += std::to_string(k) + "," + std::to_string(p.vertex) + "," + xyz(p.foot) + "," + num(p.height) + "," +
         std::to_string(p.num_ropes) + "\n";
  }
  return s;
}

std::string ropes_obj(const SupportResult& r) {
  std::string s = "# velum supports: poles and ropes (l lines)\n";
  int next = 1;
  std::string lines = "g poles\n";
  for (const auto& p : r.poles) {
    const double h = p.height > 0 ? p.height : 0;
    const Vec3 top = p.foot + Vec3(0, 0, h);
    s += "v " + num(p.foot.x()) + " " + num(p.foot.y()) + " " + num(p.foot.z()) + "\n";
    s += "v " + num(top.x()) + " " + num(top.y()) + " " + num(top.z()) + "\n";
    lines += "l " + std::to_string(next) + " " + std::to_string(next + 1) + "\n";
    next += 2;
  }
  lines += "g ropes\n";
  for (const auto& rope : r.ropes) {
    s += "v " + num(rope.start.x()) + " " + num(rope.start.y()) + " " + num(rope.start.z()) + "\n";
    s += "v " + num(rope.end.x()) + " " + num(rope.end.y()) + " " + num(rope.end.z()) + "\n";
    lines += "l " + std::to_string(next) + " " + std::to_string(next + 1) + "\n";
    next += 2;
  }
  return s + lines;
}

nlohmann::json supports_json(const SupportResult& r, const SupportOptions& o) {
  nlohmann::json j;
  j["options"] = {{"prestress", o.prestress},
                  {"max_poles", o.max_poles},
                  {"centre_pole", o.centre_pole},
                  {"residual", o.residual},
                  {"lambda", o.lambda},
                  {"scale", o.scale == ForceScale::MeanForce ? "mean_force" : "per_anchor"},
                  {"height_samples", o.height_samples},
                  {"heights_per_interval", o.heights_per_interval},
                  {"max_ropes", o.max_ropes}};
  j["ground_z"] = r.ground_z;
  j["max_height"] = r.max_height;
  j["force_scale"] = r.force_scale;
  j["totals"] = {{"poles", r.poles.size()},
                 {"ropes", r.ropes.size()},
                 {"rope_anchors", r.num_rope_anchors},
                 {"ground_anchors", r.num_ground},
                 {"pillars", r.num_pillars},
                 {"total_tension", r.total_tension},
                 {"total_rope_length", r.total_rope_length},
                 {"objective", r.objective},
                 {"max_residual_ratio", r.max_residual_ratio},
                 {"total_residual", r.total_residual},
                 {"pole_candidates", r.num_candidates},
                 {"clearance_tests", r.clearance_tests},
                 {"time_s", r.time_s}};
  nlohmann::json poles = nlohmann::json::array();
  for (const auto& p : r.poles)
    poles.push_back({{"vertex", p.vertex}, {"centre", p.centre}, {"foot", vec(p.foot)}, {"height", p.height},
                     {"clear_height", p.clear_height},
                     {"ropes", p.num_ropes}});
  j["poles"] = poles;
  nlohmann::json ropes = nlohmann::json::array();
  for (const auto& rope : r.ropes)
    ropes.push_back({{"anchor", rope.anchor},
                     {"pole", rope.pole},
                     {"height", rope.height},
                     {"interval", {rope.interval.low, rope.interval.high}},
                     {"tension", rope.tension},
                     {"direction", vec(rope.direction)}});
  j["ropes"] = ropes;
  nlohmann::json anchors = nlohmann::json::array();
  for (const auto& a : r.anchors)
    anchors.push_back({{"vertex", a.vertex},
                       {"kind", support_kind_name(a.kind)},
                       {"force", vec(a.force)},
                       {"residual", vec(a.residual)},
                       {"residual_ratio", a.residual_ratio},
                       {"best_residual_ratio", a.best_residual_ratio},
                       {"ropes", a.ropes}});
  j["anchors"] = anchors;
  return j;
}

}  // namespace velum
