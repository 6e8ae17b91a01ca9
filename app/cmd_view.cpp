// velum view DESIGN_DIR [--no-open]: prints the path of the design's
// report.html and opens it in the desktop's browser when a display exists.
#include <fcntl.h>
#include <spawn.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "velum/core/errors.hpp"

extern char** environ;

namespace velum::app {

namespace {

struct ViewArgs {
  std::string dir;
  bool no_open = false;
};

bool has_display() {
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* s = std::getenv(v);
    if (s && *s) return true;
  }
  return false;
}

/// Starts `xdg-open path` in the background, its output to /dev/null.
/// Returns false when it cannot be started (not installed).
bool open_in_browser(const std::string& path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  char arg0[] = "xdg-open";
  std::string arg1 = path;
  char* argv[] = {arg0, arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "xdg-open", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0;  // not waited for: some xdg-open setups stay until the browser closes
}

}  // namespace

void register_view(CLI::App& app, Registry& registry) {
  auto a = std::make_shared<ViewArgs>();
  auto* sub = app.add_subcommand("view", "Print the path of a design folder's report.html and open it in a browser");
  sub->add_option("DESIGN_DIR", a->dir, "Folder written by velum design (or its report.html)")->required();
  sub->add_flag("--no-open", a->no_open, "Only print the path");
  registry.add(sub, [a]() {
    namespace fs = std::filesystem;
    fs::path p(a->dir);
    std::error_code ec;
    if (!fs::exists(p, ec)) throw InvalidInputError(a->dir + ": no such folder");
    if (fs::is_directory(p, ec)) p /= "report.html";
    if (!fs::is_regular_file(p, ec))
      throw InvalidInputError(a->dir + ": no report.html in it (written by `velum design`)");
    const fs::path abs = fs::weakly_canonical(fs::absolute(p, ec), ec);
    std::cout << (abs.empty() ? p : abs).string() << "\n" << std::flush;
    if (!a->no_open && has_display() && !open_in_browser((abs.empty() ? p : abs).string()))
      std::cerr << "velum view: could not open a browser (xdg-open); open the file above by hand\n";
    return int(kOk);
  });
}

}  // namespace velum::app
