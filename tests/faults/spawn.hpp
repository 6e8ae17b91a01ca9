#pragma once
// Starts the real `velum` binary in the background (to send it signals) and
// small helpers over output folders, for the fault tests.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_velum.hpp"

extern char** environ;

namespace velum_test {

/// A velum process started with spawn(): stdout and stderr go to files.
struct Child {
  pid_t pid = -1;
  std::filesystem::path out, err;

  /// Waits for the end; the exit code, or 128 + signal when killed by one.
  int wait() {
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return -1;
    pid = -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
  }
  /// True while the process runs (not yet reaped).
  bool running() const {
    if (pid <= 0) return false;
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return false;
    return info.si_pid == 0;  // nothing to report yet
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
  }
};

/// Starts `velum ARGS...` (no shell) with stdout/stderr in scratch/NAME.out/.err.
inline Child spawn(const std::vector<std::string>& args, const std::filesystem::path& scratch,
                   const std::string& name) {
  Child c;
  c.out = scratch / (name + ".out");
  c.err = scratch / (name + ".err");
  std::vector<std::string> argv = {VELUM_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawn(&c.pid, VELUM_CLI, &fa, nullptr, cargv.data(), environ) != 0) c.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

/// Polls `done` every 20 ms for up to `seconds`; true when it held.
template <class F>
bool wait_for(F done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

/// Names in a folder (files and folders, hidden ones too).
inline std::vector<std::string> listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  return names;
}

/// Names in dir that are the temporary folder of an output folder `target`.
inline std::vector<std::string> leftovers(const std::filesystem::path& dir, const std::string& target) {
  std::vector<std::string> found;
  for (const auto& n : listing(dir))
    if (n.rfind("." + target + ".tmp-", 0) == 0) found.push_back(n);
  return found;
}

}  // namespace velum_test
