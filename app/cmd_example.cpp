// velum example NAME [--resolution N] -o FILE | --list
#include <iostream>

#include "cli.hpp"
#include "velum/core/errors.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/io.hpp"

namespace velum::app {

void register_example(CLI::App& app, Registry& registry) {
  struct Args {
    std::string name, output;
    int resolution = 0;
    bool list = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("example", "Write a built-in example surface to a mesh file");
  sub->add_option("name", args->name, "Example name");
  sub->add_option("--resolution", args->resolution, "Cells along a side or rings (default per example)");
  sub->add_option("-o,--output", args->output, "Output mesh file (.obj or .ply)");
  sub->add_flag("--list", args->list, "List the built-in examples");
  registry.add(sub, [args]() {
    if (args->list || args->name.empty()) {
      for (const auto& n : example_names())
        std::cout << n << "  (resolution " << example_default_resolution(n) << ")  " << example_description(n) << "\n";
      return args->list ? int(kOk) : int(kUsage);
    }
    if (args->output.empty()) throw InvalidInputError("example: give the output file with -o FILE");
    const TriMesh m = make_example(args->name, args->resolution);
    const std::string ext = std::filesystem::path(args->output).extension().string();
    if (ext == ".ply")
      write_ply(args->output, m);
    else if (ext == ".obj")
      write_obj(args->output, m);
    else
      throw InvalidInputError("example: output " + args->output + " must end in .obj or .ply");
    std::cerr << "wrote " << args->output << ": " << m.num_vertices() << " vertices, " << m.num_faces() << " faces\n";
    return int(kOk);
  });
}

}  // namespace velum::app
