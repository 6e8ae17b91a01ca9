// `velum serve`, the interactive editor, as a user meets it: the real binary
// on a free loopback port. Its HTTP API edits, undoes, redoes and saves;
// bad requests get a 4xx with a message and change nothing; requests for
// another host or origin, paths outside the folder and oversized bodies are
// refused; the saved folder replays with `velum design --edits`. Then the page
// in a headless Chromium: a synthetic click on the surface pins an anchor and
// the summary changes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "cli/run_velum.hpp"
#ifdef VELUM_CHROMIUM
#include "report/browser.hpp"
#endif

using namespace velum_test;
namespace fs = std::filesystem;

namespace {

// `velum serve ARGS --port 0` in the background; the URL it prints on stdout.
class Server {
 public:
  Server(const std::string& args, const fs::path& scratch) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
    const std::string err = (scratch / "serve-stderr.txt").string();
    const std::string cmd = "exec " + shell_quote(VELUM_CLI) + " serve " + args + " --port 0 2>" + shell_quote(err);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::close(out[1]);
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    // The first line, within 120 s (the first design is computed before listening).
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (line.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(out[0], buf, sizeof buf);
      if (n <= 0) break;
      line.append(buf, static_cast<size_t>(n));
    }
    ::close(out[0]);
    stderr_path_ = err;
    const size_t colon = line.rfind(':');
    if (line.rfind("http://127.0.0.1:", 0) != 0 || colon == std::string::npos)
      throw std::runtime_error("velum serve printed no address: '" + line + "'; stderr: " + slurp(err));
    port = std::stoi(line.substr(colon + 1));
    url = line.substr(0, line.find('\n'));
  }
  ~Server() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  std::string stderr_text() const { return slurp(stderr_path_); }

  int port = 0;
  std::string url;

 private:
  pid_t pid_ = -1;
  std::string stderr_path_;
};

nlohmann::json body(const httplib::Result& r) { return nlohmann::json::parse(r->body); }

httplib::Result post(httplib::Client& c, const std::string& path, const nlohmann::json& j) {
  return c.Post(path.c_str(), j.dump(), "application/json");
}

std::set<int> anchors_of(const nlohmann::json& state) {
  return state["anchor_vertex"].get<std::set<int>>();
}

}  // namespace

TEST(CliServe, EditUndoRedoSaveAndRefusals) {
  const fs::path dir = temp_dir("serve_api");
  const fs::path folder = dir / "sail.velum";
  fs::remove_all(folder);
  Server server("--example sail4 --resolution 12 --delta 0.03 --symmetry none -o " + shell_quote(folder.string()), dir);
  httplib::Client c("127.0.0.1", server.port);
  c.set_read_timeout(120, 0);

  auto r = c.Get("/api/state");
  ASSERT_TRUE(r) << server.stderr_text();
  ASSERT_EQ(r->status, 200);
  const nlohmann::json first = body(r);
  ASSERT_TRUE(first["valid"].get<bool>()) << first["reason"];
  EXPECT_EQ(first["revision"], 0);
  const std::set<int> before = anchors_of(first);
  const int nv = static_cast<int>(first["vertices"].size() / 3);
  EXPECT_EQ(first["view"]["membrane"].size(), 3u * nv);

  // The page and its scripts are served; anything else is not.
  for (const char* page : {"/", "/editor.js", "/three/three.module.js", "/three/three.core.js",
                           "/three/addons/controls/OrbitControls.js"}) {
    r = c.Get(page);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << page;
    EXPECT_GT(r->body.size(), 1000u) << page;
  }
  r = c.Get("/../design.json");
  ASSERT_TRUE(r);
  EXPECT_GE(r->status, 400);

  // Bad edits: 400 with a message, and the session is as it was.
  const nlohmann::json bad[] = {
      {{"op", "pin_anchor"}, {"vertex", nv}},
      {{"op", "drop"}},
      {{"op", "set"}, {"delta", "big"}},
      {{"op", "remove_seam"}, {"vertices", {1, 2}}},
  };
  for (const auto& e : bad) {
    r = post(c, "/api/edit", e);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << e.dump();
    EXPECT_FALSE(body(r).value("error", "").empty()) << e.dump();
  }
  r = c.Post("/api/edit", "{not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r)["error"].get<std::string>().find("not JSON"), std::string::npos);
  r = c.Get("/api/state");
  EXPECT_EQ(body(r)["revision"], 0) << "no design was computed for a bad edit";
  EXPECT_TRUE(body(r)["edits"].empty());
  r = c.Post("/api/undo", "", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409) << "nothing to undo";
  EXPECT_FALSE(fs::exists(folder)) << "nothing is written before Save";

  // Refused: another host (DNS rebinding), another origin (CSRF), a body over 1 MiB.
  r = c.Get("/api/state", {{"Host", "evil.example:80"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = c.Post("/api/edit", {{"Origin", "http://evil.example"}}, nlohmann::json{{"op", "pin_anchor"}, {"vertex", 1}}.dump(),
             "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = c.Post("/api/edit", std::string(2 << 20, ' '), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(body(c.Get("/api/state"))["revision"], 0);

  // An interior vertex near the middle, not an anchor: pin it, undo, redo.
  const auto& V = first["vertices"];
  double cx = 0, cy = 0;
  for (int v = 0; v < nv; ++v) cx += V[3 * v].get<double>() / nv, cy += V[3 * v + 1].get<double>() / nv;
  int centre = 0;
  auto dist = [&](int v) { return std::hypot(V[3 * v].get<double>() - cx, V[3 * v + 1].get<double>() - cy); };
  for (int v = 1; v < nv; ++v)
    if (dist(v) < dist(centre)) centre = v;
  ASSERT_EQ(before.count(centre), 0u);
  // The preview of the pin: the membrane those anchors hold, at once; nothing changes.
  r = post(c, "/api/preview", {{"op", "pin_anchor"}, {"vertex", centre}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const nlohmann::json preview = body(r);
  EXPECT_EQ(preview["membrane"].size(), 3u * nv);
  EXPECT_EQ(preview["vertex_error_pct"].size(), static_cast<size_t>(nv));
  EXPECT_EQ(anchors_of(preview).size(), before.size() + 1);
  EXPECT_EQ(anchors_of(preview).count(centre), 1u);
  EXPECT_EQ(preview["revision"], 0);
  for (const nlohmann::json& e : {nlohmann::json{{"op", "set"}, {"delta", 0.02}},
                                  nlohmann::json{{"op", "pin_anchor"}, {"vertex", nv}},
                                  nlohmann::json{{"op", "move_anchor"}, {"from_vertex", centre}}}) {
    r = post(c, "/api/preview", e);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << e.dump();
    EXPECT_FALSE(body(r).value("error", "").empty()) << e.dump();
  }
  r = c.Get("/api/state");
  EXPECT_EQ(body(r)["revision"], 0) << "a preview designs nothing";
  EXPECT_TRUE(body(r)["edits"].empty());
  r = post(c, "/api/edit", {{"op", "pin_anchor"}, {"vertex", centre}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const nlohmann::json pinned = body(r);
  EXPECT_EQ(anchors_of(pinned).count(centre), 1u);
  EXPECT_EQ(pinned["edits"].size(), 1u);
  EXPECT_TRUE(pinned["edits"][0].contains("position"));
  r = c.Post("/api/undo", "", "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(anchors_of(body(r)), before);
  EXPECT_TRUE(body(r)["can_redo"].get<bool>());
  r = c.Post("/api/redo", "", "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(anchors_of(body(r)), anchors_of(pinned));
  EXPECT_EQ(body(c.Get("/api/edits"))["edits"].size(), 1u);

  // No file of the folder before Save; a path is refused.
  r = c.Get("/files/design.json");
  EXPECT_EQ(r->status, 404);
  r = c.Get("/files/..%2Fstdout.txt");
  EXPECT_EQ(r->status, 400);

  // Save: the whole design folder, with its edit list.
  r = c.Post("/api/save", "", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body << server.stderr_text();
  const nlohmann::json saved = body(r);
  EXPECT_TRUE(saved["valid"].get<bool>()) << saved["reason"];
  for (const char* f : {"design.json", "edits.json", "membrane.obj", "report.html", "patterns.svg", "simulation.json"})
    EXPECT_TRUE(fs::exists(folder / f)) << f;
  EXPECT_EQ(read_json(folder / "edits.json")["edits"].size(), 1u);
  r = c.Get("/files/design.json");
  EXPECT_EQ(r->status, 200);
  const nlohmann::json doc = read_json(folder / "design.json");
  std::set<int> saved_anchors;
  for (const auto& a : doc["anchors"]) saved_anchors.insert(a["vertex"].get<int>());
  if (doc["timings_s"]["attempts"] == 1) {
    EXPECT_EQ(saved_anchors, anchors_of(pinned));
  }

  // The command line replays the saved edit list to the same design.
  const fs::path replay = dir / "replay.velum";
  fs::remove_all(replay);
  const velum_test::Run rr = run_velum("design --example sail4 --resolution 12 --delta 0.03 --symmetry none -q --edits " +
                               shell_quote((folder / "edits.json").string()) + " -o " + shell_quote(replay.string()),
                           dir);
  ASSERT_EQ(rr.code, 0) << rr.err;
  EXPECT_EQ(slurp(replay / "membrane.obj"), slurp(folder / "membrane.obj"));
  EXPECT_EQ(read_json(replay / "design.json")["anchors"], doc["anchors"]);
}

TEST(CliServe, RefusesBadStarts) {
  const fs::path dir = temp_dir("serve_bad");
  // A folder that is not a design folder is not overwritten by Save.
  const fs::path other = dir / "notes";
  fs::create_directories(other);
  velum_test::Run r = run_velum("serve --example sail4 --port 0 -o " + shell_quote(other.string()), dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("not a design folder"), std::string::npos) << r.err;
  // A bad edit list names the edit.
  const fs::path edits = dir / "edits.json";
  std::ofstream(edits) << R"({"schema": 1, "edits": [{"op": "pin_anchor"}]})";
  r = run_velum("serve --example sail4 --port 0 --edits " + shell_quote(edits.string()), dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("edit 1"), std::string::npos) << r.err;
  // A design folder that does not say how it was designed (no input.command,
  // as one the Python module saves): the message says how to edit it.
  const fs::path folder = dir / "made.velum";
  fs::remove_all(folder);
  ASSERT_EQ(run_velum("design --example sail4 --resolution 8 --no-patterns --no-simulate -q -o " + shell_quote(folder.string()), dir).code, 0);
  nlohmann::json doc = read_json(folder / "design.json");
  doc["input"].erase("command");
  std::ofstream(folder / "design.json") << doc.dump();
  r = run_velum("serve " + shell_quote(folder.string()) + " --port 0", dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("velum serve --example sail4 [options] -o " + folder.string()), std::string::npos) << r.err;
  // A design folder with design options besides it: they are the folder's own.
  r = run_velum("serve " + shell_quote(folder.string()) + " --delta 0.05 --port 0", dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("only --port, --web and -q"), std::string::npos) << r.err;
  // A page folder without the scripts.
  r = run_velum("serve --example sail4 --port 0 --web " + shell_quote(dir.string()), dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("incomplete"), std::string::npos) << r.err;
}

// `velum serve DESIGN_DIR`: the folder's own design options (design.json
// input.command) give the same design again, Save writes the folder with the
// edit list, and serving it again starts from that list.
TEST(CliServe, ServesADesignFolderWithItsOwnOptions) {
  const fs::path dir = temp_dir("serve_folder");
  const fs::path folder = dir / "sail.velum";
  fs::remove_all(folder);
  const velum_test::Run made = run_velum("design --example sail4 --resolution 12 --delta 0.03 --symmetry none "
                                         "--no-simulate -q -o " + shell_quote(folder.string()), dir);
  ASSERT_EQ(made.code, 0) << made.err;
  const nlohmann::json doc = read_json(folder / "design.json");
  const std::vector<std::string> recorded = {"--example", "sail4", "--resolution", "12", "--delta", "0.03", "--symmetry", "none",
                                             "--no-simulate"};
  const auto tokens = [](const nlohmann::json& x) { return x.get<std::multiset<std::string>>(); };
  EXPECT_EQ(tokens(doc["input"]["command"]), std::multiset<std::string>(recorded.begin(), recorded.end()));
  std::set<int> designed;
  for (const auto& a : doc["anchors"]) designed.insert(a["vertex"].get<int>());
  int centre = -1;
  {
    Server server(shell_quote(folder.string()) + " -q", dir);
    httplib::Client c("127.0.0.1", server.port);
    c.set_read_timeout(120, 0);
    const nlohmann::json state = body(c.Get("/api/state"));
    EXPECT_NEAR(state["params"]["delta"].get<double>(), 0.03, 1e-12);
    EXPECT_TRUE(state["edits"].empty());
    if (doc["timings_s"]["attempts"] == 1) {
      EXPECT_EQ(anchors_of(state), designed) << "the folder's design again";
    }
    const auto& V = state["vertices"];
    const int nv = static_cast<int>(V.size() / 3);
    const std::set<int> taken = anchors_of(state);
    for (int v = nv / 2; v < nv && centre < 0; ++v)
      if (!taken.count(v)) centre = v;
    auto r = post(c, "/api/edit", {{"op", "pin_anchor"}, {"vertex", centre}});
    ASSERT_EQ(r->status, 200) << r->body;
    r = c.Post("/api/save", "", "application/json");
    ASSERT_EQ(r->status, 200) << r->body << server.stderr_text();
  }
  EXPECT_EQ(read_json(folder / "edits.json")["edits"].size(), 1u);
  EXPECT_EQ(read_json(folder / "design.json")["input"]["command"], doc["input"]["command"]) << "Save keeps the record";
  Server again(shell_quote(folder.string()) + " -q", dir);
  httplib::Client c("127.0.0.1", again.port);
  c.set_read_timeout(120, 0);
  const nlohmann::json state = body(c.Get("/api/state"));
  EXPECT_EQ(state["edits"].size(), 1u) << "editing goes on from the folder's edit list";
  EXPECT_EQ(anchors_of(state).count(centre), 1u);
}

#ifdef VELUM_CHROMIUM
// The page in a real browser: it loads without an error, draws, and a
// synthetic click on the middle of the surface pins an anchor there: the
// summary on the page counts the anchors anew and lists the edit.
TEST(CliServe, BrowserClickPinsAnAnchor) {
  using velum::test::BrowserPage;
  using velum::test::HeadlessChromium;
  const fs::path dir = temp_dir("serve_browser");
  Server server("--example sail4 --resolution 12 --delta 0.03 --symmetry none -q -o " +
                    shell_quote((dir / "sail.velum").string()),
                dir);
  try {
    HeadlessChromium browser(VELUM_CHROMIUM, std::chrono::seconds(90));
    BrowserPage page(browser, 1200, 800);
    page.load(server.url);
    auto wait_for = [&](const std::string& condition) {
      for (int i = 0; i < 600; ++i) {
        if (page.eval(condition).get<bool>()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      return false;
    };
    ASSERT_TRUE(wait_for("document.body.dataset.revision === '0'")) << "the page never showed the design";
    const std::string counts = page.eval("document.getElementById('summary-counts').textContent");
    const int anchors = page.eval("velumEditor.state.summary.anchors");
    // The interior vertex nearest the middle of the screen that the picking finds under it.
    const nlohmann::json target = page.eval(R"(
      (() => {
        const s = velumEditor.state, n = s.vertices.length / 3, taken = new Set(s.anchor_vertex);
        const r = document.querySelector('#view canvas').getBoundingClientRect();
        const cx = r.left + r.width / 2, cy = r.top + r.height / 2;
        let best = null;
        for (let i = 0; i < n; ++i) {
          if (taken.has(i)) continue;
          const p = velumEditor.screenOfVertex(i), d = Math.hypot(p.x - cx, p.y - cy);
          if (velumEditor.pickAt(p.x, p.y) === i && (!best || d < best.d)) best = { i, x: p.x, y: p.y, d };
        }
        return best;
      })())");
    ASSERT_TRUE(target.is_object()) << "no vertex can be picked on the canvas";
    // The picture is not uniform: the surface is drawn.
    const bool drawn = page.eval(R"(
      (() => {
        const c = document.querySelector('#view canvas'), g = c.getContext('webgl2') || c.getContext('webgl');
        const px = new Uint8Array(4), seen = new Set();
        for (let i = 1; i < 10; ++i) for (let j = 1; j < 10; ++j) {
          g.readPixels(Math.floor(c.width * i / 10), Math.floor(c.height * j / 10), 1, 1, g.RGBA, g.UNSIGNED_BYTE, px);
          seen.add(px.join(','));
        }
        return seen.size > 2;
      })())");
    EXPECT_TRUE(drawn) << "the 3D view looks empty";

    page.click(target["x"].get<double>(), target["y"].get<double>());
    ASSERT_TRUE(wait_for("document.body.dataset.revision === '1'")) << "the click did not give a new design";
    EXPECT_EQ(page.eval("velumEditor.previewsShown").get<int>(), 1) << "the membrane's preview came first";
    const std::string after = page.eval("document.getElementById('summary-counts').textContent");
    EXPECT_NE(after, counts);
    EXPECT_NE(page.eval("velumEditor.state.summary.anchors").get<int>(), anchors) << after;
    EXPECT_EQ(page.eval("velumEditor.state.edits[0].op"), "pin_anchor");
    EXPECT_EQ(page.eval("document.getElementById('layout-note').textContent"),
              "the layout of the design before, its anchors and patterns solved again");
    EXPECT_TRUE(page.eval("velumEditor.state.anchor_vertex.includes(" + std::to_string(target["i"].get<int>()) + ")").get<bool>());
    EXPECT_NE(page.eval("document.getElementById('edits').textContent").get<std::string>().find("pin_anchor"),
              std::string::npos);
    const auto errors = page.errors();
    EXPECT_TRUE(errors.empty()) << errors.front();
    for (const std::string& u : page.requests())
      EXPECT_TRUE(u.rfind(server.url, 0) == 0 || u.rfind("data:", 0) == 0) << "a request left the editor's server: " << u;
  } catch (const std::exception& e) {
    FAIL() << e.what() << "\n" << server.stderr_text();
  }
}
#else
// scripts/setup.sh installs chromium (scripts/debian-packages.txt): without it
// the editor's browser test cannot run, and that is a failure, not a skip.
TEST(CliServe, ChromiumWasFoundAtConfigureTime) {
  FAIL() << "CMake did not find chromium: the editor's browser test did not run (scripts/setup.sh installs it)";
}
#endif
