#include "velum/simulate/simulate.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/core/topology.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/physics/shell.hpp"

namespace velum {

namespace {

constexpr double kGravity = 9.81e-3;  // kN per kg

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Area of the flat rest triangle of face f.
double rest_area(const Eigen::MatrixXd& rest, int f) {
  const Eigen::Vector2d r0 = rest.block<1, 2>(f, 0).transpose(), r1 = rest.block<1, 2>(f, 2).transpose(),
                        r2 = rest.block<1, 2>(f, 4).transpose();
  return 0.5 * std::abs(cross2(r1 - r0, r2 - r0));
}

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

void check_input(const SimulationInput& in, const SimulateOptions& o) {
  const auto bad = [](const std::string& what) { throw InvalidInputError("simulate: " + what); };
  const int nv = in.design.num_vertices(), nf = in.design.num_faces();
  if (nf == 0) bad("the design has no faces");
  if (in.target.num_faces() == 0) bad("the target has no faces");
  if (in.rest.rows() != nf || in.rest.cols() != 6) bad("rest must be #F by 6");
  if (!in.face_patch.empty() && static_cast<int>(in.face_patch.size()) != nf) bad("face_patch must have #F entries");
  for (int a : in.anchors)
    if (a < 0 || a >= nv) bad("anchor vertex " + std::to_string(a) + " is out of range");
  if (in.anchors.empty()) bad("the design has no anchors: nothing holds the membrane");
  for (const SimCable& c : in.cables) {
    for (int v : c.vertices)
      if (v < 0 || v >= nv) bad("a cable vertex is out of range");
    if (!(c.tension >= 0)) bad("a cable tension is negative");
  }
  if (!(in.metres_per_unit > 0)) bad("metres_per_unit must be > 0");
  const Material& m = o.material;
  if (!(m.stiffness > 0)) bad("the material's stiffness E t must be > 0 (material " + m.name + ")");
  if (!(m.poisson >= 0 && m.poisson < 0.5)) bad("the material's Poisson ratio must be in [0, 0.5)");
  if (!(m.stiffness_weft >= 0 && m.shear_stiffness >= 0) || (m.stiffness_weft > 0) != (m.shear_stiffness > 0))
    bad("an orthotropic material needs both its weft and its shear stiffness > 0 (material " + m.name + ")");
  if (!(m.thickness_mm > 0) || !(m.weight >= 0)) bad("the material needs thickness > 0 and weight >= 0");
  if (!(o.wind_pressure >= 0) || !(o.snow >= 0)) bad("wind pressure and snow load must be >= 0");
  if (o.wind_pressure > 0 && !(o.wind_direction.norm() > 0)) bad("the wind direction must not be zero");
  if (!(o.cable_stiffness > 0)) bad("the cable stiffness EA must be > 0");
  if (!(o.delta > 0) || !(o.max_slack_pct >= 0)) bad("delta must be > 0 and the slack limit >= 0");
}

}  // namespace

std::vector<Material> builtin_materials() {
  return {
      {"paper", "the fabric of the paper's simulation (Eggler et al., Fig. 10)",
       "Eggler et al., Designing with Tension, section 7: t = 1.2 mm, E = 120 MPa, nu = 0.35, rho = 250 kg/m^3",
       120e3 * 1.2e-3, 0.35, 1.2, 250 * 1.2e-3, 0},
      {"pvc", "PVC-coated polyester, type II (1050 g/m^2, 0.8 mm), orthotropic",
       "typical data sheet values of type II PVC/polyester (e.g. Serge Ferrari Tenseo 1002 S2: 1050 g/m^2, "
       "0.78 mm, 84/80 kN/m warp/weft); E t 650/550 kN/m warp/weft: the practice value 600 kN/m split in the "
       "warp/weft ratio 1.18 of a type II data sheet (Xing Yida membrane, 1050 g/m^2, 0.82 mm: E 1520/1290 MPa; "
       "Adv. Mater. Sci. Eng. 2015, article 387153, Table 3); G t 230 kN/m is the isotropic value E t / (2 (1 + nu)) "
       "(data sheets give none; a bias test gives less): use the biaxial test of the actual fabric for a real "
       "project",
       650, 0.3, 0.8, 1.05, 80, 550, 230},
      {"ptfe", "PTFE-coated glass fibre fabric (1150 g/m^2, 0.7 mm)",
       "typical values of a mid-weight PTFE/glass fabric: 1150 g/m^2, 140/120 kN/m warp/weft; E t 1000 kN/m "
       "is a practice value: use the biaxial test of the actual fabric for a real project",
       1000, 0.3, 0.7, 1.15, 120},
  };
}

Material find_material(std::string_view name) {
  std::string names;
  for (const Material& m : builtin_materials()) {
    if (m.name == name) return m;
    names += (names.empty() ? "" : ", ") + m.name;
  }
  throw InvalidInputError("unknown material '" + std::string(name) + "' (built-in: " + names + ")");
}

Shrink prestress_shrink(const Material& m, double prestress) {
  if (!(m.stiffness > 0) || !(prestress >= 0)) throw InvalidInputError("prestress_shrink: needs E t > 0, p >= 0");
  auto shrink = [](double green) { return 1 - 1 / std::sqrt(1 + 2 * green); };
  if (!m.orthotropic()) {
    const double s = shrink(prestress * (1 - m.poisson) / m.stiffness);
    return {s, s};
  }
  // The compliance in the warp/weft frame (S12 = -nu12 / E1t): E1 = p (1 - nu12) / E1t, E2 = p (1 / E2t - nu12 / E1t).
  return {shrink(prestress * (1 - m.poisson) / m.stiffness),
          shrink(prestress * (1 / m.stiffness_weft - m.poisson / m.stiffness))};
}

Eigen::MatrixXd pattern_rest(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& uv_faces,
                             const std::vector<int>& face_patch, const std::vector<double>& warp_angle,
                             double warp_shrink, double weft_shrink) {
  const int nf = static_cast<int>(uv_faces.rows());
  if (static_cast<int>(face_patch.size()) != nf) throw InvalidInputError("pattern_rest: face_patch must have #F entries");
  if (nf > 0 && (uv_faces.minCoeff() < 0 || uv_faces.maxCoeff() >= uv.rows()))
    throw InvalidInputError("pattern_rest: a uv index is out of range");
  if (!(warp_shrink >= 0 && warp_shrink < 0.5 && weft_shrink >= 0 && weft_shrink < 0.5))
    throw InvalidInputError("pattern_rest: shrink fractions must be in [0, 0.5)");
  int np = 0;
  for (int p : face_patch) np = std::max(np, p + 1);
  // Orientation of each patch's map: the sign of its total signed area.
  std::vector<double> signed_area(np, 0.0);
  auto corner = [&](int f, int k) { return Eigen::Vector2d(uv.row(uv_faces(f, k)).transpose()); };
  for (int f = 0; f < nf; ++f) {
    if (face_patch[f] < 0) continue;
    const Eigen::Vector2d a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    signed_area[face_patch[f]] += cross2(b - a, c - a);
  }
  Eigen::MatrixXd rest(nf, 6);
  for (int f = 0; f < nf; ++f) {
    const int p = face_patch[f];
    const double angle = p >= 0 && p < static_cast<int>(warp_angle.size()) ? warp_angle[p] : 0.0;
    const double mirror = p >= 0 && signed_area[p] < 0 ? -1.0 : 1.0;
    Eigen::Matrix2d R;  // uv -> warp frame (rotate by -angle), then shrink, then un-mirror
    R << std::cos(angle), std::sin(angle), -std::sin(angle), std::cos(angle);
    const Eigen::Matrix2d M = Eigen::Vector2d(mirror * (1 - warp_shrink), 1 - weft_shrink).asDiagonal() * R;
    for (int k = 0; k < 3; ++k) rest.block<1, 2>(f, 2 * k) = (M * corner(f, k)).transpose();
  }
  return rest;
}

SimulationResult simulate(const SimulationInput& in, const SimulateOptions& o) {
  check_input(in, o);
  const auto t0 = Clock::now();
  const Material& mat = o.material;
  const double s = in.metres_per_unit;
  const TriMesh& D = in.design;
  const int nv = D.num_vertices(), nf = D.num_faces();
  const Eigen::MatrixX3d Xd = D.V * s;

  FabricModel model;
  model.F = D.F;
  model.rest = in.rest * s;
  model.stiffness = mat.stiffness;
  model.poisson = mat.poisson;
  if (mat.orthotropic()) {  // the rest triangles have their warp along u (pattern_rest)
    model.stiffness_weft = mat.stiffness_weft;
    model.shear_stiffness = mat.shear_stiffness;
  }
  model.fixed = in.anchors;
  const double t = mat.thickness_mm * 1e-3;
  model.bending_stiffness = mat.stiffness * t * t / (12 * (1 - mat.poisson * mat.poisson));
  model.bending = bending_operator(Xd, D.F);
  model.bending_reference = Xd;
  model.forces = Eigen::MatrixX3d::Zero(nv, 3);
  const Vec3 wind = o.wind_pressure > 0 ? Vec3(o.wind_direction.normalized()) : Vec3::Zero();
  if (o.wind_pressure > 0) model.pressure = Eigen::VectorXd::Zero(nf);
  double load_total = 0;
  for (int f = 0; f < nf; ++f) {
    const Vec3 a = Xd.row(D.F(f, 0)), b = Xd.row(D.F(f, 1)), c = Xd.row(D.F(f, 2));
    const Vec3 an = 0.5 * (b - a).cross(c - a);  // area normal of the design
    double down = 0;
    if (o.gravity) down += mat.weight * kGravity * rest_area(model.rest, f);
    down += o.snow * std::abs(an.z());
    load_total += down;
    for (int k = 0; k < 3; ++k) model.forces(D.F(f, k), 2) -= down / 3;
    if (o.wind_pressure > 0 && an.norm() > 0) model.pressure(f) = o.wind_pressure * an.normalized().dot(wind);
  }
  for (size_t ci = 0; ci < in.cables.size(); ++ci) {
    const SimCable& c = in.cables[ci];
    for (size_t k = 0; k + 1 < c.vertices.size(); ++k) {
      const int a = c.vertices[k], b = c.vertices[k + 1];
      const double len = (Xd.row(b) - Xd.row(a)).norm();
      if (!(len > 0)) continue;
      model.cables.push_back({a, b, len / (1 + c.tension / o.cable_stiffness), o.cable_stiffness, static_cast<int>(ci)});
    }
  }

  SimulationResult r;
  FabricOptions fo = o.solver;
  if (fo.threads == 0) fo.threads = o.threads;
  r.equilibrium = solve_fabric(model, Xd, fo);
  const FabricResult& eq = r.equilibrium;
  r.converged = eq.converged;
  r.simulated = TriMesh{eq.X / s, D.F};
  r.load_total = load_total;

  // Deviation, two-sided, % of the target's diagonal.
  const double diag = bbox_diagonal(in.target.V);
  DistanceOptions dopt;
  dopt.threads = o.threads;
  const DistanceQuery qt(in.target), qs(r.simulated), qd(D);
  const HausdorffResult ht = two_sided_distance(r.simulated, qs, in.target, qt, dopt);
  DistanceOptions coarse = dopt;  // vs the designed membrane: informative, fewer samples
  coarse.target_samples = 20000;
  const HausdorffResult hd = two_sided_distance(r.simulated, qs, D, qd, coarse);
  r.target_avg_pct = 100 * 0.5 * (ht.a_to_b.mean + ht.b_to_a.mean) / diag;
  r.target_max_pct = 100 * ht.hausdorff / diag;
  r.design_avg_pct = 100 * 0.5 * (hd.a_to_b.mean + hd.b_to_a.mean) / diag;
  r.design_max_pct = 100 * hd.hausdorff / diag;
  r.vertex_deviation_pct = qt.distances(r.simulated.V, o.threads) * (100 / diag);
  r.max_displacement_pct = 100 * (r.simulated.V - D.V).rowwise().norm().maxCoeff() / diag;

  // Recovered states: the stress tensor of each face averaged with its
  // edge neighbours' (area-weighted), so that a single triangle whose
  // pattern came out a little large does not count as a slack region.
  {
    const Topology topo = build_topology(D);
    const double eps = 1e-3 * std::max(1e-12, o.prestress_reference);
    r.recovered_state.assign(nf, FabricState::Slack);
    for (int f = 0; f < nf; ++f) {
      Eigen::Matrix3d T = eq.area(f) * eq.cauchy[f];
      double w = eq.area(f);
      for (int k = 0; k < 3; ++k) {
        const int e = topo.face_edges(f, k);
        const int g = topo.edge_faces(e, 0) == f ? topo.edge_faces(e, 1) : topo.edge_faces(e, 0);
        if (g < 0) continue;
        T += eq.area(g) * eq.cauchy[g];
        w += eq.area(g);
      }
      if (!(w > 0)) continue;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(T / w, Eigen::EigenvaluesOnly);
      const double s1 = es.eigenvalues()(2), s2 = es.eigenvalues()(1);
      r.recovered_state[f] = s1 <= eps ? FabricState::Slack : s2 <= eps ? FabricState::Wrinkled : FabricState::Taut;
    }
  }

  // Fabric figures, weighted by rest area.
  double area = 0, slack = 0, wrinkled = 0, strain_sum = 0, stress_sum = 0, element_slack = 0, element_wrinkled = 0;
  for (int f = 0; f < nf; ++f) {
    const double a = rest_area(model.rest, f);
    area += a;
    slack += r.recovered_state[f] == FabricState::Slack ? a : 0;
    wrinkled += r.recovered_state[f] == FabricState::Wrinkled ? a : 0;
    element_slack += eq.state[f] == FabricState::Slack ? a : 0;
    element_wrinkled += eq.state[f] == FabricState::Wrinkled ? a : 0;
    strain_sum += a * eq.strain(f, 0);
    stress_sum += a * eq.stress(f, 0);
    r.strain_max_pct = std::max(r.strain_max_pct, 100 * eq.strain(f, 0));
    r.stress_max = std::max(r.stress_max, eq.stress(f, 0));
  }
  if (area > 0) {
    r.slack_pct = 100 * slack / area;
    r.wrinkled_pct = 100 * wrinkled / area;
    r.element_slack_pct = 100 * element_slack / area;
    r.element_wrinkled_pct = 100 * element_wrinkled / area;
    r.strain_avg_pct = 100 * strain_sum / area;
    r.stress_avg = stress_sum / area;
  }
  r.strength_ratio = mat.strength > 0 ? r.stress_max / mat.strength : 0;
  for (int k = 0; k < eq.reactions.rows(); ++k) r.anchor_forces.push_back(-eq.reactions.row(k).transpose());
  r.cable_max.assign(in.cables.size(), 0.0);
  r.cable_mean.assign(in.cables.size(), 0.0);
  std::vector<double> len(in.cables.size(), 0.0);
  for (size_t k = 0; k < model.cables.size(); ++k) {
    const AxialElement& c = model.cables[k];
    const double l = (eq.X.row(c.b) - eq.X.row(c.a)).norm();
    r.cable_max[c.group] = std::max(r.cable_max[c.group], eq.cable_tension(k));
    r.cable_mean[c.group] += l * eq.cable_tension(k);
    len[c.group] += l;
  }
  for (size_t c = 0; c < len.size(); ++c)
    if (len[c] > 0) r.cable_mean[c] /= len[c];

  // Verdict.
  if (!eq.converged) {
    r.reason = "the simulation did not converge: " + eq.failure;
  } else if (r.target_max_pct > 100 * o.delta) {
    r.reason = fmt("the simulated shape deviates %.2f%% of the diagonal from the target, more than delta = %.2f%%",
                   r.target_max_pct, 100 * o.delta);
  } else if (r.slack_pct > o.max_slack_pct) {
    r.reason = fmt("%.2f%% of the fabric is slack (no tension), more than the limit of %.2f%%", r.slack_pct,
                   o.max_slack_pct);
  }
  r.valid = r.reason.empty();
  r.time_s = seconds_since(t0);
  return r;
}

}  // namespace velum
