// velum compare A B [--json]: two-sided sampled distances between two
// surfaces, in percent of A's bounding-box diagonal (DESIGN.md "Metrics").
#include <cstdio>

#include "cli.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/distance.hpp"

namespace velum::app {

namespace {

Surface load_one(const std::string& file, const std::string& example, const char* which) {
  if (file.empty() == example.empty())
    throw InvalidInputError(std::string("compare: give mesh ") + which + " as a file or with --example-" +
                            (which[0] == 'A' ? "a" : "b") + " NAME");
  if (!example.empty()) return make_surface(make_example(example), "example:" + example);
  return load_surface(file);
}

}  // namespace

void register_compare(CLI::App& app, Registry& registry) {
  struct Args {
    std::string a, b, example_a, example_b;
    int samples = 200000;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "compare", "Two-sided distances between surfaces A and B, in percent of A's bounding-box diagonal");
  sub->add_option("a", args->a, "Mesh A (the reference: distances are relative to its diagonal)");
  sub->add_option("b", args->b, "Mesh B");
  sub->add_option("--example-a", args->example_a, "Use a built-in example as A");
  sub->add_option("--example-b", args->example_b, "Use a built-in example as B");
  sub->add_option("--samples", args->samples, "Face samples per surface (plus every vertex)")
      ->capture_default_str()
      ->check(CLI::Range(100, 50000000));
  sub->add_flag("--json", args->json, "Print a JSON object on stdout instead of text");
  registry.add(sub, [args]() {
    // With --example-a, the first positional argument is B.
    std::string file_a = args->a, file_b = args->b;
    if (!args->example_a.empty() && file_b.empty()) std::swap(file_a, file_b);
    const Surface a = load_one(file_a, args->example_a, "A");
    const Surface b = load_one(file_b, args->example_b, "B");
    const double diag = bbox_diagonal(a.mesh.V);
    if (!(diag > 0)) throw InvalidInputError("compare: mesh A (" + a.source + ") has a zero bounding box");
    DistanceOptions o;
    o.target_samples = args->samples;
    const HausdorffResult h = two_sided_distance(a.mesh, b.mesh, o);
    const auto pct = [diag](double x) { return 100.0 * x / diag; };
    if (args->json) {
      nlohmann::json j;
      j["a"] = a.source;
      j["b"] = b.source;
      j["diagonal_a"] = diag;
      j["mean_a_to_b_pct"] = pct(h.a_to_b.mean);
      j["max_a_to_b_pct"] = pct(h.a_to_b.max);
      j["mean_b_to_a_pct"] = pct(h.b_to_a.mean);
      j["max_b_to_a_pct"] = pct(h.b_to_a.max);
      j["hausdorff_pct"] = pct(h.hausdorff);
      j["hausdorff"] = h.hausdorff;
      j["samples_a"] = h.a_to_b.samples;
      j["samples_b"] = h.b_to_a.samples;
      print_json(j);
    } else {
      std::printf("A: %s (%d vertices, %d faces, diagonal %.6g)\n", a.source.c_str(), a.mesh.num_vertices(),
                  a.mesh.num_faces(), diag);
      std::printf("B: %s (%d vertices, %d faces)\n", b.source.c_str(), b.mesh.num_vertices(), b.mesh.num_faces());
      std::printf("  A->B  mean %.4f %%  max %.4f %%  (%d samples)\n", pct(h.a_to_b.mean), pct(h.a_to_b.max),
                  h.a_to_b.samples);
      std::printf("  B->A  mean %.4f %%  max %.4f %%  (%d samples)\n", pct(h.b_to_a.mean), pct(h.b_to_a.max),
                  h.b_to_a.samples);
      std::printf("  Hausdorff  %.4f %% of A's diagonal (%.6g)\n", pct(h.hausdorff), h.hausdorff);
    }
    return int(kOk);
  });
}

}  // namespace velum::app
