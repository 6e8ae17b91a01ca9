#pragma once
// Shared pieces of the `velum` command line: exit codes, the command registry,
// input options, atomic output folders, JSON output and progress on stderr.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/mesh/symmetry.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/report/design_files.hpp"  // write_json

namespace velum::app {

/// Exit codes (README): 0 ok, 1 internal error, 2 usage, 3 bad input, 4 no valid design.
enum ExitCode : int { kOk = 0, kInternal = 1, kUsage = 2, kBadInput = 3, kNoDesign = 4 };

using Runner = std::function<int()>;

/// Each command adds its subcommand and the function that runs it.
struct Registry {
  std::vector<std::pair<CLI::App*, Runner>> commands;
  void add(CLI::App* sub, Runner run) { commands.emplace_back(sub, std::move(run)); }
};

// One function per command, each in its own cmd_*.cpp (add yours here and in main.cpp).
void register_example(CLI::App& app, Registry& registry);
void register_info(CLI::App& app, Registry& registry);
void register_compare(CLI::App& app, Registry& registry);
void register_layout(CLI::App& app, Registry& registry);
void register_design(CLI::App& app, Registry& registry);
void register_stage_commands(CLI::App& app, Registry& registry);
void register_patterns(CLI::App& app, Registry& registry);
void register_field(CLI::App& app, Registry& registry);
void register_view(CLI::App& app, Registry& registry);
void register_simulate(CLI::App& app, Registry& registry);
void register_serve(CLI::App& app, Registry& registry);

/// Input of a command: a mesh file or a built-in example.
struct InputArgs {
  std::string file;
  std::string example;
  int resolution = 0;
  bool largest_component = false;
  double remesh = 0;  ///< > 0: remesh to this edge length relative to the bbox diagonal
  int max_faces = 500000;  ///< refuse larger inputs (triangles; after remeshing when remesh > 0); 0 = no limit
};
/// Adds FILE, --example, --resolution, --largest-component, --remesh and --max-faces to a subcommand.
void add_input_options(CLI::App* sub, InputArgs& args);
/// Adds --symmetry auto|none|x|y|xy|PLANE[/PLANE] (PLANE = nx,ny,nz,d in input units),
/// checked while parsing (a bad value is a usage error, exit 2).
void add_symmetry_option(CLI::App* sub, std::string& value);
/// Adds --ground none|auto|z=VALUE, checked while parsing (exit 2 for a bad value).
void add_ground_option(CLI::App* sub, std::string& value);
/// Sets params.ground (and ground_height) from a --ground value; throws
/// InvalidInputError naming the value when it does not parse.
void parse_ground(const std::string& value, DesignParams& params);
/// Adds --boundary auto|none|LOOP=free|cable|fixed[,...], checked while parsing (exit 2 for a bad value).
void add_boundary_option(CLI::App* sub, std::string& value);
/// Parses a --boundary value; throws InvalidInputError naming what is wrong.
BoundarySpec parse_boundary(const std::string& value);
/// Adds --creases DEG|none, checked while parsing.
void add_creases_option(CLI::App* sub, std::string& value);
/// DesignParams::crease_angle_deg of a --creases value (none 0); throws InvalidInputError.
double parse_creases(const std::string& value);
/// Adds --masts auto|none|N, checked while parsing.
void add_masts_option(CLI::App* sub, std::string& value);
/// DesignParams::max_masts of a --masts value (auto -1, none 0, N); throws InvalidInputError.
int parse_masts(const std::string& value);
/// Parses a --symmetry value into options; throws InvalidInputError naming what is wrong.
/// Loads and cleans the input; throws InvalidInputError / IOError.
Surface load_input(const InputArgs& args);
/// The base name of the input ("canopy" for --example canopy, "roof" for roof.ply).
std::string input_stem(const InputArgs& args);

/// An output folder that appears whole or not at all: files are written into
/// a hidden sibling folder, renamed into place by commit(). An existing folder
/// is replaced only when `force` is set (and then only at commit).
class OutputDir {
public:
  OutputDir(std::filesystem::path target, bool force);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  /// Path of a file inside the (temporary) folder.
  std::string file(const std::string& name) const { return (tmp_ / name).string(); }
  /// The (temporary) folder itself.
  std::string path() const { return tmp_.string(); }
  void commit();
  const std::filesystem::path& target() const { return target_; }

private:
  std::filesystem::path target_, tmp_;
  bool force_ = false, committed_ = false;
};

/// Prints a JSON document on stdout.
void print_json(const nlohmann::json& j);
/// Reads dir/name of a design folder; InvalidInputError naming the file when
/// it is missing or not JSON.
/// The JSON document in the file src; throws InvalidInputError naming it.
nlohmann::json read_json_file(const std::string& src);
nlohmann::json read_folder_json(const std::string& dir, const std::string& name);
/// Writes files into dir all at once or not at all: write(tmp) fills a
/// temporary folder inside dir, then the given names are moved into dir (a
/// failure leaves the old ones).
void replace_in_folder(const std::string& dir, const std::vector<std::string>& names,
                       const std::function<void(const std::string&)>& write);
/// Progress printer on stderr (silent when quiet).
ProgressFn stderr_progress(bool quiet);

}  // namespace velum::app
