#pragma once
// A headless Chromium driven through the DevTools protocol over
// --remote-debugging-pipe (JSON messages ending in '\0' on fds 3 and 4): no
// port, no WebSocket, nothing but the Debian chromium package. Every wait
// is bounded by one deadline per launch; when it passes the call throws and
// the browser's process group is killed, so a hang fails the test instead of
// hanging ctest.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace velum::test {

class HeadlessChromium {
 public:
  using Clock = std::chrono::steady_clock;

  /// Launches `binary` (the flags the shared machines need: root, no GPU, no
  /// network services, a fresh profile); all waits of this browser together
  /// must end within `budget`. Throws std::runtime_error when it cannot start.
  HeadlessChromium(const std::string& binary, std::chrono::seconds budget)
      : deadline_(Clock::now() + budget) {
    ::signal(SIGPIPE, SIG_IGN);  // a dead browser gives EPIPE, not a killed test
    char tmpl[] = "/tmp/velum_chromium_XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
    const std::string log = (dir_ / "chromium.log").string();
    int to_child[2], from_child[2];
    if (::pipe2(to_child, O_CLOEXEC) != 0 || ::pipe2(from_child, O_CLOEXEC) != 0)
      throw std::runtime_error("pipe failed");
    std::vector<std::string> args = {binary,
                                     "--headless",
                                     "--no-sandbox",
                                     "--disable-gpu",
                                     "--disable-quic",
                                     "--no-first-run",
                                     "--disable-background-networking",
                                     "--disable-component-update",
                                     "--disable-sync",
                                     "--disable-extensions",
                                     "--disable-default-apps",
                                     "--mute-audio",
                                     // Nothing resolves but the loopback address (velum serve): even a
                                     // request the checks miss cannot leave the machine.
                                     "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
                                     "--user-data-dir=" + (dir_ / "profile").string(),
                                     "--remote-debugging-pipe",
                                     "about:blank"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setpgid(0, 0);
      // Move the ends out of the way first, then onto 3 (read) and 4 (write);
      // dup2 clears close-on-exec on the new descriptors.
      const int r = ::fcntl(to_child[0], F_DUPFD, 10), w = ::fcntl(from_child[1], F_DUPFD, 10);
      if (r < 0 || w < 0 || ::dup2(r, 3) < 0 || ::dup2(w, 4) < 0) ::_exit(126);
      const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int in = ::open("/dev/null", O_RDONLY);
      if (out >= 0) ::dup2(out, 1), ::dup2(out, 2);
      if (in >= 0) ::dup2(in, 0);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);  // also from here, so the group exists before any kill
    ::close(to_child[0]);
    ::close(from_child[1]);
    write_fd_ = to_child[1];
    read_fd_ = from_child[0];
  }

  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  ~HeadlessChromium() {
    if (pid_ > 0) {
      if (!dead_) {
        try {
          send("Browser.close", nlohmann::json::object(), "");
        } catch (...) {
        }
        // Wait up to 3 s for a clean exit without reaping, so the group id
        // stays ours; then whatever is left of the group goes.
        const auto until = Clock::now() + std::chrono::seconds(3);
        siginfo_t info{};
        while (Clock::now() < until) {
          info.si_pid = 0;
          if (::waitid(P_PID, pid_, &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid == pid_) break;
          ::usleep(20000);
        }
      }
      ::kill(-pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (write_fd_ >= 0) ::close(write_fd_);
    if (read_fd_ >= 0) ::close(read_fd_);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  /// Sends a command and waits for its answer; throws on an error answer or
  /// when the deadline passes. session "" is the browser itself.
  nlohmann::json call(const std::string& method, const nlohmann::json& params, const std::string& session) {
    const int id = send(method, params, session);
    const nlohmann::json m = wait_for([id](const nlohmann::json& j) { return j.value("id", -1) == id; });
    if (m.contains("error")) throw std::runtime_error(method + ": " + m["error"].dump());
    return m.value("result", nlohmann::json::object());
  }

  /// Waits for an event matching pred among events[from...] and the ones to
  /// come; returns its index in events.
  size_t wait_event(const std::function<bool(const nlohmann::json&)>& pred, size_t from = 0) {
    for (size_t i = from; i < events.size(); ++i)
      if (pred(events[i])) return i;
    wait_for([&](const nlohmann::json& j) { return j.contains("method") && pred(j); });
    return events.size() - 1;
  }

  /// Every event received so far (method, params, sessionId).
  std::vector<nlohmann::json> events;

  /// The browser's own stdout/stderr, for failure messages.
  std::string log() const {
    std::FILE* f = std::fopen((dir_ / "chromium.log").c_str(), "rb");
    if (!f) return {};
    std::string s;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
    std::fclose(f);
    return s.size() > 4000 ? s.substr(s.size() - 4000) : s;
  }

  double seconds_left() const { return std::chrono::duration<double>(deadline_ - Clock::now()).count(); }

 private:
  int send(const std::string& method, const nlohmann::json& params, const std::string& session) {
    nlohmann::json m = {{"id", ++next_id_}, {"method", method}, {"params", params}};
    if (!session.empty()) m["sessionId"] = session;
    const std::string text = m.dump() + '\0';
    for (size_t done = 0; done < text.size();) {
      pollfd p{write_fd_, POLLOUT, 0};
      if (::poll(&p, 1, remaining_ms()) <= 0) fail("timed out sending " + method);
      const ssize_t n = ::write(write_fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("the browser closed its pipe (sending " + method + ")");
      done += static_cast<size_t>(n);
    }
    return next_id_;
  }

  nlohmann::json wait_for(const std::function<bool(const nlohmann::json&)>& pred) {
    for (;;) {
      for (size_t end; (end = buffer_.find('\0')) != std::string::npos;) {
        nlohmann::json j = nlohmann::json::parse(buffer_.substr(0, end), nullptr, false);
        buffer_.erase(0, end + 1);
        if (j.is_discarded()) continue;
        if (j.contains("method")) events.push_back(j);
        if (pred(j)) return j;
      }
      pollfd p{read_fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, remaining_ms());
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) fail("timed out waiting for the browser");
      char buf[1 << 16];
      const ssize_t n = ::read(read_fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("the browser closed its pipe");
      buffer_.append(buf, static_cast<size_t>(n));
    }
  }

  int remaining_ms() const {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
    return ms > 0 ? static_cast<int>(ms) : 0;
  }

  [[noreturn]] void fail(const std::string& what) {
    ::kill(-pid_, SIGKILL);
    dead_ = true;
    throw std::runtime_error("headless chromium: " + what + "\n--- chromium log (tail) ---\n" + log());
  }

  Clock::time_point deadline_;
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  int write_fd_ = -1, read_fd_ = -1, next_id_ = 0;
  bool dead_ = false;
  std::string buffer_;
};

/// One page (tab) of a HeadlessChromium with the Runtime, Log, Network and
/// Page domains on before it navigates, so nothing of the load is missed.
class BrowserPage {
 public:
  BrowserPage(HeadlessChromium& b, int width, int height) : b_(b) {
    const std::string target = b_.call("Target.createTarget", {{"url", "about:blank"}}, "")["targetId"];
    session_ = b_.call("Target.attachToTarget", {{"targetId", target}, {"flatten", true}}, "")["sessionId"];
    for (const char* domain : {"Runtime.enable", "Log.enable", "Network.enable", "Page.enable"})
      b_.call(domain, nlohmann::json::object(), session_);
    b_.call("Emulation.setDeviceMetricsOverride",
            {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}}, session_);
    // No scrollbars: the layout width does not depend on the page's length.
    b_.call("Emulation.setScrollbarsHidden", {{"hidden", true}}, session_);
  }

  /// Navigates to url and waits for the load event of that document.
  void load(const std::string& url) {
    const size_t before = b_.events.size();
    call("Page.navigate", {{"url", url}});
    const size_t nav = b_.wait_event(
        [&](const nlohmann::json& e) {
          return e["method"] == "Page.frameNavigated" && e.value("sessionId", "") == session_ &&
                 !e["params"]["frame"].contains("parentId") && e["params"]["frame"].value("url", "") == url;
        },
        before);
    b_.wait_event(
        [&](const nlohmann::json& e) { return e["method"] == "Page.loadEventFired" && e.value("sessionId", "") == session_; },
        nav + 1);
  }

  nlohmann::json call(const std::string& method, const nlohmann::json& params = nlohmann::json::object()) {
    return b_.call(method, params, session_);
  }

  /// The value of a JavaScript expression (promises awaited); throws on an exception.
  nlohmann::json eval(const std::string& expression) {
    const nlohmann::json r =
        call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (r.contains("exceptionDetails")) throw std::runtime_error("eval: " + r["exceptionDetails"].dump());
    return r["result"].value("value", nlohmann::json());
  }

  /// A left click at (x, y) in viewport CSS pixels, as a user's mouse gives it.
  void click(double x, double y, int count = 1) {
    for (int c = 1; c <= count; ++c) {
      call("Input.dispatchMouseEvent", {{"type", "mousePressed"}, {"x", x}, {"y", y}, {"button", "left"},
                                        {"buttons", 1}, {"clickCount", c}});
      call("Input.dispatchMouseEvent", {{"type", "mouseReleased"}, {"x", x}, {"y", y}, {"button", "left"},
                                        {"buttons", 0}, {"clickCount", c}});
    }
  }

  /// A left-button drag from (x0, y0) to (x1, y1) in `steps` moves.
  void drag(double x0, double y0, double x1, double y1, int steps) {
    call("Input.dispatchMouseEvent",
         {{"type", "mousePressed"}, {"x", x0}, {"y", y0}, {"button", "left"}, {"buttons", 1}, {"clickCount", 1}});
    for (int i = 1; i <= steps; ++i) {
      const double t = double(i) / steps;
      call("Input.dispatchMouseEvent", {{"type", "mouseMoved"}, {"x", x0 + t * (x1 - x0)}, {"y", y0 + t * (y1 - y0)},
                                        {"button", "left"}, {"buttons", 1}});
    }
    call("Input.dispatchMouseEvent",
         {{"type", "mouseReleased"}, {"x", x1}, {"y", y1}, {"button", "left"}, {"buttons", 0}, {"clickCount", 1}});
  }

  /// PNG bytes (base64) of the page region (x, y, w, h) in document CSS
  /// pixels, which must lie in the viewport (capturing beyond it resizes the
  /// view, and the page redraws at the new size).
  std::string screenshot_base64(double x, double y, double w, double h) {
    return call("Page.captureScreenshot", {{"format", "png"},
                                           {"captureBeyondViewport", false},
                                           {"clip", {{"x", x}, {"y", y}, {"width", w}, {"height", h}, {"scale", 1}}}})
        ["data"];
  }

  /// This page's events, by method name.
  std::vector<nlohmann::json> events(const std::string& method) const {
    std::vector<nlohmann::json> out;
    for (const auto& e : b_.events)
      if (e.value("sessionId", "") == session_ && e["method"] == method) out.push_back(e);
    return out;
  }

  /// What the page reported as an error: uncaught exceptions, console.error
  /// and console.assert, and error entries of the browser log (failed loads,
  /// blocked resources, security violations), one line each.
  std::vector<std::string> errors() const {
    std::vector<std::string> out;
    for (const auto& e : events("Runtime.exceptionThrown")) out.push_back("exception: " + e["params"].dump());
    for (const auto& e : events("Runtime.consoleAPICalled")) {
      const std::string type = e["params"].value("type", "");
      if (type == "error" || type == "assert") out.push_back("console." + type + ": " + e["params"]["args"].dump());
    }
    for (const auto& e : events("Log.entryAdded"))
      if (e["params"]["entry"].value("level", "") == "error") out.push_back("log: " + e["params"]["entry"].dump());
    return out;
  }

  /// URLs of every request the page made (documents, images, scripts,
  /// fetches, WebSockets, EventSources), in order.
  std::vector<std::string> requests() const {
    std::vector<std::string> out;
    for (const auto& e : events("Network.requestWillBeSent")) out.push_back(e["params"]["request"]["url"]);
    for (const auto& e : events("Network.webSocketCreated")) out.push_back(e["params"]["url"]);
    return out;
  }

 private:
  HeadlessChromium& b_;
  std::string session_;
};

}  // namespace velum::test
