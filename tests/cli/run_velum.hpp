#pragma once
// Runs the real `velum` binary for the command-line tests.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace velum_test {

struct Run {
  int code = -1;
  std::string out, err;
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A JSON file (e.g. design.json) parsed.
inline nlohmann::json read_json(const std::filesystem::path& p) { return nlohmann::json::parse(slurp(p)); }

/// A fresh folder for one test program, removed by nobody (under /tmp).
inline std::filesystem::path temp_dir(const std::string& name) {
  namespace fs = std::filesystem;
  fs::path d = fs::temp_directory_path() / ("velum_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Runs `velum ARGS` in a shell, capturing stdout, stderr and the exit code
/// (-1 when it died from a signal).
inline Run run_velum(const std::string& args, const std::filesystem::path& scratch) {
  const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = shell_quote(VELUM_CLI) + " " + args + " >" + shell_quote(out.string()) + " 2>" +
                          shell_quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace velum_test

namespace velum_test {
/// Same as run_velum (the older name, used by tests that do not also use namespace velum).
inline Run velum(const std::string& args, const std::filesystem::path& scratch) { return run_velum(args, scratch); }
}  // namespace velum_test
