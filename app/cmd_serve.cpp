// velum serve INPUT|--example NAME [design options] [-o DIR] [--port N]: the
// interactive editor (issue 23). A local web server on 127.0.0.1 only, over
// one editing session (run/edit_session.hpp): the page (web/, three.js from
// the npm registry, copied into the build folder) shows the design and sends
// edits; every edit is designed again here, by the same code as
// `velum design --edits`, and "Save" writes the folder as `velum design` would.
//
// HTTP API (JSON bodies and answers; errors are 4xx with {"error": message}):
//   GET  /api/state            the session (EditSession state)
//   GET  /api/edits            the edit list (edits.json)
//   POST /api/edit   {edit}    apply one edit, design again
//   POST /api/undo, /api/redo  take back / apply again the last edit
//   POST /api/save             the whole design into DIR, atomically
//   GET  /files/NAME           a file of the saved folder DIR (no paths)
#include <httplib.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "cli.hpp"
#include "design_args.hpp"
#include "interrupt.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/text.hpp"
#include "velum/mesh/io.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/run/edit_session.hpp"

namespace velum::app {

namespace {

namespace fs = std::filesystem;

struct ServeArgs {
  DesignArgs design;
  std::string output;
  int port = 8765;
  std::string web = VELUM_WEB_DIR;
  bool quiet = false;
};

// The page's files: URL path -> (file under the web folder, content type).
struct Asset {
  const char* url;
  const char* file;
  const char* type;
};
constexpr Asset kAssets[] = {
    {"/", "index.html", "text/html; charset=utf-8"},
    {"/editor.js", "editor.js", "text/javascript"},
    {"/three/three.module.js", "three/three.module.js", "text/javascript"},
    {"/three/three.core.js", "three/three.core.js", "text/javascript"},
    {"/three/addons/controls/OrbitControls.js", "three/addons/controls/OrbitControls.js", "text/javascript"},
};

void send_json(httplib::Response& res, const nlohmann::json& j, int status = 200) {
  res.status = status;
  res.set_content(j.dump(), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, {{"error", message}}, status);
}

// The request's body as JSON, or nothing after a 400 that says what it should be.
std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res, const std::string& expected) {
  try {
    return nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::exception&) {
    send_error(res, 400, "the body is not JSON (" + expected + ")");
    return std::nullopt;
  }
}

// A plain file name of the design folder: letters, digits, '.', '-', '_', not starting with '.'.
bool plain_file_name(const std::string& name) {
  if (name.empty() || name.size() > 100 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
  });
}

const char* content_type(const std::string& name) {
  const auto ends = [&](const char* ext) {
    const std::string e = ext;
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".pdf")) return "application/pdf";
  return "text/plain; charset=utf-8";
}

std::string one_line(const EditSession& s) {
  const DesignResult& r = s.current.result;
  return std::to_string(r.summary.patches) + " patches, " + std::to_string(r.summary.anchors) + " anchors, Max E " +
         format_double("%.2f", r.summary.max_error_pct) + "%, " + (r.valid ? "valid" : "invalid: " + r.reason) + " (" +
         format_double("%.2f", s.solve_s) + " s)";
}

// `velum serve DESIGN_DIR`: the command line design.json recorded (its
// input.command), the folder as -o and the serve options given now, run as
// `velum serve` runs it. A folder without the record (a design saved by the
// Python module, or by an older velum) gets the command to type instead.
int serve_design_folder(const CLI::App& sub, const ServeArgs& a) {
  const std::string dir = a.design.input.file;
  const std::vector<std::string> given = design_command(sub);
  if (given.size() > 1)  // the folder itself is the first
    throw InvalidInputError("velum serve " + dir + ": with a design folder, the design options are the folder's own "
                            "(design.json); only --port, --web and -q may be given");
  const nlohmann::json doc = read_folder_json(dir, "design.json");
  const nlohmann::json& input = doc.contains("input") ? doc["input"] : nlohmann::json::object();
  if (!input.contains("command") || !input["command"].is_array()) {
    const std::string was = input.value("path", "");
    const std::string how = was.rfind("example:", 0) == 0 ? "--example " + was.substr(8) : was.empty() ? "INPUT" : was;
    throw InvalidInputError(dir + " does not say how it was designed (design.json has no input.command: it was not made "
                            "by velum design): give the input surface and the options of velum design, and -o the "
                            "folder, e.g. velum serve " + how + " [options] -o " + dir);
  }
  std::vector<std::string> args = {"velum", "serve"};
  for (const auto& x : input["command"]) {
    if (!x.is_string()) throw InvalidInputError(dir + "/design.json: input.command is a list of strings");
    if (fs::is_directory(x.get<std::string>()))  // never a folder again: no loop
      throw InvalidInputError(dir + "/design.json: its recorded input " + x.get<std::string>() + " is a folder");
    args.push_back(x.get<std::string>());
  }
  args.insert(args.end(), {"-o", dir, "--port", std::to_string(a.port), "--web", a.web});
  if (a.quiet) args.push_back("-q");
  CLI::App again{"velum"};
  Registry registry;
  register_serve(again, registry);
  std::vector<const char*> argv;
  for (const std::string& s : args) argv.push_back(s.c_str());
  try {
    again.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    throw InvalidInputError(dir + "/design.json: its recorded command does not parse (" + std::string(e.what()) + ")");
  }
  return registry.commands.front().second();
}

}  // namespace

void register_serve(CLI::App& app, Registry& registry) {
  auto a = std::make_shared<ServeArgs>();
  auto* sub = app.add_subcommand(
      "serve", "Edit a design in the browser: pin, move and remove anchors, add seams, change delta; then save");
  add_design_options(sub, a->design);
  sub->add_option("-o,--output", a->output,
                  "Design folder the editor saves into (default INPUTNAME.velum); its edits.json, when there is "
                  "one, is where editing starts");
  sub->add_option("--port", a->port, "Port on 127.0.0.1 (0 = any free port)")->check(CLI::Range(0, 65535))->capture_default_str();
  sub->add_option("--web", a->web, "Folder of the editor page (index.html, editor.js, three/)")->capture_default_str();
  sub->add_flag("-q,--quiet", a->quiet, "No progress on stderr");

  registry.add(sub, [a, sub]() {
    DesignArgs& da = a->design;
    if (!da.input.file.empty() && fs::is_directory(da.input.file)) return serve_design_folder(*sub, *a);
    const DesignParams params = design_params(da);
    const std::string out_dir = a->output.empty() ? input_stem(da.input) + ".velum" : a->output;
    if (fs::exists(out_dir) && (!fs::is_directory(out_dir) || !fs::exists(fs::path(out_dir) / "design.json")))
      throw InvalidInputError("output folder " + out_dir + " exists and is not a design folder (no design.json)");
    // Where editing starts: --edits FILE, else the folder's edits.json.
    std::string edits_file = da.edits;
    if (edits_file.empty() && fs::exists(fs::path(out_dir) / "edits.json")) edits_file = (fs::path(out_dir) / "edits.json").string();
    nlohmann::json edits;
    if (!edits_file.empty()) {
      edits = read_json_file(edits_file);
      DesignParams check = params;
      apply_edits(edits, check, edits_file);
    }
    CheckedDesignOptions base = checked_design_options(da, params, nullptr);
    base.input.command = design_command(*sub);  // Save records it, for velum serve DESIGN_DIR
    for (const Asset& asset : kAssets)
      if (!fs::exists(fs::path(a->web) / asset.file))
        throw InvalidInputError("the editor page is incomplete: " + (fs::path(a->web) / asset.file).string() +
                                " is missing (scripts/build.sh fetches three.js with npm; --web names another folder)");

    const Surface surface = load_input(da.input);
    base.input.warnings = surface.report.warnings;
    const bool quiet = a->quiet;
    const ProgressFn progress = stderr_progress(quiet);
    if (!quiet && !edits.is_null())
      std::cerr << "velum serve: starting from the " << edits["edits"].size() << " edits of " << edits_file << "\n";
    EditSession session = open_edit_session(surface.mesh, base, edits, progress);
    if (!quiet) std::cerr << "velum serve: " << one_line(session) << "\n";
    std::mutex lock;  // one design at a time; the state is read under it too

    httplib::Server server;
    server.set_payload_max_length(1 << 20);
    server.new_task_queue = [] { return new httplib::ThreadPool(4); };
    int port = 0;
    // Loopback only, and only pages of this origin: another site open in the
    // browser cannot post edits (its Origin differs) nor read answers through
    // a rebinding name (the Host must be the loopback address).
    server.set_pre_routing_handler([&port](const httplib::Request& req, httplib::Response& res) {
      const std::string self = "127.0.0.1:" + std::to_string(port), self_name = "localhost:" + std::to_string(port);
      const std::string host = req.get_header_value("Host");
      if (host != self && host != self_name) {
        send_error(res, 403, "requests must be addressed to " + self);
        return httplib::Server::HandlerResponse::Handled;
      }
      if (req.has_header("Origin")) {
        const std::string origin = req.get_header_value("Origin");
        if (origin != "http://" + self && origin != "http://" + self_name) {
          send_error(res, 403, "cross-origin request refused: " + origin);
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    for (const Asset& asset : kAssets) {
      const std::string body = read_file((fs::path(a->web) / asset.file).string(), "velum serve"), type = asset.type;
      server.Get(asset.url, [body, type](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        res.set_content(body, type.c_str());
      });
    }
    server.Get("/api/state", [&](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> g(lock);
      send_json(res, session_state(session));
    });
    server.Get("/api/edits", [&](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> g(lock);
      send_json(res, edit_list(session));
    });
    // An edit, an undo or a redo: designs again; a refused edit changes nothing.
    auto change = [&](const char* what, const std::function<bool(EditSession&)>& act) {
      return [&, what, act](const httplib::Request&, httplib::Response& res) {
        std::lock_guard<std::mutex> g(lock);
        try {
          if (!act(session)) return send_error(res, 409, std::string("nothing to ") + what);
          if (!quiet) std::cerr << "velum serve: " << what << " -> " << one_line(session) << "\n";
          send_json(res, session_state(session));
        } catch (const InvalidInputError& e) {
          send_error(res, 400, e.what());
        }
      };
    };
    server.Post("/api/edit", [&](const httplib::Request& req, httplib::Response& res) {
      const std::optional<nlohmann::json> edit = json_body(req, res, "an edit: {\"op\": ...}");
      if (!edit) return;
      change("edit", [&](EditSession& s) {
        apply_edit(s, *edit, progress);
        return true;
      })(req, res);
    });
    // What an anchor edit would do to the membrane, at once; changes nothing.
    server.Post("/api/preview", [&](const httplib::Request& req, httplib::Response& res) {
      const std::optional<nlohmann::json> edit =
          json_body(req, res, "an anchor edit: {\"op\": \"pin_anchor\", \"vertex\": i}");
      if (!edit) return;
      std::lock_guard<std::mutex> g(lock);
      try {
        send_json(res, preview_edit(session, *edit));
      } catch (const InvalidInputError& e) {
        send_error(res, 400, e.what());
      }
    });
    server.Post("/api/undo", change("undo", [&](EditSession& s) { return undo_edit(s, progress); }));
    server.Post("/api/redo", change("redo", [&](EditSession& s) { return redo_edit(s, progress); }));
    server.Post("/api/save", [&](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> g(lock);
      try {
        OutputDir dir(out_dir, true);
        const CheckedDesign d = checked_session_design(session, progress, [quiet](bool warning, const std::string& line) {
          if (warning || !quiet) std::cerr << "velum serve: " << (warning ? "warning: " : "") << line << "\n";
        });
        write_design_folder(dir.path(), d);
        dir.commit();
        if (!quiet) std::cerr << "velum serve: saved " << out_dir << (d.result.valid ? "" : " (invalid: " + d.result.reason + ")") << "\n";
        send_json(res, {{"folder", fs::absolute(out_dir).string()},
                        {"valid", d.result.valid},
                        {"reason", d.result.reason},
                        {"summary", d.doc["summary"]},
                        {"edits", d.edits["edits"].size()}});
      } catch (const InvalidInputError& e) {
        send_error(res, 400, e.what());
      } catch (const IOError& e) {
        send_error(res, 500, e.what());
      } catch (const Interrupted&) {
        send_error(res, 503, "interrupted; nothing written");
        server.stop();
      }
    });
    server.Get(R"(/files/(.+))", [&](const httplib::Request& req, httplib::Response& res) {
      const std::string name = req.matches[1];
      if (!plain_file_name(name)) return send_error(res, 400, "a file of the design folder, by its plain name");
      const fs::path p = fs::path(out_dir) / name;
      if (!fs::is_regular_file(p)) return send_error(res, 404, name + " is not in " + out_dir + " (save first)");
      res.set_content(read_file(p.string(), "velum serve"), content_type(name));
    });

    port = a->port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", a->port) ? a->port : -1);
    if (port <= 0)
      throw InvalidInputError("cannot listen on 127.0.0.1:" + std::to_string(a->port) + " (in use? --port 0 picks a free one)");
    // The address on stdout (tests and scripts read it), the rest on stderr.
    std::printf("http://127.0.0.1:%d/\n", port);
    std::fflush(stdout);
    if (!quiet) std::cerr << "velum serve: open http://127.0.0.1:" << port << "/ in a browser; Ctrl-C stops\n";
    server.listen_after_bind();
    return interrupt_signal() ? 128 + interrupt_signal() : int(kOk);
  });
}

}  // namespace velum::app
