// libFuzzer harness of the parameter parsing of `velum design`: the input is
// split into arguments (at '\n' and '\0'), parsed by the real CLI11 setup of
// register_design, and when the parse succeeds the real run function is called
// with `--example` pointing to a name that does not exist: it checks --ground,
// --working-mesh, the design parameters (validate) and the fabrication options
// (--units, --compensation, ...) and then stops at load_input with a bad-input
// error, before any long work or file output. Expected outcomes: CLI::ParseError
// and velum::InvalidInputError; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cli.hpp"
#include "velum/core/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args;
  std::string cur;
  auto flush = [&] {
    // No real input: drop --example/--resolution and positional words that would load one.
    const bool input = cur.rfind("--example", 0) == 0 || cur.rfind("--resolution", 0) == 0;
    if (!cur.empty() && !input) args.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n' || c == '\0')
      flush();
    else
      cur += c;
  }
  flush();
  std::vector<std::string> argv = {"velum", "design"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--example");
  argv.push_back("__fuzz_no_such_example__");
  std::vector<const char*> cargv;
  for (const auto& a : argv) cargv.push_back(a.c_str());

  CLI::App app{"velum"};
  app.require_subcommand(1);
  velum::app::Registry registry;
  velum::app::register_design(app, registry);
  try {
    app.parse(static_cast<int>(cargv.size()), cargv.data());
  } catch (const CLI::ParseError&) {
    return 0;
  }
  try {
    registry.commands.at(0).second();
  } catch (const velum::InvalidInputError&) {
  }
  return 0;
}
