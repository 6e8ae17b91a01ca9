#include "simulation.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "cli.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/errors.hpp"
#include "velum/mesh/io.hpp"
#include "velum/pipeline/simulation_input.hpp"
#include "velum/report/design_files.hpp"

namespace velum::app {

namespace {

Vec3 parse_vec3(const std::string& s, const char* option) {
  Vec3 v;
  char extra = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &v.x(), &v.y(), &v.z(), &extra) != 3)
    throw InvalidInputError(std::string(option) + " " + s + ": expected X,Y,Z");
  return v;
}


/// membrane.obj of a design folder: positions, faces, their vt corners and `g patch_K` groups.
struct PatternObj {
  TriMesh mesh;
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i uv_faces;
  std::vector<int> face_patch;
};

PatternObj read_pattern_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInputError(path + ": cannot open (is the folder a design folder?)");
  std::vector<Vec3> v;
  std::vector<Eigen::Vector2d> vt;
  std::vector<Eigen::Vector3i> f, ft;
  std::vector<int> groups;
  int group = -1;
  std::string line;
  for (int ln = 1; std::getline(in, line); ++ln) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    const auto bad = [&](const std::string& why) {
      throw InvalidInputError(path + ":" + std::to_string(ln) + ": " + why);
    };
    if (tag == "v") {
      Vec3 p;
      if (!(ss >> p.x() >> p.y() >> p.z())) bad("a vertex needs 3 numbers");
      v.push_back(p);
    } else if (tag == "vt") {
      Eigen::Vector2d t;
      if (!(ss >> t.x() >> t.y())) bad("a texture coordinate needs 2 numbers");
      vt.push_back(t);
    } else if (tag == "g") {
      std::string name;
      ss >> name;
      group = name.rfind("patch_", 0) == 0 ? std::atoi(name.c_str() + 6) : -1;
    } else if (tag == "f") {
      Eigen::Vector3i a, b;
      for (int k = 0; k < 3; ++k) {
        std::string c;
        int vi = 0, ti = 0;
        if (!(ss >> c) || std::sscanf(c.c_str(), "%d/%d", &vi, &ti) != 2)
          bad("a face needs 3 corners v/vt (the flat patterns): was the design written without patterns?");
        a(k) = vi - 1;
        b(k) = ti - 1;
      }
      std::string more;
      if (ss >> more) bad("only triangles are expected");
      f.push_back(a);
      ft.push_back(b);
      groups.push_back(group);
    }
  }
  PatternObj o;
  o.mesh.V.resize(static_cast<int>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) o.mesh.V.row(i) = v[i].transpose();
  o.uv.resize(static_cast<int>(vt.size()), 2);
  for (size_t i = 0; i < vt.size(); ++i) o.uv.row(i) = vt[i].transpose();
  o.mesh.F.resize(static_cast<int>(f.size()), 3);
  o.uv_faces.resize(static_cast<int>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) {
    if (f[i].minCoeff() < 0 || f[i].maxCoeff() >= o.mesh.V.rows() || ft[i].minCoeff() < 0 ||
        ft[i].maxCoeff() >= o.uv.rows())
      throw InvalidInputError(path + ": face " + std::to_string(i) + " has an index out of range");
    o.mesh.F.row(i) = f[i].transpose();
    o.uv_faces.row(i) = ft[i].transpose();
  }
  o.face_patch = groups;
  return o;
}

/// Warp angle per patch id from the nested patterns (0 where unknown).
std::vector<double> warp_angles(const std::map<int, double>& by_patch, int num_patches) {
  std::vector<double> a(std::max(0, num_patches), 0.0);
  for (const auto& [id, angle] : by_patch)
    if (id >= 0 && id < num_patches) a[id] = angle;
  return a;
}

}  // namespace

void add_simulation_options(CLI::App* sub, SimulationArgs& a) {
  std::string names;
  for (const Material& m : builtin_materials()) names += (names.empty() ? "" : ", ") + m.name;
  sub->add_option("--material", a.material, "Fabric of the simulation: " + names)->capture_default_str();
  sub->add_option("--E", a.E_mpa, "Young's modulus of the fabric in MPa (overrides the material's, E t = E x thickness)");
  sub->add_option("--E-weft", a.E_weft_mpa,
                  "Young's modulus across the warp (the weft) in MPa: an orthotropic fabric, --E along the warp")
      ->check(CLI::PositiveNumber);
  sub->add_option("--G", a.G_mpa, "In-plane shear modulus of an orthotropic fabric in MPa (overrides the material's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--nu", a.nu, "Poisson ratio of the fabric (overrides the material's; nu_12 when orthotropic)");
  sub->add_option("--thickness", a.thickness_mm, "Fabric thickness in mm (overrides the material's)");
  sub->add_option("--density", a.density, "Fabric density in kg/m^3 (overrides the material's weight)");
  sub->add_option("--gravity", a.gravity, "Self-weight of the fabric: on or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--wind-pressure", a.wind_pressure,
                  "Wind pressure in kPa along the face normals, times the cosine to --wind-dir")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--wind-dir", a.wind_direction, "Wind direction X,Y,Z")->capture_default_str();
  sub->add_option("--snow", a.snow, "Snow load in kPa on the horizontal projection")->check(CLI::NonNegativeNumber);
  sub->add_option("--max-slack", a.max_slack_pct, "Largest slack area of a valid design, % of the fabric")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--sim-iterations", a.max_iterations, "Newton iterations of the simulation at most")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sub->add_option("--sim-time-limit", a.time_limit_s, "Time limit of the simulation in seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

Material simulation_material(const SimulationArgs& a) {
  Material m = find_material(a.material);
  if (a.thickness_mm < 0 || a.E_mpa < 0 || a.density < 0) throw InvalidInputError("--E, --thickness, --density must be > 0");
  if (a.thickness_mm > 0) {  // the moduli stay, the stiffnesses E t follow the thickness
    const double k = a.thickness_mm / m.thickness_mm;
    m.thickness_mm = a.thickness_mm;
    m.stiffness *= k;
    m.stiffness_weft *= k;
    m.shear_stiffness *= k;
  }
  if (a.E_mpa > 0) m.stiffness = a.E_mpa * 1e3 * m.thickness_mm * 1e-3;
  if (a.E_weft_mpa > 0 || a.G_mpa > 0) {
    // Orthotropic: what is not given comes from the material (isotropic: E and E / (2 (1 + nu))).
    const double nu = a.nu >= 0 ? a.nu : m.poisson;
    const double weft = m.orthotropic() ? m.stiffness_weft : m.stiffness;
    const double shear = m.orthotropic() ? m.shear_stiffness : m.stiffness / (2 * (1 + nu));
    m.stiffness_weft = a.E_weft_mpa > 0 ? a.E_weft_mpa * 1e3 * m.thickness_mm * 1e-3 : weft;
    m.shear_stiffness = a.G_mpa > 0 ? a.G_mpa * 1e3 * m.thickness_mm * 1e-3 : shear;
  }
  if (a.nu >= 0) {
    if (!(a.nu < 0.5)) throw InvalidInputError("--nu must be in [0, 0.5)");
    m.poisson = a.nu;
  }
  if (a.density > 0) m.weight = a.density * m.thickness_mm * 1e-3;
  if (m.orthotropic() && !(m.poisson * m.poisson * m.stiffness_weft < m.stiffness))
    throw InvalidInputError("--nu, --E, --E-weft: an orthotropic fabric needs nu^2 E_weft < E_warp");
  if (a.E_mpa > 0 || a.E_weft_mpa > 0 || a.G_mpa > 0 || a.thickness_mm > 0 || a.nu >= 0 || a.density > 0)
    m.name += " (modified)";
  return m;
}

SimulateOptions simulate_options(const SimulationArgs& a, double delta, int threads) {
  SimulateOptions o;
  o.material = simulation_material(a);
  o.gravity = a.gravity == "on";
  o.wind_pressure = a.wind_pressure;
  o.wind_direction = parse_vec3(a.wind_direction, "--wind-dir");
  if (o.wind_pressure > 0 && !(o.wind_direction.norm() > 0)) throw InvalidInputError("--wind-dir must not be 0,0,0");
  o.snow = a.snow;
  o.max_slack_pct = a.max_slack_pct;
  o.delta = delta;
  o.solver.max_iterations = a.max_iterations;
  o.solver.time_limit_s = a.time_limit_s;
  o.threads = threads;
  return o;
}

double metres_per_unit(const std::string& units, double scale) {
  return scale * millimetres_per(parse_length_unit(units)) / 1000.0;
}

SimulationInput read_simulation_input(const std::string& dir, const nlohmann::json& doc) {
  namespace fs = std::filesystem;
  SimulationInput in;
  const PatternObj obj = read_pattern_obj((fs::path(dir) / "membrane.obj").string());
  for (int f = 0; f < obj.uv_faces.rows(); ++f)
    if (obj.uv_faces(f, 0) == obj.uv_faces(f, 1) || obj.uv_faces(f, 1) == obj.uv_faces(f, 2))
      throw InvalidInputError((fs::path(dir) / "membrane.obj").string() + ": face " + std::to_string(f) +
                              " (patch " + std::to_string(obj.face_patch[f]) +
                              ") has no flat pattern: the design's patches were not all flattened");
  in.design = obj.mesh;
  in.face_patch = obj.face_patch;
  const std::string target_path = (fs::path(dir) / "layout.ply").string();
  const PolygonMesh pm = read_mesh(target_path);
  in.target.V = pm.V;
  in.target.F.resize(static_cast<int>(pm.faces.size()), 3);
  for (size_t i = 0; i < pm.faces.size(); ++i) {
    if (pm.faces[i].size() != 3) throw InvalidInputError(target_path + ": only triangles are expected");
    in.target.F.row(i) << pm.faces[i][0], pm.faces[i][1], pm.faces[i][2];
  }
  try {
    for (const auto& a : doc.at("anchors")) in.anchors.push_back(a.at("vertex").get<int>());
    const double prestress = doc.at("params").at("prestress").get<double>();
    const nlohmann::json sim = doc.value("simulation", nlohmann::json::object());
    const nlohmann::json fab = doc.value("fabrication", nlohmann::json::object());
    if (sim.contains("metres_per_unit")) {
      in.metres_per_unit = sim.at("metres_per_unit").get<double>();
    } else if (fab.contains("units") && fab.contains("scale")) {
      in.metres_per_unit = metres_per_unit(fab.at("units").get<std::string>(), fab.at("scale").get<double>());
    }
    for (const auto& c : doc.at("cables"))
      in.cables.push_back({c.at("vertex_ids").get<std::vector<int>>(),
                           prestress * c.at("tension").get<double>() * in.metres_per_unit});
    // The compensation the patterns were cut with (else the one the design simulated).
    std::vector<double> comp = {0, 0};
    if (fab.contains("compensation_percent"))
      comp = fab.at("compensation_percent").get<std::vector<double>>();
    else if (sim.contains("compensation_percent"))
      comp = sim.at("compensation_percent").get<std::vector<double>>();
    if (comp.size() != 2) throw InvalidInputError("compensation_percent must be [warp, weft]");
    in.warp_shrink = comp[0] / 100;
    in.weft_shrink = comp[1] / 100;
    std::map<int, double> angle;
    if (fab.contains("warp_angles_deg"))
      for (const auto& w : fab.at("warp_angles_deg"))
        angle.emplace(w.at(0).get<int>(), w.at(1).get<double>() * kPi / 180);
    int np = 0;
    for (int p : in.face_patch) np = std::max(np, p + 1);
    in.rest = pattern_rest(obj.uv, obj.uv_faces, in.face_patch, warp_angles(angle, np), in.warp_shrink, in.weft_shrink);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInputError((fs::path(dir) / "design.json").string() +
                            ": missing or malformed field for the simulation (" + e.what() + ")");
  }
  return in;
}

}  // namespace velum::app
