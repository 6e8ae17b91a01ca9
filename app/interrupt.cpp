#include "interrupt.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace velum::app {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_committing{false};
std::atomic<bool> g_cleanup_set{false};
char g_cleanup[4096];  // written only while g_cleanup_set is false

static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free);

void say(const char* s) {
  ssize_t ignored = ::write(STDERR_FILENO, s, std::strlen(s));
  (void)ignored;
}

// Removes `name` (relative to parent_fd) and everything below it, with
// async-signal-safe system calls only (openat, getdents64, unlinkat, close).
void remove_tree_at(int parent_fd, const char* name, int depth) {
  if (::unlinkat(parent_fd, name, 0) == 0 || errno == ENOENT) return;
  if (depth > 16) return;
  const int fd = ::openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[4096];
  for (int pass = 0; pass < 4; ++pass) {  // re-list: entries may be removed under the cursor
    bool any = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const ssize_t n = ::getdents64(fd, buf, sizeof buf);
      if (n <= 0) break;
      for (ssize_t off = 0; off < n;) {
        auto* d = reinterpret_cast<struct dirent64*>(buf + off);
        off += d->d_reclen;
        if (std::strcmp(d->d_name, ".") == 0 || std::strcmp(d->d_name, "..") == 0) continue;
        any = true;
        remove_tree_at(fd, d->d_name, depth + 1);
      }
    }
    if (!any) break;
  }
  ::close(fd);
  ::unlinkat(parent_fd, name, AT_REMOVEDIR);
}

void on_signal(int sig) {
  const int saved_errno = errno;
  if (g_committing.load()) {  // the commit is two renames: let it finish
    g_signal.store(sig);
    errno = saved_errno;
    return;
  }
  const bool first = g_signal.exchange(sig) == 0;
  if (first && g_cleanup_set.load()) {  // the command stops at its next progress report
    errno = saved_errno;
    return;
  }
  if (g_cleanup_set.load()) remove_tree_at(AT_FDCWD, g_cleanup, 0);
  say(sig == SIGINT ? "velum: interrupted (SIGINT)\n" : "velum: interrupted (SIGTERM)\n");
  ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

int interrupt_signal() { return g_signal.load(); }

void throw_if_interrupted() {
  if (const int s = g_signal.load()) throw Interrupted{s};
}

void set_interrupt_cleanup(const std::string& folder) {
  g_cleanup_set.store(false);
  if (folder.empty() || folder.size() >= sizeof g_cleanup) return;
  std::memcpy(g_cleanup, folder.c_str(), folder.size() + 1);
  g_cleanup_set.store(true);
}

void set_committing(bool committing) { g_committing.store(committing); }

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "signal";
  }
}

}  // namespace velum::app
