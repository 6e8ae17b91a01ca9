// The Python module `velum` (issue 22): the C++ core on numpy arrays.
// Arrays in are checked (dtype, shape, contiguity: ValueError naming the
// argument) and copied; arrays out are new numpy arrays. design() releases
// the GIL; its progress callback runs under the GIL on the calling thread,
// which also checks for Ctrl-C (KeyboardInterrupt, nothing written). Errors of
// the core become velum.InvalidInputError (a ValueError), velum.SolverError
// (a RuntimeError) and OSError, with the messages of the command line.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "velum/core/errors.hpp"
#include "velum/core/linear_solver.hpp"
#include "velum/core/timing.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/symmetric_field.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/mesh/symmetry.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/pipeline/pattern_pieces.hpp"
#include "velum/pipeline/simulation_input.hpp"
#include "velum/pipeline/stage_runs.hpp"
#include "velum/pipeline/stages.hpp"
#include "velum/report/design_files.hpp"
#include "velum/run/checked_design.hpp"
#include "velum/run/simulation_check.hpp"

namespace py = pybind11;
using namespace velum;

namespace {

// Thrown by the progress callback when Python has an error pending (a
// KeyboardInterrupt, or the callback raised): the design stops, the binding
// raises the Python error again.
struct PythonErrorPending {};

template <class Derived>
py::array_t<typename Derived::Scalar> to_numpy(const Eigen::MatrixBase<Derived>& M) {
  py::array_t<typename Derived::Scalar> a({M.rows(), M.cols()});
  auto r = a.template mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) r(i, j) = M(i, j);
  return a;
}

template <class T>
py::array_t<T> to_numpy(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// An (n, 3) C-contiguous array of the given kind ('f' floating, 'i' integer).
py::array checked(const py::handle& h, const char* name, char kind) {
  if (!py::isinstance<py::array>(h))
    throw py::value_error(std::string(name) + " must be a numpy array of shape (n, 3), not " +
                          std::string(py::str(py::type::of(h).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(h);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + " must have shape (n, 3); it has shape " +
                          std::string(py::str(a.attr("shape"))));
  const char k = a.dtype().kind();
  if (kind == 'f' && k != 'f')
    throw py::value_error(std::string(name) + " must be a floating array (float64 or float32), not " +
                          std::string(py::str(a.dtype())));
  if (kind == 'i' && k != 'i' && k != 'u')
    throw py::value_error(std::string(name) + " must be an integer array, not " + std::string(py::str(a.dtype())));
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(std::string(name) + " must be C-contiguous (use numpy.ascontiguousarray)");
  return a;
}

TriMesh to_mesh(const py::handle& V, const py::handle& F) {
  const auto v = py::array_t<double, py::array::forcecast>::ensure(checked(V, "V", 'f'));
  const auto f = py::array_t<long long, py::array::forcecast>::ensure(checked(F, "F", 'i'));
  TriMesh m;
  m.V.resize(v.shape(0), 3);
  m.F.resize(f.shape(0), 3);
  const auto rv = v.unchecked<2>();
  const auto rf = f.unchecked<2>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    for (int j = 0; j < 3; ++j) m.V(i, j) = rv(i, j);
  for (py::ssize_t i = 0; i < f.shape(0); ++i)
    for (int j = 0; j < 3; ++j) {
      const long long x = rf(i, j);
      if (x < 0 || x >= v.shape(0))
        throw py::value_error("F[" + std::to_string(i) + ", " + std::to_string(j) + "] = " + std::to_string(x) +
                              " is not a vertex index (V has " + std::to_string(v.shape(0)) + " rows)");
      m.F(i, j) = static_cast<int>(x);
    }
  return m;
}

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A mesh as the Python class Mesh(V, F).
py::object mesh_object(const TriMesh& m) {
  return py::module_::import("velum").attr("Mesh")(to_numpy(m.V), to_numpy(m.F));
}

// The result of design(): the checked design as `velum design` makes it (for
// save()), the cleaned input and the parameters (for simulate()).
struct Design {
  CheckedDesign c;
  TriMesh input;
  DesignParams params;
  const DesignResult& r() const { return c.result; }
};

// The result of Design.simulate(): the C++ result and simulation.json.
struct Simulation {
  SimulationResult r;
  nlohmann::json doc;
};

py::dict patterns_of(const DesignResult& r) {
  py::dict out;
  for (const PatchMap& p : r.patterns) {
    py::dict d;
    d["vertices"] = to_numpy(p.vertices);
    d["faces"] = to_numpy(p.faces);
    d["F"] = to_numpy(p.F);
    d["uv"] = to_numpy(p.uv);
    d["bijective"] = p.bijective;
    d["avg_distortion_pct"] = p.avg_d;
    d["max_distortion_pct"] = p.max_d;
    d["mirror_of"] = p.mirror_of;
    out[py::int_(p.id)] = d;
  }
  return out;
}

// Anchors as arrays: positions (Vec3 -> input units by `place`), forces
// (times force_scale, under force_key), vertices, kinds.
template <class Place>
py::dict anchors_dict(const std::vector<Anchor>& anchors, Place place, double force_scale, const char* force_key) {
  Eigen::MatrixXd pos(anchors.size(), 3), force(anchors.size(), 3);
  std::vector<int> vertex;
  py::list kind;
  for (size_t i = 0; i < anchors.size(); ++i) {
    pos.row(i) = place(anchors[i].position).transpose();
    force.row(i) = force_scale * anchors[i].force.transpose();
    vertex.push_back(anchors[i].vertex);
    kind.append(anchor_kind_name(anchors[i].kind));
  }
  py::dict d;
  d["positions"] = to_numpy(pos);
  d[force_key] = to_numpy(force);
  d["vertices"] = to_numpy(vertex);
  d["kinds"] = kind;
  return d;
}

py::list cables_of(const Design& d) {
  py::list out;
  const auto& spans = d.c.doc.at("cables");
  for (size_t i = 0; i < d.r().cables.size(); ++i) {
    const CableSpan& c = d.r().cables[i];
    Eigen::MatrixXd pos(c.vertices.size(), 3);
    for (size_t k = 0; k < c.vertices.size(); ++k) pos.row(k) = d.r().membrane.V.row(c.vertices[k]);
    py::dict span;
    span["kind"] = c.seam_cable >= 0 ? "seam" : "edge";
    span["vertices"] = to_numpy(c.vertices);
    span["positions"] = to_numpy(pos);
    span["tension"] = spans.at(i).at("tension").get<double>();
    out.append(span);
  }
  return out;
}

Design run_design(const py::handle& V, const py::handle& F, double delta, const std::string& edges,
                  const std::string& symmetry, std::uint64_t seed, int threads, const py::object& progress,
                  const std::string& source, const std::string& units, bool patterns, bool simulate,
                  const std::string& material, const py::object& edits) {
  CheckedDesignOptions o;
  DesignParams& params = o.params;
  params.delta_max = delta;
  if (edges != "cable" && edges != "free") throw InvalidInputError("edges '" + edges + "': expected cable or free");
  params.edges = edges == "free" ? EdgeModel::Free : EdgeModel::Cable;
  params.symmetry = parse_symmetry(symmetry);
  params.seed = seed;
  params.threads = threads;
  if (!edits.is_none()) {  // an edit list as velum design --edits reads it (a dict, or a list of edits)
    const py::object text = py::module_::import("json").attr("dumps")(
        py::isinstance<py::list>(edits) ? py::object(py::dict(py::arg("schema") = 1, py::arg("edits") = edits)) : edits);
    o.edits = nlohmann::json::parse(text.cast<std::string>());
    o.layout_params = layout_params(o.edits, params, "edits");  // anchor edits keep a layout, as velum design
    apply_edits(o.edits, params, "edits");
  }
  o.input.path = source;
  o.input.units = units;
  o.version = VELUM_VERSION;
  o.patterns = patterns;
  o.fabrication.patterns.units = parse_length_unit(units);
  o.simulate = simulate;
  o.simulation.material = find_material(material);
  validate(o);
  const Surface surface = make_surface(to_mesh(V, F), source);
  o.input.warnings = surface.report.warnings;
  // Progress: under the GIL on this thread; a pending Ctrl-C or a raise in
  // the callback stops the design.
  const ProgressFn report = [&progress](std::string_view stage, double fraction, std::string_view message) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw PythonErrorPending{};
    if (progress.is_none()) return;
    try {
      progress(std::string(stage), fraction, std::string(message));
    } catch (py::error_already_set& e) {
      e.restore();
      throw PythonErrorPending{};
    }
  };
  // Warnings (no cutting patterns) become Python UserWarnings after the work;
  // the notes (a wider sheet, the retries) are in design.json too and are dropped here.
  std::vector<std::pair<bool, std::string>> lines;
  Design d;
  try {
    py::gil_scoped_release release;
    d.c = design_and_check(surface.mesh, o, report, [&lines](bool warning, const std::string& line) {
      lines.emplace_back(warning, line);
    });
  } catch (const PythonErrorPending&) {
    throw py::error_already_set();
  }
  for (const auto& [warning, line] : lines)
    if (warning && PyErr_WarnEx(PyExc_UserWarning, ("velum: " + line).c_str(), 1) < 0) throw py::error_already_set();
  d.input = surface.mesh;
  d.params = params;
  return d;
}

// The check of velum design: the cut patterns (compensated for the material
// along each pattern's warp) welded, pinned, tensioned and loaded.
Simulation run_simulation(const Design& d, const std::string& material, std::optional<double> prestress, bool gravity,
                          double snow, double wind_pressure, const std::array<double, 3>& wind_direction,
                          double metres_per_unit) {
  if (d.r().anchors.empty() || d.r().patterns.empty())
    throw InvalidInputError("the design has no anchors or no patterns: nothing to simulate (" +
                            (d.r().reason.empty() ? std::string("no anchors") : d.r().reason) + ")");
  SimulateOptions o;
  o.material = find_material(material);
  o.gravity = gravity;
  o.snow = snow;
  o.wind_pressure = wind_pressure;
  o.wind_direction = Vec3(wind_direction[0], wind_direction[1], wind_direction[2]);
  o.delta = d.params.delta_max;
  o.threads = d.params.threads;
  const double p = prestress.value_or(d.params.prestress);
  o.prestress_reference = p;
  const Shrink shrink = prestress_shrink(o.material, p);
  const PatternsResult* roll = d.c.fabrication ? &d.c.fabrication->patterns : nullptr;
  SimulationInput in = cut_simulation_input(d.r(), roll, shrink.warp, shrink.weft, p, metres_per_unit);
  in.target = d.input;  // measured against the input, as the design's Max E
  Simulation s;
  {
    py::gil_scoped_release release;
    s.r = simulate(in, o);
  }
  s.doc = simulation_json(s.r, o, in);
  return s;
}

// velum field: the design's working mesh (input units) and its cross field,
// as a dict (mesh, directions, normals, singularities, stats).
py::dict run_cross_field(const py::handle& V, const py::handle& F, double alignment, const std::string& symmetry,
                         int rings) {
  DesignParams params;
  params.field_alignment = alignment;
  params.symmetry = parse_symmetry(symmetry);
  if (!(alignment >= 0)) throw InvalidInputError("alignment must be >= 0");
  if (rings < 0) throw InvalidInputError("rings must be >= 0 (0 = automatic)");
  const Surface surface = make_surface(to_mesh(V, F), "python");
  py::dict out;
  Eigen::MatrixXd dir, normal;
  CrossField field;
  PreparedSurface prep;
  {
    py::gil_scoped_release release;
    prep = prepare_surface(surface.mesh, params);
    CrossFieldOptions options;
    options.alignment = alignment;
    options.curvature.rings = rings;
    field = compute_cross_field(prep.work, prep.topo, options);
    if (prep.symmetry) symmetrize_field(field, prep.work, prep.topo, *prep.symmetry);
  }
  const int nv = prep.work.num_vertices();
  dir.resize(nv, 3);
  for (int v = 0; v < nv; ++v) dir.row(v) = field.direction(v, 0).transpose();
  py::list sing;
  for (const Singularity& sg : field.singularities) {
    py::dict d;
    d["face"] = sg.face;
    d["index"] = sg.index;
    d["position"] = to_numpy(Eigen::MatrixXd(prep.to_input(sg.position.transpose())));
    sing.append(d);
  }
  const FieldStats st = field_stats(field, prep.topo);
  py::dict stats;
  stats["euler_characteristic"] = st.euler_characteristic;
  stats["singularities"] = st.singularities;
  stats["positive"] = st.positive;
  stats["negative"] = st.negative;
  stats["index_sum"] = st.index_sum;
  stats["alignment_mean_deg"] = st.alignment_mean_deg;
  stats["alignment_p95_deg"] = st.alignment_p95_deg;
  stats["alignment_vertices"] = st.alignment_vertices;
  stats["jump_mean_deg"] = st.jump_mean_deg;
  stats["jump_max_deg"] = st.jump_max_deg;
  stats["anisotropy_mean"] = st.anisotropy_mean;
  stats["fallback_components"] = st.fallback_components;
  out["mesh"] = mesh_object(TriMesh{prep.to_input(prep.work.V), prep.work.F});
  out["directions"] = to_numpy(dir);
  out["normals"] = to_numpy(field.normal);
  out["singularities"] = sing;
  out["stats"] = stats;
  return out;
}

// velum layout: the working mesh cut into patches.
py::dict run_layout(const py::handle& V, const py::handle& F, std::optional<int> paths, std::optional<int> voronoi,
                    int seeds, std::uint64_t seed, bool smooth, const std::string& symmetry) {
  LayoutStageOptions o;
  o.paths = paths.value_or(-1);
  o.voronoi = voronoi.value_or(-1);
  if ((paths && *paths < 0) || (voronoi && *voronoi <= 0))
    throw InvalidInputError("paths must be >= 0 and voronoi > 0");
  o.seeds = seeds;
  o.seed = seed;
  o.smooth = smooth;
  o.symmetry = parse_symmetry(symmetry);
  const Surface surface = make_surface(to_mesh(V, F), "python");
  LayoutStage run;
  {
    py::gil_scoped_release release;
    run = run_layout_stage(surface.mesh, o);
  }
  py::dict out;
  const Eigen::VectorXi& fp = run.layout.face_patch;
  out["mesh"] = mesh_object(run.mesh);
  out["patches"] = to_numpy(std::vector<int>(fp.data(), fp.data() + fp.size()));
  py::list seams;
  for (const auto& line : run.seams) seams.append(to_numpy(line));
  out["seams"] = seams;
  out["valid"] = run.layout.valid;
  out["summary"] = to_python(run.summary);
  return out;
}

// velum membrane / velum flatten: the stage run of the surface (V, F).
StageRun stage_run(const py::handle& V, const py::handle& F, int paths, double delta, const std::string& edges,
                   std::optional<double> cable_tension, double prestress, const std::string& symmetry, bool exact,
                   std::uint64_t seed, int threads, DesignParams& params) {
  params.delta_max = delta;
  params.symmetry = parse_symmetry(symmetry);
  params.anchor_solver = exact ? AnchorSolver::Exact : AnchorSolver::Fast;
  params.seed = seed;
  params.threads = threads;
  StageEdges e;
  if (edges == "cable") e.edges = EdgeModel::Cable;
  else if (edges != "free") throw InvalidInputError("edges '" + edges + "': expected free or cable");
  if (cable_tension && e.edges == EdgeModel::Free) throw InvalidInputError("--cable-tension needs --edges cable");
  e.cable_tension = cable_tension.value_or(0.0);
  e.prestress = prestress;
  const Surface surface = make_surface(to_mesh(V, F), "python");
  py::gil_scoped_release release;
  return run_membrane_stage(surface.mesh, params, paths, e);
}

py::dict stage_common(const StageRun& run) {
  py::dict out;
  const Eigen::VectorXi& fp = run.ps->layout().face_patch;
  out["target"] = mesh_object(TriMesh{run.prep.to_input(run.target.V), run.target.F});
  out["patches"] = to_numpy(std::vector<int>(fp.data(), fp.data() + fp.size()));
  // Forces in kN: x prestress x diagonal (the run is on the diagonal-1 copy).
  out["anchors"] = anchors_dict(
      run.membrane.anchors, [&](const Vec3& p) { return Vec3(run.prep.to_input(p.transpose()).transpose()); },
      run.edges.prestress * run.prep.diag, "forces_kN");
  return out;
}

// velum membrane (flat = false: the equilibrium and membrane.json) or velum
// flatten (the developed surface, its patterns and flatten.json).
py::dict run_stage(bool flat, const py::handle& V, const py::handle& F, int paths, double delta,
                   const std::string& edges, std::optional<double> cable_tension, double prestress,
                   const std::string& symmetry, bool exact, std::uint64_t seed, int threads) {
  const auto t0 = Clock::now();
  DesignParams params;
  const StageRun run = stage_run(V, F, paths, delta, edges, cable_tension, prestress, symmetry, exact, seed, threads, params);
  py::dict out = stage_common(run);
  if (!flat) {
    out["membrane"] = mesh_object(TriMesh{run.prep.to_input(run.membrane.positions), run.target.F});
    out["summary"] = to_python(membrane_stage_json(run, params, seconds_since(t0)));
    return out;
  }
  DevelopResult dev;
  {
    py::gil_scoped_release release;
    dev = run_flatten_stage(run, params);
  }
  out["membrane"] = mesh_object(TriMesh{run.prep.to_input(dev.V), run.target.F});
  const nlohmann::json summary = flatten_stage_json(run, dev, params, seconds_since(t0));
  DesignResult r;  // the patterns in input units, as design's
  for (PatchMap& pm : dev.patches) pm.uv *= run.prep.diag;
  r.patterns = std::move(dev.patches);
  out["patterns"] = patterns_of(r);
  out["summary"] = to_python(summary);
  return out;
}

// Writes the design files into a new folder, all or nothing (a temporary
// folder beside it, renamed at the end).
void save(const Design& d, const std::string& folder, bool force) {
  namespace fs = std::filesystem;
  const fs::path dir(folder);
  if (fs::exists(dir) && !force)
    throw IOError("output folder " + folder + " exists already (use force=True to replace it)");
  const fs::path tmp = dir.parent_path() / ("." + dir.filename().string() + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  try {
    write_design_folder(tmp.string(), d.c);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir);
}

}  // namespace

PYBIND11_MODULE(_velum, m) {
  m.doc() = "Velum's C++ core: tensile structures from free-form surfaces (see the velum package).";
  m.attr("__version__") = VELUM_VERSION;
  velum::use_single_threaded_blas();  // as the command line: the same results, no spinning BLAS threads
  // The exception classes live in velum/__init__.py (subclasses of ValueError / RuntimeError).
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    const py::module_ velum = py::module_::import("velum");
    try {
      std::rethrow_exception(p);
    } catch (const InvalidInputError& e) {
      PyErr_SetString(velum.attr("InvalidInputError").ptr(), e.what());
    } catch (const SolverError& e) {
      PyErr_SetString(velum.attr("SolverError").ptr(), e.what());
    } catch (const IOError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  m.def(
      "read_mesh", [](const std::string& path) { return mesh_object(load_surface(path).mesh); }, py::arg("path"),
      "Reads and cleans a mesh file (OBJ, OFF, PLY, STL) as `velum design` does: Mesh(V, F).");
  m.def(
      "example",
      [](const std::string& name, std::optional<int> resolution) {
        return mesh_object(make_example(name, resolution.value_or(0)));
      },
      py::arg("name"), py::arg("resolution") = py::none(),
      "A built-in example surface (`velum example --list`): Mesh(V, F).");
  m.def("example_names", &example_names, "The names of the built-in examples.");

  py::class_<Design>(m, "Design", "A designed tensile structure (the result of velum.design).")
      .def_property_readonly("valid", [](const Design& d) { return d.r().valid; })
      .def_property_readonly("reason", [](const Design& d) { return d.r().reason; })
      .def_property_readonly("membrane", [](const Design& d) { return mesh_object(d.r().membrane); },
                             "The final membrane: Mesh(V, F), input units.")
      .def_property_readonly("target", [](const Design& d) { return mesh_object(d.r().target); },
                             "The working mesh the layout lives on (same faces as the membrane).")
      .def_property_readonly("patches", [](const Design& d) { return to_numpy(std::vector<int>(
                                                                  d.r().layout.face_patch.data(),
                                                                  d.r().layout.face_patch.data() + d.r().layout.face_patch.size())); },
                             "Patch id of every face (int array).")
      .def_property_readonly("patterns", [](const Design& d) { return patterns_of(d.r()); },
                             "Flat patterns by patch id: vertices (membrane ids), faces, F (local), uv (input units).")
      .def_property_readonly("anchors", [](const Design& d) { return anchors_dict(d.r().anchors, [](const Vec3& p) { return p; }, 1.0, "forces"); },
                             "Anchors: positions, forces (per unit prestress), vertices, kinds.")
      .def_property_readonly("cables", &cables_of,
                             "Cable spans (edge cables between anchors, ridge and valley cables along seams): a list "
                             "of dicts with kind (edge or seam), vertices (membrane vertex ids along the span), "
                             "positions (input units) and tension (per unit prestress, as design.json).")
      .def_property_readonly("summary", [](const Design& d) { return to_python(d.c.doc.at("summary")); },
                             "The summary of design.json (the same keys).")
      .def("to_json", [](const Design& d) { return to_python(d.c.doc); }, "design.json as a dict.")
      .def("save", &save, py::arg("folder"), py::arg("force") = false,
           "Writes into folder what `velum design` writes, all or nothing: design.json, membrane.obj, layout.ply, "
           "seams.obj, anchors.csv, edges.obj, the cutting patterns (patterns.svg, .dxf, .pdf, pieces.json), the "
           "simulation (simulation.json, simulated.obj), the previews (preview-*.png) and report.html.")
      .def("simulate", &run_simulation, py::kw_only(), py::arg("material") = "pvc", py::arg("prestress") = py::none(),
           py::arg("gravity") = true, py::arg("snow") = 0.0, py::arg("wind_pressure") = 0.0,
           py::arg("wind_direction") = std::array<double, 3>{1, 0, 0}, py::arg("metres_per_unit") = 1.0,
           "The check of velum design: the cut patterns, compensated for the material (pvc, ptfe or paper) at the "
           "prestress (kN/m; default the design's), welded, pinned at the anchors and tensioned under self-weight "
           "(gravity), snow and wind (kPa). The GIL is released while it runs.");

  py::class_<Simulation>(m, "Simulation", "The simulated shape of a design's cut patterns (Design.simulate).")
      .def_property_readonly("valid", [](const Simulation& s) { return s.r.valid; })
      .def_property_readonly("reason", [](const Simulation& s) { return s.r.reason; })
      .def_property_readonly("simulated", [](const Simulation& s) { return mesh_object(s.r.simulated); },
                             "The equilibrium shape: Mesh(V, F), the design's units.")
      .def_property_readonly("anchor_forces",
                             [](const Simulation& s) {
                               Eigen::MatrixXd f(s.r.anchor_forces.size(), 3);
                               for (size_t i = 0; i < s.r.anchor_forces.size(); ++i) f.row(i) = s.r.anchor_forces[i];
                               return to_numpy(f);
                             },
                             "The force on every anchor, kN (#anchors, 3), in the order of Design.anchors.")
      .def("to_json", [](const Simulation& s) { return to_python(s.doc); },
           "simulation.json as a dict (design.json's simulation block, with solver.time_s).");

  m.def("cross_field", &run_cross_field, py::arg("V"), py::arg("F"), py::kw_only(), py::arg("alignment") = 1.0,
        py::arg("symmetry") = "auto", py::arg("rings") = 0,
        "velum field: the design's working mesh (input units) and its cross field: a dict with mesh, "
        "directions (one of the four per vertex, unit, tangent), normals, singularities (face, index in "
        "quarter turns, position) and stats (the summary of velum field --json).");
  m.def("layout", &run_layout, py::arg("V"), py::arg("F"), py::kw_only(), py::arg("paths") = py::none(),
        py::arg("voronoi") = py::none(), py::arg("seeds") = 40, py::arg("seed") = 1, py::arg("smooth") = true,
        py::arg("symmetry") = "auto",
        "velum layout: the design's working mesh cut along field-aligned paths (`paths` more after the topology "
        "repair) or into `voronoi` geodesic Voronoi regions (give exactly one): a dict with mesh, patches (per "
        "face), seams (polylines of mesh vertex ids), valid and summary (layout.json).");
  for (const bool flat : {false, true}) {
    m.def(
        flat ? "flatten" : "membrane",
        [flat](const py::handle& V, const py::handle& F, int paths, double delta, const std::string& edges,
               std::optional<double> cable_tension, double prestress, const std::string& symmetry, bool exact,
               std::uint64_t seed, int threads) {
          return run_stage(flat, V, F, paths, delta, edges, cable_tension, prestress, symmetry, exact, seed, threads);
        },
        py::arg("V"), py::arg("F"), py::kw_only(), py::arg("paths") = 0, py::arg("delta") = 0.02,
        py::arg("edges") = "free", py::arg("cable_tension") = py::none(), py::arg("prestress") = 1.0,
        py::arg("symmetry") = "auto", py::arg("exact") = false, py::arg("seed") = 1, py::arg("threads") = 0,
        flat ? "velum flatten: the layout with `paths` greedy paths after the topology repair, the anchors at the "
               "full delta, then the developability loop: a dict with target, patches, anchors, membrane (the "
               "developed surface), patterns and summary (flatten.json)."
             : "velum membrane: the layout with `paths` greedy paths after the topology repair and the anchors at "
               "the full delta (the anchor problem itself): a dict with target, patches, anchors (positions, "
               "forces_kN, vertices, kinds), membrane (the equilibrium) and summary (membrane.json).");
  }
  m.def("design", &run_design, py::arg("V"), py::arg("F"), py::kw_only(), py::arg("delta") = 0.02,
        py::arg("edges") = "cable", py::arg("symmetry") = "auto", py::arg("seed") = 1, py::arg("threads") = 0,
        py::arg("progress") = py::none(), py::arg("source") = "python", py::arg("units") = "m",
        py::arg("patterns") = true, py::arg("simulate") = true, py::arg("material") = "pvc",
        py::arg("edits") = py::none(),
        "Designs a tensile structure for the surface (V, F) as `velum design` does: the design, its cutting "
        "patterns (patterns=False: none, as --no-patterns) and the simulation check of those patterns in the "
        "material (simulate=False: none, as --no-simulate), with its retries; valid and reason include the "
        "check's verdict. delta: delta_max, a fraction of the bounding box diagonal; edges: cable or free; "
        "symmetry: auto, none, x, y, xy or planes nx,ny,nz,d joined by '/' (as velum design --symmetry); "
        "progress(stage, fraction, message) is called on this thread (fraction < 0: none); source is what "
        "design.json says of the input and units the real unit of its coordinates (mm, cm, m or in). "
        "edits: the designer's edit list (as velum design --edits and the folder's edits.json: "
        "{'schema': 1, 'edits': [...]}, or just the list), applied after the other arguments: "
        "{'op': 'pin_anchor' or 'remove_anchor', 'position': [x, y, z]}, {'op': 'set', 'delta': ..., 'edges': ..., "
        "'cable_tension': ...}. Warnings (no cutting patterns) are Python UserWarnings.");
}
