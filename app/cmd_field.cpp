// velum field INPUT|--example NAME -o DIR [--json] [--alignment A] [--rings R] [--force]
// Writes DIR/field.json (summary + singularities), DIR/field.obj (a cross of
// two segments at every vertex, as `l` elements) and DIR/singularities.csv.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "velum/core/timing.hpp"
#include "velum/field/symmetric_field.hpp"
#include "velum/pipeline/stages.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/mesh/io.hpp"

namespace velum::app {

namespace {

void write_singularities_csv(const std::string& path, const CrossField& field) {
  std::ofstream out(path);
  out << "face,index_quarter_turns,index,x,y,z\n";
  char buf[256];
  for (const auto& s : field.singularities) {
    std::snprintf(buf, sizeof buf, "%d,%d,%.6g,%.9g,%.9g,%.9g\n", s.face, s.index, s.index / 4.0, s.position.x(),
                  s.position.y(), s.position.z());
    out << buf;
  }
  out.flush();
  if (!out) throw IOError("field: cannot write " + path);
}

}  // namespace

void register_field(CLI::App& app, Registry& registry) {
  struct Args {
    InputArgs input;
    std::string output;
    double alignment = CrossFieldOptions{}.alignment;
    int rings = 0;
    bool json = false, force = false, quiet = false;
    std::string symmetry = "auto";
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("field", "Compute the curvature-aligned cross field and its singularities");
  add_input_options(sub, args->input);
  sub->add_option("--alignment", args->alignment, "Weight of the alignment to the principal directions (0 = smoothest)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--rings", args->rings, "Ring neighbourhood of the curvature fit (0 = automatic)")
      ->check(CLI::NonNegativeNumber);
  add_symmetry_option(sub, args->symmetry);
  sub->add_option("-o,--output", args->output, "Output folder")->required();
  sub->add_flag("--json", args->json, "Print the summary as JSON on stdout");
  sub->add_flag("--force", args->force, "Replace an existing output folder");
  sub->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
  registry.add(sub, [args]() {
    const auto start = Clock::now();
    const ProgressFn progress = stderr_progress(args->quiet);
    const Surface surface = load_input(args->input);
    OutputDir out(args->output, args->force);
    // The design's working mesh (prepare_surface: remeshed when needed, made
    // symmetric), as the other stage commands; written in input units.
    DesignParams params;
    params.field_alignment = args->alignment;
    params.symmetry = parse_symmetry(args->symmetry);
    const PreparedSurface prep = prepare_surface(surface.mesh, params, progress);
    const TriMesh m{prep.to_input(prep.work.V), prep.work.F};
    const Topology& t = prep.topo;

    if (progress) progress("field", -1, "curvature and cross field");
    CrossFieldOptions options;
    options.alignment = args->alignment;
    options.curvature.rings = args->rings;
    const auto field_start = Clock::now();
    CrossField field = compute_cross_field(prep.work, t, options);
    if (prep.symmetry) symmetrize_field(field, prep.work, t, *prep.symmetry);
    for (auto& sg : field.singularities) sg.position = prep.to_input(sg.position.transpose()).row(0).transpose();
    const double field_s = seconds_since(field_start);
    const FieldStats st = field_stats(field, t);

    // Crosses: two segments of 0.4 mean edge lengths through every vertex.
    const double half = 0.2 * mean_edge_length(m, t);
    TriMesh crosses;
    crosses.V.resize(4 * m.num_vertices(), 3);
    crosses.F.resize(0, 3);
    std::vector<std::vector<int>> lines;
    lines.reserve(2 * m.num_vertices());
    for (int v = 0; v < m.num_vertices(); ++v) {
      const Vec3 p = m.vertex(v), a = half * field.direction(v, 0), b = half * field.direction(v, 1);
      crosses.V.row(4 * v + 0) = (p - a).transpose();
      crosses.V.row(4 * v + 1) = (p + a).transpose();
      crosses.V.row(4 * v + 2) = (p - b).transpose();
      crosses.V.row(4 * v + 3) = (p + b).transpose();
      lines.push_back({4 * v, 4 * v + 1});
      lines.push_back({4 * v + 2, 4 * v + 3});
    }
    ObjWriteOptions wo;
    wo.lines = &lines;
    write_obj(out.file("field.obj"), crosses, wo);
    write_singularities_csv(out.file("singularities.csv"), field);

    nlohmann::json sing = nlohmann::json::array();
    for (const auto& s : field.singularities)
      sing.push_back({{"face", s.face}, {"index", s.index}, {"position", {s.position.x(), s.position.y(), s.position.z()}}});
    const double time_s = seconds_since(start);
    nlohmann::json summary = {{"input", surface.source},
                                    {"vertices", m.num_vertices()},
                                    {"faces", m.num_faces()},
                                    {"alignment", args->alignment},
                                    {"euler_characteristic", st.euler_characteristic},
                                    {"boundary_loops", t.boundary_loops.size()},
                                    {"singularities", st.singularities},
                                    {"positive", st.positive},
                                    {"negative", st.negative},
                                    {"index_sum", st.index_sum},
                                    {"index_unit", "quarter turns"},
                                    {"alignment_mean_deg", st.alignment_mean_deg},
                                    {"alignment_p95_deg", st.alignment_p95_deg},
                                    {"alignment_vertices", st.alignment_vertices},
                                    {"jump_mean_deg", st.jump_mean_deg},
                                    {"jump_max_deg", st.jump_max_deg},
                                    {"anisotropy_mean", st.anisotropy_mean},
                                    {"fallback_components", st.fallback_components},
                                    {"field_time_s", field_s},
                                    {"time_s", time_s}};
    nlohmann::json full = summary;
    full["singularity_list"] = sing;
    write_json(out.file("field.json"), full);
    out.commit();
    if (args->json)
      print_json(summary);
    else
      std::cerr << "field: " << st.singularities << " singularities (index sum " << st.index_sum
                << " quarter turns), alignment mean " << st.alignment_mean_deg << " deg, p95 "
                << st.alignment_p95_deg << " deg -> " << args->output << "\n";
    return int(kOk);
  });
}

}  // namespace velum::app
