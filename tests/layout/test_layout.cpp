// Tests of layout/: extraction and topology verdict, the direction graph and
// tracing, greedy insertion, smoothing, Voronoi baseline.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "test_field.hpp"
#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/layout/path_system.hpp"
#include "velum/mesh/surface.hpp"

namespace velum {
namespace {

using test::cylinder_field;
using test::nearest_vertex;
using test::x_field;

PathSystemOptions opts(int seeds, std::uint64_t seed = 1, bool smooth = true) {
  PathSystemOptions o;
  o.num_seeds = seeds;
  o.seed = seed;
  o.smooth = smooth;
  return o;
}

VoronoiOptions voronoi(int k, std::uint64_t seed = 1) {
  VoronoiOptions o;
  o.regions = k;
  o.seed = seed;
  return o;
}

int total_faces(const Layout& L) {
  int n = 0;
  for (const auto& p : L.patches) n += static_cast<int>(p.faces.size());
  return n;
}

int seam_ends(const Topology& t, const std::vector<char>& seam, int v) {
  int n = 0;
  for (int e : t.vertex_edges(v)) n += seam[e] ? 1 : 0;
  return n;
}

// Every rule of an inserted path system, with the number of crossings found.
int expect_path_rules(const PathSystem& ps, const Topology& t, const std::string& what) {
  std::map<int, std::vector<std::pair<int, int>>> at;  // vertex -> (path, direction)
  std::set<int> used_edges;
  for (int i = 0; i < ps.num_paths(); ++i) {
    const TracedPath& p = ps.paths()[i];
    std::set<int> verts(p.vertices.begin(), p.vertices.end());
    EXPECT_EQ(static_cast<int>(verts.size()), p.num_vertices()) << what << ": path " << i << " reuses a vertex";
    if (!p.closed) {
      EXPECT_TRUE(t.boundary_vertex[p.vertices.front()]) << what << ": path " << i << " start not on boundary";
      EXPECT_TRUE(t.boundary_vertex[p.vertices.back()]) << what << ": path " << i << " end not on boundary";
      for (int j = 1; j + 1 < p.num_vertices(); ++j)
        EXPECT_FALSE(t.boundary_vertex[p.vertices[j]]) << what << ": path " << i << " runs over the boundary";
    }
    for (int e : p.edges) EXPECT_TRUE(used_edges.insert(e).second) << what << ": edge " << e << " shared by two paths";
    for (int j = 0; j < p.num_vertices(); ++j) at[p.vertices[j]].emplace_back(i, p.directions[j]);
  }
  int crossings = 0;
  for (const auto& [v, list] : at) {
    if (list.size() < 2) continue;
    ++crossings;
    EXPECT_EQ(list.size(), 2u) << what << ": vertex " << v << " on " << list.size() << " paths";
    EXPECT_EQ((list[0].second - list[1].second + 4) % 2, 1) << what << ": paths meet tangentially at vertex " << v;
    EXPECT_FALSE(t.boundary_vertex[v]) << what << ": paths meet on the boundary at " << v;
    EXPECT_TRUE(ps.layout().corner_vertex[v]) << what << ": crossing " << v << " is not a corner";
    EXPECT_EQ(seam_ends(t, ps.seam_edges(), v), 4) << what << ": crossing " << v << " does not have valence 4";
  }
  // Smoothing never flips a face.
  const Eigen::MatrixX3d n0 = face_normals(ps.target()), n1 = face_normals(ps.smoothed_mesh());
  for (int f = 0; f < n0.rows(); ++f) EXPECT_GT(n0.row(f).dot(n1.row(f)), 0.0) << what << ": face " << f << " flipped";
  EXPECT_EQ(total_faces(ps.layout()), ps.target().num_faces()) << what;
  return crossings;
}

// ---------------------------------------------------------------- extraction

TEST(ExtractLayout, NoSeamsIsOnePatch) {
  const TriMesh m = make_disk(5);
  const Topology t = build_topology(m);
  const Layout L = extract_layout(m, t, std::vector<char>(t.num_edges(), 0));
  ASSERT_EQ(L.num_patches(), 1);
  EXPECT_TRUE(L.valid);
  EXPECT_EQ(L.patches[0].euler_characteristic, 1);
  EXPECT_EQ(L.patches[0].boundary_loops, 1);
  EXPECT_EQ(L.seam_length, 0.0);
  EXPECT_EQ(static_cast<int>(L.patches[0].faces.size()), m.num_faces());
  EXPECT_THROW(extract_layout(m, t, std::vector<char>(3, 0)), InvalidInputError);
}

TEST(ExtractLayout, AnnulusPatchIsRejected) {
  const TriMesh m = make_disk(8);
  const Topology t = build_topology(m);
  // A closed seam around the centre: inner faces have their centroid within r = 0.5.
  std::vector<char> inner(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f)
    inner[f] = ((m.vertex(m.F(f, 0)) + m.vertex(m.F(f, 1)) + m.vertex(m.F(f, 2))) / 3).norm() < 0.5;
  std::vector<char> seam(t.num_edges(), 0);
  for (int e = 0; e < t.num_edges(); ++e)
    if (!t.is_boundary_edge(e)) seam[e] = inner[t.edge_faces(e, 0)] != inner[t.edge_faces(e, 1)];
  const Layout L = extract_layout(m, t, seam);
  ASSERT_EQ(L.num_patches(), 2);
  EXPECT_FALSE(L.valid);
  int disks = 0, annuli = 0;
  for (const auto& p : L.patches) {
    EXPECT_FALSE(p.self_glued);
    if (p.disk) ++disks;
    if (p.euler_characteristic == 0 && p.boundary_loops == 2) {
      ++annuli;
      EXPECT_FALSE(p.valid());
    }
  }
  EXPECT_EQ(disks, 1);
  EXPECT_EQ(annuli, 1);
  EXPECT_GT(L.seam_length, 2.0);  // a loop of radius about 0.5
  EXPECT_LT(L.seam_length, 5.0);
  EXPECT_EQ(total_faces(L), m.num_faces());
}

TEST(ExtractLayout, SelfGluedPatchIsRejected) {
  // A slit from the left boundary to the centre of a square: still one patch,
  // a disk once cut, but glued to itself along the slit.
  const TriMesh m = make_grid(8, 8);
  const Topology t = build_topology(m);
  std::vector<char> seam(t.num_edges(), 0);
  for (int e = 0; e < t.num_edges(); ++e) {
    const Vec3 a = m.vertex(t.edges(e, 0)), b = m.vertex(t.edges(e, 1));
    if (std::abs(a.y()) < 1e-9 && std::abs(b.y()) < 1e-9 && std::max(a.x(), b.x()) <= 1e-9) seam[e] = 1;
  }
  ASSERT_EQ(std::count(seam.begin(), seam.end(), 1), 4);
  const Layout L = extract_layout(m, t, seam);
  ASSERT_EQ(L.num_patches(), 1);
  EXPECT_TRUE(L.patches[0].self_glued);
  EXPECT_TRUE(L.patches[0].disk);
  EXPECT_EQ(L.patches[0].euler_characteristic, 1);
  EXPECT_FALSE(L.patches[0].valid());
  EXPECT_FALSE(L.valid);
  // Corners: 4 square corners + the slit's end on the boundary.
  EXPECT_EQ(std::count(L.corner_vertex.begin(), L.corner_vertex.end(), 1), 5);
}

// ---------------------------------------------------------------- tracing

TEST(TracePath, StraightOnAFlatGrid) {
  const TriMesh m = make_grid(12, 12);
  const Topology t = build_topology(m);
  const DirectionGraph g = build_direction_graph(m, t, x_field(m, t));
  EXPECT_EQ(g.num_nodes(), 4 * m.num_vertices());
  const int s = nearest_vertex(m, Vec3(0, 0, 0));
  for (int k = 0; k < 2; ++k) {
    const TraceResult r = trace_path(g, t, s, k);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_FALSE(r.path.closed);
    EXPECT_NEAR(r.path.cost, 1.0, 1e-9);  // side length, angle penalty 1 along grid lines
    for (int v : r.path.vertices) EXPECT_NEAR(k == 0 ? m.vertex(v).y() : m.vertex(v).x(), 0.0, 1e-12);
    EXPECT_EQ(r.path.num_vertices(), 13);
    EXPECT_EQ(r.path.edges.size(), 12u);
  }
  EXPECT_EQ(trace_path(g, t, nearest_vertex(m, Vec3(-0.5, 0, 0)), 0).status, TraceStatus::seed_on_boundary);
}

TEST(TracePath, ClosedLoopAroundACylinder) {
  const TriMesh m = make_cylinder(24, 12, 1.0, 2.0);
  const Topology t = build_topology(m);
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  const DirectionGraph g = build_direction_graph(m, t, cylinder_field(m, t));
  const int s = nearest_vertex(m, Vec3(1, 0, 0));
  const TraceResult around = trace_path(g, t, s, 0);
  ASSERT_TRUE(around.ok()) << to_string(around.status);
  EXPECT_TRUE(around.path.closed);
  EXPECT_EQ(around.path.num_vertices(), 24);
  EXPECT_EQ(around.path.edges.size(), 24u);
  for (int v : around.path.vertices) EXPECT_NEAR(m.vertex(v).z(), m.vertex(s).z(), 1e-9);
  const TraceResult along = trace_path(g, t, s, 1);
  ASSERT_TRUE(along.ok());
  EXPECT_FALSE(along.path.closed);
  EXPECT_NEAR(along.path.cost, 2.0, 1e-9);

  // Inserting the loop and an axial path: two disks crossing at two corners of valence 4.
  PathSystem ps(m, t, cylinder_field(m, t), opts(4));
  ps.insert_path(around.path);
  EXPECT_EQ(ps.layout().num_patches(), 2);
  EXPECT_FALSE(ps.layout().valid);  // two annuli
  for (const auto& p : ps.layout().patches) EXPECT_EQ(p.boundary_loops, 2);
  // s is on the loop: blocked along it, free across it.
  EXPECT_EQ(trace_path(ps.graph(), t, s, 0, ps.constraints()).status, TraceStatus::seed_blocked);
  const TraceResult cut = trace_path(ps.graph(), t, s, 1, ps.constraints());
  ASSERT_TRUE(cut.ok());
  ps.insert_path(cut.path);
  // Two annuli, each cut once: disks, but glued to themselves along the cut.
  ASSERT_EQ(ps.layout().num_patches(), 2);
  for (const auto& p : ps.layout().patches) {
    EXPECT_TRUE(p.disk);
    EXPECT_TRUE(p.self_glued);
  }
  // A second axial path on the other side: four valid disks.
  const TraceResult cut2 = trace_path(ps.graph(), t, nearest_vertex(m, Vec3(-1, 0, 0)), 1, ps.constraints());
  ASSERT_TRUE(cut2.ok());
  ps.insert_path(cut2.path);
  ASSERT_EQ(ps.layout().num_patches(), 4);
  EXPECT_TRUE(ps.layout().valid);
  for (const auto& p : ps.layout().patches) EXPECT_EQ(p.valence(), 4);
  EXPECT_EQ(expect_path_rules(ps, t, "cylinder"), 2);
  // Without loops the around direction has to drift to a boundary instead.
  TraceOptions no_loops;
  no_loops.allow_loops = false;
  const TraceResult drift = trace_path(g, t, s, 0, {}, no_loops);
  if (drift.ok()) {
    EXPECT_GT(drift.path.cost, around.path.cost);
  }
}

TEST(TracePath, RelabelledFieldGivesTheSamePaths) {
  const TriMesh m = make_example("hypar", 14);
  const Topology t = build_topology(m);
  auto dir = [](const Vec3& p) { return Vec3(std::cos(0.7 * (p.x() + p.y())), std::sin(0.7 * (p.x() + p.y())), 0); };
  std::vector<int> shift(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) shift[v] = (v * 7 + v / 3) % 4;
  const CrossField plain = test::make_test_field(m, t, dir), relabelled = test::make_test_field(m, t, dir, shift);
  int nonzero = 0;
  for (int e = 0; e < t.num_edges(); ++e) nonzero += relabelled.matching[e] != 0;
  EXPECT_GT(nonzero, t.num_edges() / 2);
  const DirectionGraph g0 = build_direction_graph(m, t, plain), g1 = build_direction_graph(m, t, relabelled);
  int traced = 0;
  for (int s : farthest_point_vertices(m, t, 12, 3)) {
    for (int k = 0; k < 2; ++k) {
      const TraceResult a = trace_path(g0, t, s, k), b = trace_path(g1, t, s, k - shift[s]);
      ASSERT_EQ(a.status, b.status);
      if (!a.ok()) continue;
      ++traced;
      EXPECT_EQ(a.path.vertices, b.path.vertices);
      EXPECT_NEAR(a.path.cost, b.path.cost, 1e-9);
      for (int i = 0; i < a.path.num_vertices(); ++i)
        EXPECT_EQ((a.path.directions[i] - shift[a.path.vertices[i]] - b.path.directions[i] + 8) % 4, 0);
    }
  }
  EXPECT_GT(traced, 15);
}

// ---------------------------------------------------------------- insertion

TEST(PathSystem, DiskWithOnePathHasTwoValidPatches) {
  const TriMesh m = make_disk(8);
  const Topology t = build_topology(m);
  PathSystem ps(m, t, x_field(m, t), opts(20));
  EXPECT_EQ(ps.layout().num_patches(), 1);
  EXPECT_EQ(ps.candidates().size(), 40u);
  const InsertResult r = ps.insert_next();
  ASSERT_TRUE(r.inserted);
  EXPECT_GT(r.distance, 0.0);
  const Layout& L = ps.layout();
  ASSERT_EQ(L.num_patches(), 2);
  EXPECT_TRUE(L.valid);
  for (const auto& p : L.patches) {
    EXPECT_TRUE(p.disk);
    EXPECT_FALSE(p.self_glued);
    EXPECT_EQ(p.valence(), 2);  // the two seam ends on the boundary
    EXPECT_GT(static_cast<int>(p.faces.size()), m.num_faces() / 5);  // the farthest path runs near the middle
  }
  EXPECT_EQ(total_faces(L), m.num_faces());
  EXPECT_GT(L.seam_length, 1.5);  // about a diameter
  EXPECT_LT(L.seam_length, 2.5);
  expect_path_rules(ps, t, "disk");
}

TEST(PathSystem, GreedyOrderOnASquareMakesFourQuads) {
  const TriMesh m = make_grid(16, 16);
  const Topology t = build_topology(m);
  PathSystem ps(m, t, x_field(m, t), opts(40, 1, false));
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(ps.insert_next().inserted);
  // The first path is the farthest from the parallel boundary sides: the middle line.
  for (int i = 0; i < 2; ++i) {
    const TracedPath& p = ps.paths()[i];
    const int axis = p.directions[0] % 2 == 0 ? 1 : 0;  // direction 0 runs along x: look at y
    for (int v : p.vertices) EXPECT_NEAR(m.V(v, axis), 0.0, 1e-9) << "path " << i;
  }
  EXPECT_NE(ps.paths()[0].directions[0] % 2, ps.paths()[1].directions[0] % 2);
  const Layout& L = ps.layout();
  ASSERT_EQ(L.num_patches(), 4);
  EXPECT_TRUE(L.valid);
  for (const auto& p : L.patches) {
    EXPECT_EQ(p.valence(), 4);
    EXPECT_EQ(static_cast<int>(p.faces.size()), m.num_faces() / 4);
  }
  EXPECT_EQ(expect_path_rules(ps, t, "square"), 1);
}

TEST(PathSystem, AllowedPatchesRestrictTheNextPath) {
  const TriMesh m = make_grid(16, 16);
  const Topology t = build_topology(m);
  PathSystem ps(m, t, x_field(m, t), opts(40));
  ASSERT_TRUE(ps.insert_next().inserted);
  ASSERT_EQ(ps.layout().num_patches(), 2);
  for (int only = 0; only < 2; ++only) {
    PathSystem q = ps;
    const Layout before = q.layout();
    std::vector<char> allowed(2, 0);
    allowed[only] = 1;
    const InsertResult r = q.insert_next(allowed);
    ASSERT_TRUE(r.inserted);
    bool through = false;
    for (int e : q.paths().back().edges) through = through || before.face_patch[t.edge_faces(e, 0)] == only;
    EXPECT_TRUE(through) << "patch " << only;
    EXPECT_LT(r.eligible, static_cast<int>(q.candidates().size()));
  }
  EXPECT_THROW(ps.insert_next(std::vector<char>(5, 1)), InvalidInputError);
}

TEST(PathSystem, RemovePathRestoresTheLayout) {
  const TriMesh m = make_example("hypar", 16);
  const Topology t = build_topology(m);
  PathSystem ps(m, t, x_field(m, t), opts(30));
  ASSERT_TRUE(ps.insert_next().inserted);
  ASSERT_TRUE(ps.insert_next().inserted);
  const std::vector<char> seams2 = ps.seam_edges();
  const Eigen::VectorXi patches2 = ps.layout().face_patch;
  ASSERT_TRUE(ps.insert_next().inserted);
  EXPECT_GT(ps.layout().num_patches(), 2);
  const TracedPath third = ps.paths()[2];
  ps.remove_path(2);
  EXPECT_EQ(ps.seam_edges(), seams2);
  EXPECT_EQ(ps.layout().face_patch, patches2);
  for (int v : third.vertices) {
    bool on_other = false;
    for (const auto& p : ps.paths()) on_other = on_other || std::count(p.vertices.begin(), p.vertices.end(), v);
    if (!on_other) {
      EXPECT_EQ((ps.vertices().row(v) - m.V.row(v)).norm(), 0.0);
    }
  }
  // It can be put back: same layout as before the removal.
  ps.insert_path(third);
  EXPECT_EQ(ps.num_paths(), 3);
  EXPECT_THROW(ps.insert_path(third), InvalidInputError);  // shares its edges with itself now
  EXPECT_THROW(ps.remove_path(7), InvalidInputError);
}

TEST(PathSystem, SmoothingMovesStaircasesAndStaysOnTheSurface) {
  // A field at 30 degrees on a grid: traced paths are staircases.
  const TriMesh m = make_example("hypar", 16);
  const Topology t = build_topology(m);
  const CrossField f = test::make_test_field(m, t, [](const Vec3&) { return Vec3(std::cos(0.5), std::sin(0.5), 0); });
  PathSystem ps(m, t, f, opts(30));
  for (int i = 0; i < 4; ++i) {
    // Boundary vertices and the corners of the layout before an insertion never move.
    const Eigen::MatrixX3d before = ps.vertices();
    const std::vector<char> corners = ps.layout().corner_vertex;
    ps.insert_next();
    for (int v = 0; v < m.num_vertices(); ++v)
      if (t.boundary_vertex[v] || corners[v]) {
        EXPECT_EQ((ps.vertices().row(v) - before.row(v)).norm(), 0.0) << v;
      }
  }
  ASSERT_GE(ps.num_paths(), 2);
  const double diag = bbox_diagonal(m.V);
  double moved = 0;
  for (int v = 0; v < m.num_vertices(); ++v) moved = std::max(moved, (ps.vertices().row(v) - m.V.row(v)).norm());
  EXPECT_GT(moved, 1e-3 * diag);
  EXPECT_LT(moved, 0.1 * diag);
  expect_path_rules(ps, t, "smoothed hypar");
}

TEST(PathSystem, DeterministicForASeed) {
  const TriMesh m = make_example("canopy", 14);
  const Topology t = build_topology(m);
  const CrossField f = x_field(m, t);
  auto run = [&](std::uint64_t seed) {
    PathSystem ps(m, t, f, opts(30, seed));
    for (int i = 0; i < 5; ++i) ps.insert_next();
    return std::make_pair(ps.seam_edges(), ps.vertices());
  };
  const auto a = run(5), b = run(5);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ((a.second - b.second).norm(), 0.0);
  EXPECT_EQ(farthest_point_vertices(m, t, 10, 5), farthest_point_vertices(m, t, 10, 5));
  EXPECT_NE(farthest_point_vertices(m, t, 10, 5)[0], farthest_point_vertices(m, t, 10, 6)[0]);
}

struct RulesCase {
  std::string name;
  TriMesh mesh;
  bool real_field;  // compute_cross_field (with singularities) or a synthetic rotating field
};

TEST(PathSystem, NoTangentialMeetingsOverManySeeds) {
  std::vector<RulesCase> cases;
  cases.push_back({"wave", make_example("wave", 24), true});
  for (const char* file : {"station.ply", "inspired_mesh.obj"}) {
    const std::string path = std::string(VELUM_DATA_DIR) + "/" + file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " missing";
    cases.push_back({file, load_surface(path).mesh, true});
  }
  cases.push_back({"station.ply (synthetic field)", cases[1].mesh, false});
  for (const auto& c : cases) {
    const Topology t = build_topology(c.mesh);
    CrossField f;
    if (c.real_field) {
      f = compute_cross_field(c.mesh, t);
    } else {
      // A slow rotation of the x axis across the plan.
      const double diag = bbox_diagonal(c.mesh.V);
      const Vec3 lo = c.mesh.V.colwise().minCoeff();
      f = test::make_test_field(c.mesh, t, [&](const Vec3& p) {
        const double a = 1.5 * (p - lo).x() / diag;
        return Vec3(std::cos(a), std::sin(a), 0);
      });
    }
    int crossings = 0, inserted = 0, valid = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      PathSystem ps(c.mesh, t, f, opts(30, seed));
      for (int i = 0; i < 8; ++i) inserted += ps.insert_next().inserted ? 1 : 0;
      crossings += expect_path_rules(ps, t, c.name + " seed " + std::to_string(seed));
      valid += ps.layout().valid ? 1 : 0;
    }
    EXPECT_GT(inserted, 20) << c.name;
    EXPECT_GT(crossings, 8) << c.name;
    EXPECT_GT(valid, 0) << c.name;
  }
}

// ---------------------------------------------------------------- Voronoi

TEST(VoronoiLayout, KRegions) {
  for (const char* name : {"hypar", "canopy", "dome"}) {
    const TriMesh m = make_example(name);
    const Topology t = build_topology(m);
    for (int k : {1, 4, 9}) {
      const Layout L = voronoi_layout(m, t, voronoi(k, 2));
      EXPECT_EQ(L.num_patches(), k) << name;
      EXPECT_EQ(total_faces(L), m.num_faces()) << name;
      if (k > 1) {
        EXPECT_GT(L.seam_length, 0.0) << name;
      }
      for (const auto& p : L.patches) EXPECT_FALSE(p.self_glued) << name;
      const Layout again = voronoi_layout(m, t, voronoi(k, 2));
      EXPECT_EQ(L.face_patch, again.face_patch);
    }
  }
  const TriMesh m = make_disk(3);
  EXPECT_THROW(voronoi_layout(m, build_topology(m), voronoi(0)), InvalidInputError);
}

}  // namespace
}  // namespace velum

namespace velum {
namespace {

TEST(SeamPolylines, ChainsAndLoops) {
  const TriMesh m = make_grid(8, 8);
  const Topology t = build_topology(m);
  std::vector<char> seam(t.num_edges(), 0);
  // A cross through the centre (2 x 2 lines of 4 edges meeting at the centre)...
  for (int e = 0; e < t.num_edges(); ++e) {
    const Vec3 a = m.vertex(t.edges(e, 0)), b = m.vertex(t.edges(e, 1));
    if ((std::abs(a.y()) < 1e-9 && std::abs(b.y()) < 1e-9) || (std::abs(a.x()) < 1e-9 && std::abs(b.x()) < 1e-9))
      seam[e] = 1;
  }
  const auto lines = seam_polylines(t, seam);
  ASSERT_EQ(lines.size(), 4u);
  for (const auto& l : lines) EXPECT_EQ(l.size(), 5u);
  // ... and a closed loop around a cylinder.
  const TriMesh c = make_cylinder(12, 4);
  const Topology ct = build_topology(c);
  std::vector<char> ring(ct.num_edges(), 0);
  for (int e = 0; e < ct.num_edges(); ++e)
    ring[e] = std::abs(c.vertex(ct.edges(e, 0)).z()) < 1e-9 && std::abs(c.vertex(ct.edges(e, 1)).z()) < 1e-9;
  const auto loops = seam_polylines(ct, ring);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 13u);
  EXPECT_EQ(loops[0].front(), loops[0].back());
}

}  // namespace
}  // namespace velum

namespace velum {
namespace {

// Feature lines (PathSystem::insert_features) on an 8 x 8 grid: the middle
// column and a diagonal, crossing at 45 degrees at the centre, which field
// paths could never do. They are paths 0 and 1, never move, and the field
// paths inserted after them end where they meet them.
TEST(PathSystem, FeatureLinesGoFirstCrossAtAnyAngleAndStopLaterPaths) {
  const int n = 8;
  const TriMesh m = make_grid(n, n, 1.0, 1.0);
  const Topology t = build_topology(m);
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  std::vector<int> column, diagonal, anti;
  for (int j = 0; j <= n; ++j) {
    column.push_back(id(n / 2, j));
    diagonal.push_back(id(j, j));
    anti.push_back(id(n - j, j));
  }
  bool main_ok = true;
  for (int j = 0; j < n; ++j) main_ok = main_ok && t.find_edge(diagonal[j], diagonal[j + 1]) >= 0;
  const std::vector<int>& cross = main_ok ? diagonal : anti;
  for (int j = 0; j < n; ++j) ASSERT_GE(t.find_edge(cross[j], cross[j + 1]), 0);

  PathSystem ps(m, t, x_field(m, t), opts(30));
  // A line that ends inside is refused, the two others go in.
  const std::vector<int> half(column.begin(), column.begin() + n / 2 + 1);
  EXPECT_EQ(ps.insert_features({column, half, cross}), 2);
  EXPECT_EQ(ps.num_features(), 2);
  EXPECT_TRUE(ps.is_feature(0) && ps.is_feature(1));
  EXPECT_EQ(ps.paths()[0].vertices, column);
  EXPECT_EQ(ps.paths()[1].vertices, cross);
  EXPECT_EQ(ps.layout().num_patches(), 4);
  EXPECT_TRUE(ps.layout().valid);
  EXPECT_THROW(ps.insert_features({column}), InvalidInputError);

  std::vector<char> on_feature(m.num_vertices(), 0);
  for (int v : column) on_feature[v] = 1;
  for (int v : cross) on_feature[v] = 1;
  for (int k = 0; k < 3; ++k) {
    const InsertResult r = ps.insert_next();
    ASSERT_TRUE(r.inserted) << k;
    const TracedPath& p = ps.paths()[r.path];
    EXPECT_FALSE(ps.is_feature(r.path));
    // Ends on the boundary or on a feature line, never through one.
    for (int end : {p.vertices.front(), p.vertices.back()})
      EXPECT_TRUE(t.boundary_vertex[end] || on_feature[end]) << "path " << r.path << " ends at " << end;
    for (size_t i = 1; i + 1 < p.vertices.size(); ++i) EXPECT_FALSE(on_feature[p.vertices[i]]) << "path " << r.path;
  }
  EXPECT_TRUE(ps.layout().valid);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (on_feature[v]) {
      EXPECT_EQ((ps.vertices().row(v) - m.V.row(v)).norm(), 0.0) << "feature vertex " << v << " moved";
    }
  // Removing a field path leaves the features in place.
  ps.remove_path(ps.num_paths() - 1);
  EXPECT_EQ(ps.num_features(), 2);
}

}  // namespace
}  // namespace velum
