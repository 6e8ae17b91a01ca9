// velum layout INPUT|--example NAME (--paths N | --voronoi K) -o DIR [--json] [--seed S] [--symmetry S] [--force]
// On the design's working mesh (prepare_surface), as the other stage commands.
// Writes DIR/layout.ply (faces coloured by patch), DIR/seams.obj (seam
// polylines as `l` elements) and DIR/layout.json.
#include <chrono>
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/timing.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/layout/layout.hpp"
#include "velum/layout/path_system.hpp"
#include "velum/mesh/io.hpp"
#include "velum/pipeline/stages.hpp"

namespace velum::app {

namespace {

// A distinct colour per patch (golden-ratio hues), 0..255.
Eigen::MatrixX3i patch_colors(const Eigen::VectorXi& face_patch) {
  Eigen::MatrixX3i c(face_patch.size(), 3);
  for (int f = 0; f < face_patch.size(); ++f) {
    const double h = std::fmod(0.13 + 0.618033988749895 * face_patch[f], 1.0) * 6.0;
    const double s = 0.55 + 0.3 * ((face_patch[f] / 7) % 2), v = 0.95;
    const int i = static_cast<int>(h) % 6;
    const double fr = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * fr), t = v * (1 - s * (1 - fr));
    const double rgb[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
    for (int k = 0; k < 3; ++k) c(f, k) = static_cast<int>(std::lround(255 * rgb[i][k]));
  }
  return c;
}

}  // namespace

void register_layout(CLI::App& app, Registry& registry) {
  struct Args {
    InputArgs input;
    std::string output;
    int paths = -1, voronoi = -1, seeds = 40;
    std::string symmetry = "auto";
    std::uint64_t seed = 1;
    bool json = false, force = false, quiet = false, no_smooth = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("layout", "Cut a surface into patches along field-aligned paths (or a Voronoi baseline)");
  add_input_options(sub, args->input);
  auto* paths_opt = sub->add_option("--paths", args->paths,
                                    "Field-aligned paths to insert after the layout is topologically valid (as velum "
                                    "membrane and flatten)")
                        ->check(CLI::NonNegativeNumber);
  auto* voronoi_opt = sub->add_option("--voronoi", args->voronoi, "Geodesic Voronoi baseline with K regions")->check(CLI::PositiveNumber);
  paths_opt->excludes(voronoi_opt);
  voronoi_opt->excludes(paths_opt);
  sub->add_option("--candidates,--seeds", args->seeds, "Farthest-point seed vertices for candidate paths (2 candidates each)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", args->seed, "Seed of the farthest-point sampling");
  sub->add_flag("--no-smooth", args->no_smooth, "Do not smooth the inserted paths");
  sub->add_option("-o,--output", args->output, "Output folder")->required();
  sub->add_flag("--json", args->json, "Print the summary as JSON on stdout");
  sub->add_flag("--force", args->force, "Replace an existing output folder");
  sub->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
  add_symmetry_option(sub, args->symmetry);
  registry.add(sub, [args]() {
    if ((args->paths < 0) == (args->voronoi < 0)) {
      std::cerr << "velum layout: give exactly one of --paths N or --voronoi K\n";
      return int(kUsage);
    }
    const auto start = Clock::now();
    const ProgressFn progress = stderr_progress(args->quiet);
    const Surface surface = load_input(args->input);
    OutputDir out(args->output, args->force);
    // The mesh every stage command works on: the design's working mesh
    // (remeshed when needed, made symmetric; prepare_surface), in input units.
    DesignParams params;
    params.num_seeds = args->seeds;
    params.seed = args->seed;
    params.symmetry = parse_symmetry(args->symmetry);
    if (args->voronoi > 0) params.symmetry.mode = SymmetryMode::None;  // a Voronoi layout is not symmetric
    const PreparedSurface prep = prepare_surface(surface.mesh, params, progress);
    const TriMesh m{prep.to_input(prep.work.V), prep.work.F};

    Layout layout;
    TriMesh shown = m;
    std::vector<std::vector<int>> lines;
    nlohmann::json method;
    if (args->voronoi > 0) {
      VoronoiOptions vo;
      vo.regions = args->voronoi;
      vo.seed = args->seed;
      layout = voronoi_layout(prep.work, prep.topo, vo);
      lines = seam_polylines(prep.topo, layout.seam_edge);
      method = {{"name", "voronoi"}, {"regions", args->voronoi}};
    } else {
      PathSystemOptions po;
      po.num_seeds = args->seeds;
      po.seed = args->seed;
      po.smooth = !args->no_smooth;
      po.symmetry = prep.symmetry;
      if (progress) progress("layout", 0, "tracing candidates");
      PathSystem ps(prep.work, prep.topo, prep.field, po);
      // As velum membrane and flatten: paths until every patch is a disk, then --paths more.
      const int inserted = insert_paths(ps, args->paths, params);
      int failed = 0;
      for (const auto& c : ps.candidates()) failed += c.status != TraceStatus::ok;
      layout = ps.layout();
      shown = TriMesh{prep.to_input(ps.vertices()), prep.work.F};
      for (const auto& p : ps.paths()) {
        lines.push_back(p.vertices);
        if (p.closed) lines.back().push_back(p.vertices.front());
      }
      method = {{"name", "paths"},
                {"extra", args->paths},
                {"inserted", inserted},
                {"candidates", ps.candidates().size()},
                {"failed_candidates", failed},
                {"singularities", prep.field.singularities.size()},
                {"symmetry_planes", prep.symmetry ? prep.symmetry->planes.size() : 0}};
    }

    const Eigen::MatrixX3i colors = patch_colors(layout.face_patch);
    write_ply(out.file("layout.ply"), shown, &colors);
    ObjWriteOptions wo;
    wo.lines = &lines;
    write_obj(out.file("seams.obj"), shown, wo);
    nlohmann::json patches = nlohmann::json::array();
    for (const auto& p : layout.patches)
      patches.push_back({{"id", p.id},
                         {"faces", p.faces.size()},
                         {"corners", p.corners.size()},
                         {"euler_characteristic", p.euler_characteristic},
                         {"boundary_loops", p.boundary_loops},
                         {"disk", p.disk},
                         {"self_glued", p.self_glued}});
    const double time_s = seconds_since(start);
    const nlohmann::json summary = {{"input", surface.source},
                                    {"vertices", m.num_vertices()},
                                    {"faces", m.num_faces()},
                                    {"method", method},
                                    {"seed", args->seed},
                                    {"patches", layout.num_patches()},
                                    {"valid", layout.valid},
                                    {"seam_length", layout.seam_length},  // the working mesh has diagonal 1
                                    {"working_mesh", prep.working_reason},
                                    {"time_s", time_s},
                                    {"patch_list", patches}};
    write_json(out.file("layout.json"), summary);
    out.commit();
    if (args->json)
      print_json(summary);
    else
      std::cerr << "layout: " << layout.num_patches() << " patches, " << (layout.valid ? "valid" : "not valid")
                << ", seam length " << summary["seam_length"].get<double>() << " diagonals -> " << args->output << "\n";
    return int(layout.valid ? kOk : kNoDesign);  // not all patches disks: written, marked invalid
  });
}

}  // namespace velum::app
