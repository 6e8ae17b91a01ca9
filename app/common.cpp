#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include "cli.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/remesh.hpp"

namespace fs = std::filesystem;

namespace velum::app {

void add_input_options(CLI::App* sub, InputArgs& args) {
  sub->add_option("input", args.file, "Input mesh (OBJ, OFF, PLY, STL)");
  sub->add_option("--example", args.example, "Use a built-in example instead of a file (see `velum example --list`)");
  sub->add_option("--resolution", args.resolution, "Resolution of the built-in example (default per example)");
  sub->add_flag("--largest-component", args.largest_component, "Keep only the largest connected component");
  sub->add_option("--remesh", args.remesh,
                  "Remesh the input isotropically to this edge length, relative to the bbox diagonal (e.g. 0.01)");
}

Surface load_input(const InputArgs& args) {
  if (args.file.empty() == args.example.empty())
    throw InvalidInputError("give exactly one input: a mesh file or --example NAME");
  CleanOptions clean;
  clean.largest_component = args.largest_component;
  Surface s = !args.example.empty()
                  ? make_surface(make_example(args.example, args.resolution), "example:" + args.example, clean)
                  : load_surface(args.file, clean);
  if (args.remesh == 0) return s;
  if (!(args.remesh > 0 && args.remesh <= 1))
    throw InvalidInputError("--remesh " + std::to_string(args.remesh) + ": expected a length in (0, 1] of the diagonal");
  RemeshOptions ro;
  ro.target_edge_length = args.remesh * bbox_diagonal(s.mesh.V);
  const RemeshResult r = remesh_isotropic(s.mesh, ro);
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
  fs::create_directory(tmp_, ec);
  if (ec) throw IOError("cannot create folder " + tmp_.string() + ": " + ec.message());
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void OutputDir::commit() {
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

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  out.flush();
  if (!out) throw IOError("cannot write " + path);
}

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

ProgressFn stderr_progress(bool quiet) {
  if (quiet) return {};
  auto start = std::chrono::steady_clock::now();
  return [start](std::string_view stage, double fraction, std::string_view message) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (fraction >= 0)
      std::fprintf(stderr, "[%7.2fs] %-10.*s %3.0f%% %.*s\n", t, int(stage.size()), stage.data(), 100 * fraction,
                   int(message.size()), message.data());
    else
      std::fprintf(stderr, "[%7.2fs] %-10.*s %.*s\n", t, int(stage.size()), stage.data(), int(message.size()),
                   message.data());
  };
}

}  // namespace velum::app
