#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include "cli.hpp"
#include "velum/core/text.hpp"
#include "interrupt.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/remesh.hpp"

namespace fs = std::filesystem;

namespace velum::app {

namespace {
/// A CLI11 check from a parser that throws InvalidInputError.
template <class Parse>
CLI::Validator parsed_by(Parse parse, const std::string& name) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
        } catch (const InvalidInputError& e) {
          return e.what();
        }
        return {};
      },
      "", name);
}
}  // namespace

void add_symmetry_option(CLI::App* sub, std::string& value) {
  sub->add_option("--symmetry", value,
                  "Mirror symmetry: auto (find up to two orthogonal planes of the input), none, x, y, xy, or "
                  "planes nx,ny,nz,d (normal . p = d, input units), two joined by '/'")
      ->check(parsed_by([](const std::string& t) { parse_symmetry(t); }, "SYMMETRY"))
      ->capture_default_str();
}

void parse_ground(const std::string& s, DesignParams& p) {
  if (s == "none") {
    p.ground = GroundMode::None;
  } else if (s == "auto") {
    p.ground = GroundMode::Auto;
  } else if (s.rfind("z=", 0) == 0) {
    p.ground = GroundMode::Height;
    const std::optional<double> z = whole_double(s.substr(2));
    if (!z || !std::isfinite(*z)) throw InvalidInputError("--ground " + s + ": expected z=NUMBER");
    p.ground_height = *z;
  } else {
    throw InvalidInputError("--ground " + s + ": expected auto, none or z=VALUE");
  }
}

void add_ground_option(CLI::App* sub, std::string& value) {
  sub->add_option("--ground", value, "Ground anchors: none, auto (lowest boundary) or z=VALUE")
      ->check(parsed_by([](const std::string& t) { DesignParams p; parse_ground(t, p); }, "GROUND"))
      ->capture_default_str();
}

BoundarySpec parse_boundary(const std::string& value) {
  BoundarySpec spec;
  std::stringstream parts(value);
  std::string item;
  bool any = false;
  while (std::getline(parts, item, ',')) {
    any = true;
    if (item == "auto") {
      spec.auto_rings = true;
      continue;
    }
    if (item == "none") {
      spec.auto_rings = false;
      continue;
    }
    const size_t eq = item.find('=');
    const std::optional<int> index = eq != std::string::npos ? whole_int(item.substr(0, eq)) : std::nullopt;
    if (!index || *index < 0)
      throw InvalidInputError("--boundary " + value + ": '" + item +
                              "' is not auto, none or LOOP=free|cable|fixed (LOOP: a number from velum info)");
    LoopSupport support;
    try {
      support = parse_loop_support(item.substr(eq + 1));
    } catch (const InvalidInputError&) {
      throw InvalidInputError("--boundary " + value + ": '" + item.substr(eq + 1) +
                              "' is not free, cable, fixed or default");
    }
    spec.loops.emplace_back(*index, support);
  }
  if (!any) throw InvalidInputError("--boundary: empty value; expected auto, none or LOOP=free|cable|fixed,...");
  return spec;
}

int parse_masts(const std::string& value) {
  if (value == "auto") return -1;
  if (value == "none") return 0;
  const std::optional<int> n = whole_int(value);
  if (!n || *n < 0) throw InvalidInputError("--masts " + value + ": expected auto, none or a count");
  return *n;
}

double parse_creases(const std::string& value) {
  if (value == "none") return 0.0;
  const std::optional<double> deg = whole_double(value);
  if (!deg || !(*deg > 0 && *deg < 180))
    throw InvalidInputError("--creases " + value + ": expected none or a dihedral angle in degrees in (0, 180)");
  return *deg;
}

void add_creases_option(CLI::App* sub, std::string& value) {
  sub->add_option("--creases", value,
                  "Ridge and valley cables: creases where the faces meet at more than DEG degrees and that join "
                  "two boundary points become the first seams, each with a cable holding the fold, anchored at "
                  "its ends (`velum info` lists them); none: no crease cables")
      ->check(parsed_by([](const std::string& t) { parse_creases(t); }, "DEG|none"))
      ->capture_default_str();
}

void add_masts_option(CLI::App* sub, std::string& value) {
  sub->add_option("--masts", value,
                  "Mast candidates at the peaks of the surface: auto (every peak), none, or N (the N highest); "
                  "the anchor solver uses those that help, drawn and listed apart (masts.csv)")
      ->check(parsed_by([](const std::string& t) { parse_masts(t); }, "MASTS"))
      ->capture_default_str();
}

void add_boundary_option(CLI::App* sub, std::string& value) {
  sub->add_option("--boundary", value,
                  "How each boundary loop is held: auto (a small inner loop is a mast ring, a loop on the "
                  "--ground is fixed; the others follow --edges), none (no rules), and LOOP=free|cable|fixed "
                  "for loops numbered as velum info lists them, joined by commas (e.g. auto,1=fixed)")
      ->check(parsed_by([](const std::string& t) { parse_boundary(t); }, "BOUNDARY"))
      ->capture_default_str();
}

void add_input_options(CLI::App* sub, InputArgs& args) {
  sub->add_option("input", args.file, "Input mesh (OBJ, OFF, PLY, STL)");
  sub->add_option("--example", args.example, "Use a built-in example instead of a file (see `velum example --list`)");
  sub->add_option("--resolution", args.resolution, "Resolution of the built-in example (default per example)");
  sub->add_flag("--largest-component", args.largest_component, "Keep only the largest connected component");
  sub->add_option("--remesh", args.remesh,
                  "Remesh the input isotropically to this edge length, relative to the bbox diagonal (e.g. 0.01)");
  sub->add_option("--max-faces", args.max_faces,
                  "Refuse inputs with more triangles than this (after --remesh when given; 0 = no limit)")
      ->capture_default_str();
}

namespace {

// Stops before the expensive stages when the mesh has more triangles than --max-faces.
void check_size(long long triangles, const std::string& what, const InputArgs& args) {
  if (args.max_faces <= 0 || triangles <= args.max_faces) return;
  throw InvalidInputError(what + " has " + std::to_string(triangles) + " triangles, more than --max-faces " +
                          std::to_string(args.max_faces) +
                          (args.remesh > 0 ? ": use a larger --remesh length"
                                           : ": remesh it coarser with --remesh (e.g. --remesh 0.005), or raise "
                                             "--max-faces (memory grows about linearly with the faces)"));
}

long long count_triangles(const PolygonMesh& m) {
  long long n = 0;
  for (const auto& f : m.faces) n += f.size() >= 3 ? static_cast<long long>(f.size()) - 2 : 0;
  return n;
}

}  // namespace

Surface load_input(const InputArgs& args) {
  if (args.file.empty() == args.example.empty())
    throw InvalidInputError("give exactly one input: a mesh file or --example NAME");
  CleanOptions clean;
  clean.largest_component = args.largest_component;
  Surface s;
  if (!args.example.empty()) {
    const TriMesh m = make_example(args.example, args.resolution);
    if (args.remesh == 0) check_size(m.num_faces(), "example " + args.example, args);
    s = make_surface(m, "example:" + args.example, clean);
  } else {
    const PolygonMesh raw = read_mesh(args.file);
    const std::string name = fs::path(args.file).filename().string();
    if (args.remesh == 0) check_size(count_triangles(raw), name, args);
    s = make_surface(raw, name, clean);
  }
  if (args.remesh == 0) return s;
  if (!(args.remesh > 0 && args.remesh <= 1))
    throw InvalidInputError("--remesh " + std::to_string(args.remesh) + ": expected a length in (0, 1] of the diagonal");
  RemeshOptions ro;
  ro.target_edge_length = args.remesh * bbox_diagonal(s.mesh.V);
  const RemeshResult r = remesh_isotropic(s.mesh, ro);
  check_size(r.mesh.num_faces(), "the remeshed " + s.source, args);
  Surface out = make_surface(r.mesh, s.source, clean);
  char buf[200];
  std::snprintf(buf, sizeof buf, "remeshed to edge length %.4g: %d -> %d vertices, min angle %.2f -> %.2f degrees",
                ro.target_edge_length, r.vertices_before, r.vertices_after, r.min_angle_before_deg,
                r.min_angle_after_deg);
  out.report = s.report;
  out.report.warnings.push_back(buf);
  return out;
}

std::string input_stem(const InputArgs& args) {
  if (!args.example.empty()) return args.example;
  return fs::path(args.file).stem().string();
}

OutputDir::OutputDir(fs::path target, bool force) : target_(std::move(target)), force_(force) {
  if (target_.empty()) throw InvalidInputError("output folder: empty path");
  if (fs::exists(target_) && !force_)
    throw InvalidInputError("output folder " + target_.string() + " exists already (use --force to replace it)");
  if (fs::exists(target_) && !fs::is_directory(target_))
    throw InvalidInputError("output path " + target_.string() + " exists and is not a folder");
  fs::path parent = fs::absolute(target_).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw IOError("cannot create folder " + parent.string() + ": " + ec.message());
  std::random_device rd;
  const auto stamp = std::to_string(rd() % 1000000);
  tmp_ = parent / ("." + target_.filename().string() + ".tmp-" + stamp);
  set_interrupt_cleanup(tmp_.string());  // a fast exit on a signal removes it
  fs::create_directory(tmp_, ec);
  if (ec) set_interrupt_cleanup("");
  if (ec) throw IOError("cannot create folder " + tmp_.string() + ": " + ec.message());
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  set_interrupt_cleanup("");
}

void OutputDir::commit() {
  // A signal during the renames below is only recorded (interrupt.hpp).
  struct Committing {
    Committing() { set_committing(true); }
    ~Committing() { set_committing(false); }
  } committing;
  throw_if_interrupted();
  std::error_code ec;
  fs::path backup;
  if (fs::exists(target_)) {
    backup = tmp_;
    backup += ".old";
    fs::rename(target_, backup, ec);
    if (ec) throw IOError("cannot move the old " + target_.string() + " aside: " + ec.message());
  }
  fs::rename(tmp_, target_, ec);
  if (ec) {
    if (!backup.empty()) fs::rename(backup, target_);
    throw IOError("cannot move the output into " + target_.string() + ": " + ec.message());
  }
  committed_ = true;
  if (!backup.empty()) fs::remove_all(backup, ec);
}

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

nlohmann::json read_folder_json(const std::string& dir, const std::string& name) {
  const std::string src = (std::filesystem::path(dir) / name).string();
  if (!std::filesystem::exists(src)) throw InvalidInputError(src + ": cannot open (is " + dir + " a design folder?)");
  return read_json_file(src);
}

nlohmann::json read_json_file(const std::string& src) {
  std::ifstream in(src);
  if (!in) throw InvalidInputError(src + ": cannot open");
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInputError(src + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

void replace_in_folder(const std::string& dir, const std::vector<std::string>& names,
                       const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::path(dir) / ".velum.tmp";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directory(tmp, ec);
  if (ec) throw IOError("cannot create " + tmp.string() + ": " + ec.message());
  try {
    write(tmp.string());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  for (const std::string& name : names) fs::rename(tmp / name, fs::path(dir) / name);
  fs::remove_all(tmp, ec);
}

ProgressFn stderr_progress(bool quiet) {
  // Both callbacks stop the command after SIGINT/SIGTERM (throw Interrupted).
  if (quiet) return [](std::string_view, double, std::string_view) { throw_if_interrupted(); };
  auto start = Clock::now();
  return [start](std::string_view stage, double fraction, std::string_view message) {
    throw_if_interrupted();
    const double t = seconds_since(start);
    if (fraction >= 0)
      std::fprintf(stderr, "[%7.2fs] %-10.*s %3.0f%% %.*s\n", t, int(stage.size()), stage.data(), 100 * fraction,
                   int(message.size()), message.data());
    else
      std::fprintf(stderr, "[%7.2fs] %-10.*s %.*s\n", t, int(stage.size()), stage.data(), int(message.size()),
                   message.data());
  };
}

}  // namespace velum::app
