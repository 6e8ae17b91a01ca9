// The `velum` command line. Each command lives in its own cmd_*.cpp; this file
// parses the arguments and turns exceptions into messages and exit codes.
#include <csignal>
#include <iostream>

#include "cli.hpp"
#include "interrupt.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/linear_solver.hpp"

int main(int argc, char** argv) {
  using namespace velum::app;
  velum::use_single_threaded_blas();  // no spinning BLAS threads; results independent of the core count
  install_interrupt_handlers();  // SIGINT/SIGTERM stop cleanly; SIGXFSZ ignored (writes fail with EFBIG)
  CLI::App app{"velum: tensile structures of nearly developable patches from a surface mesh"};
  app.set_version_flag("--version", std::string("velum ") + VELUM_VERSION);
  app.require_subcommand(1);
  Registry registry;
  register_example(app, registry);
  register_info(app, registry);
  register_compare(app, registry);
  register_layout(app, registry);
  register_design(app, registry);
  register_stage_commands(app, registry);
  register_patterns(app, registry);
  register_field(app, registry);
  register_view(app, registry);
  register_simulate(app, registry);
  register_serve(app, registry);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  for (auto& [sub, run] : registry.commands) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const Interrupted& e) {
      std::cerr << "velum " << sub->get_name() << ": interrupted (" << signal_name(e.signal)
                << "); no output written\n";
      return 128 + e.signal;
    } catch (const velum::InvalidInputError& e) {
      std::cerr << "velum " << sub->get_name() << ": error: " << e.what() << "\n";
      return kBadInput;
    } catch (const velum::IOError& e) {
      std::cerr << "velum " << sub->get_name() << ": error: " << e.what() << "\n";
      return kBadInput;
    } catch (const std::bad_alloc&) {
      std::cerr << "velum " << sub->get_name() << ": error: out of memory (try --remesh or a smaller mesh)\n";
      return kInternal;
    } catch (const std::exception& e) {
      std::cerr << "velum " << sub->get_name() << ": internal error: " << e.what() << "\n";
      return kInternal;
    }
  }
  return kUsage;
}
