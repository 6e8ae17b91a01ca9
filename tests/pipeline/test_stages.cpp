// Pipeline helpers of stages.hpp: ear flips of the working mesh and the cable
// tension fitted to the free boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/membrane/membrane_model.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/pipeline/stages.hpp"

using namespace velum;

namespace {

// Faces at each vertex.
std::vector<int> face_counts(const TriMesh& m) {
  std::vector<int> n(m.num_vertices(), 0);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++n[m.F(f, k)];
  return n;
}

int count_ears(const TriMesh& m) {
  const Topology t = build_topology(m);
  const std::vector<int> n = face_counts(m);
  int ears = 0;
  for (const auto& loop : t.boundary_loops)
    for (int v : loop) ears += n[v] == 1 ? 1 : 0;
  return ears;
}

double total_area(const TriMesh& m) { return face_areas(m).sum(); }

}  // namespace

TEST(FlipEars, GridCornersAreEarsAndGetFlipped) {
  // A 6 x 6 grid of squares split along the same diagonal everywhere has two
  // corner ears (the corners off the diagonal's direction).
  const int n = 6;
  TriMesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.row(j * (n + 1) + i) << double(i) / n, double(j) / n, 0.0;
  m.F.resize(2 * n * n, 3);
  for (int j = 0, f = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.F.row(f++) << a, b, c;
      m.F.row(f++) << a, c, d;
    }
  const int before = count_ears(m);
  ASSERT_EQ(before, 2);
  const Topology t0 = build_topology(m);
  const double area0 = total_area(m);
  const int flipped = flip_ears(m);
  EXPECT_EQ(flipped, 2);
  EXPECT_EQ(count_ears(m), 0);
  // Same vertices, same faces count, same topology, same (planar) area, no
  // degenerate or flipped triangle.
  const Topology t1 = build_topology(m);
  EXPECT_EQ(m.num_faces(), 72);
  EXPECT_EQ(t1.num_vertices - t1.num_edges() + t1.num_faces, 1);
  EXPECT_EQ(t1.boundary_loops.size(), 1u);
  EXPECT_EQ(t1.boundary_loops[0].size(), t0.boundary_loops[0].size());
  EXPECT_NEAR(total_area(m), area0, 1e-12);
  const Eigen::MatrixX3d N = face_normals(m);
  for (int f = 0; f < m.num_faces(); ++f) EXPECT_GT(N(f, 2), 0.99) << "face " << f;
  // Idempotent.
  EXPECT_EQ(flip_ears(m), 0);
}

TEST(FlipEars, AnEarIsKeptWhenTheFlipWouldMakeAnotherEar) {
  // Ear (2, 0, 1) on the base 0-1; beyond it face (1, 0, 4). Vertex 0 has
  // only these two faces: after the flip it would have one (a new ear), so
  // the ear stays. Vertex 4's own ear status does not matter here.
  TriMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 1.5, -1, 0, 0.5, -1, 0;
  m.F.resize(3, 3);
  m.F << 2, 0, 1, 1, 0, 4, 1, 4, 3;
  const TriMesh before = m;
  EXPECT_EQ(flip_ears(m), 0);
  EXPECT_EQ(m.F, before.F);
}

TEST(FlipEars, RealMeshesKeepTheirTopologyAndLoseTheirEars) {
  for (const char* name : {"station.ply", "tent.ply", "xochimilco.ply"}) {
    Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/" + name);
    const Topology t0 = s.topology;
    const int ears = count_ears(s.mesh);
    const int flipped = flip_ears(s.mesh);
    const Topology t1 = build_topology(s.mesh);
    EXPECT_EQ(t1.num_vertices - t1.num_edges() + t1.num_faces, t0.num_vertices - t0.num_edges() + t0.num_faces)
        << name;
    EXPECT_EQ(t1.boundary_loops.size(), t0.boundary_loops.size()) << name;
    EXPECT_LE(count_ears(s.mesh), ears - flipped) << name;
    EXPECT_GE(flipped, 0) << name;
    EXPECT_GT(min_angle_deg(s.mesh), 0.0) << name;
    std::cerr << "[ ears ] " << name << ": " << ears << " ears, " << flipped << " flipped\n";
  }
}

TEST(FitCableRatio, CircularScallopGivesItsRadius) {
  // A flat disk of radius 1 with the boundary bent inwards everywhere is
  // not a surface; instead take an annulus sector whose inner boundary is a
  // circle of radius R bending towards the surface: the fit over the whole
  // boundary mixes outer (convex, ignored) and inner (concave) arcs, so the
  // result is the inner radius.
  const double R = 0.5;
  TriMesh m;
  const int ns = 64, nr = 8;
  m.V.resize(ns * (nr + 1), 3);
  for (int i = 0; i < ns; ++i)
    for (int j = 0; j <= nr; ++j) {
      const double a = 2 * std::numbers::pi * i / ns, r = R + 0.5 * j / nr;
      m.V.row(i * (nr + 1) + j) << r * std::cos(a), r * std::sin(a), 0;
    }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i < ns; ++i)
    for (int j = 0; j < nr; ++j) {
      const int a = i * (nr + 1) + j, b = ((i + 1) % ns) * (nr + 1) + j;
      faces.emplace_back(a, b, b + 1);
      faces.emplace_back(a, b + 1, a + 1);
    }
  m.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<int>(f)) = faces[f].transpose();
  const Topology t = build_topology(m);
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  const double fit = fit_cable_ratio(m, t);
  EXPECT_NEAR(fit, R, 0.02 * R);
}

TEST(FitCableRatio, StraightOrConvexBoundaryGivesAStiffCable) {
  const TriMesh grid = make_grid(8, 8, 1.0, 1.0);
  const double diag = bbox_diagonal(grid.V);
  EXPECT_NEAR(fit_cable_ratio(grid, build_topology(grid)), 1.0 * diag, 1e-12);
  const TriMesh disk = make_disk(8);
  EXPECT_NEAR(fit_cable_ratio(disk, build_topology(disk)), 1.0 * bbox_diagonal(disk.V), 1e-12);
  const TriMesh sphere = make_sphere(2);
  EXPECT_EQ(fit_cable_ratio(sphere, build_topology(sphere)), 0.0);  // closed: no free boundary
}

TEST(FitCableRatio, ScalesWithTheMesh) {
  const Surface s = load_surface(std::string(VELUM_DATA_DIR) + "/station.ply");
  const double a = fit_cable_ratio(s.mesh, s.topology);
  TriMesh big = s.mesh;
  big.V *= 10.0;
  EXPECT_NEAR(fit_cable_ratio(big, s.topology), 10.0 * a, 1e-9 * a);
  const double diag = bbox_diagonal(s.mesh.V);
  EXPECT_GE(a, 0.02 * diag);
  EXPECT_LE(a, 1.0 * diag);
  std::cerr << "[ cable ] station.ply: T/p = " << a << " (" << a / diag << " diagonals)\n";
}

// Xochimilco's creases on the prepared (mirror-symmetric) working mesh: four
// lines, a set the mirror group maps onto itself; each becomes a feature path
// ahead of the field paths and a seam cable with a fitted tension, whose ends
// are always anchors.
TEST(Creases, XochimilcoGivesFourSymmetricCabledSeams) {
  const Surface in = load_surface(std::string(VELUM_DATA_DIR) + "/xochimilco.ply");
  const DesignParams params;
  const PreparedSurface s = prepare_surface(in.mesh, params);
  ASSERT_TRUE(s.symmetry);
  ASSERT_EQ(s.creases.size(), 4u);
  auto key = [&](const std::vector<int>& vs) {
    std::vector<int> e;
    for (size_t i = 0; i + 1 < vs.size(); ++i) e.push_back(s.topo.find_edge(vs[i], vs[i + 1]));
    std::sort(e.begin(), e.end());
    return e;
  };
  std::vector<std::vector<int>> keys;
  for (const FeatureLine& f : s.creases) keys.push_back(key(f.vertices));
  for (const SymmetryElement& g : s.symmetry->elements)
    for (const FeatureLine& f : s.creases) {
      std::vector<int> image = f.vertices;
      for (int& v : image) v = g.vertex[v];
      EXPECT_NE(std::find(keys.begin(), keys.end(), key(image)), keys.end());
    }
  const BoundaryConditions bc = boundary_conditions(s, params);
  ASSERT_EQ(bc.seam_cables.size(), 4u);
  for (const SeamCable& c : bc.seam_cables) {
    EXPECT_GT(c.tension, 0.0);
    EXPECT_NEAR(c.tension, bc.seam_cables[0].tension, 1e-6 * c.tension);  // the lines are images of each other
    EXPECT_TRUE(std::binary_search(bc.cable_ends.begin(), bc.cable_ends.end(), c.vertices.front()));
    EXPECT_TRUE(std::binary_search(bc.cable_ends.begin(), bc.cable_ends.end(), c.vertices.back()));
  }
  EXPECT_EQ(bc.cable_ends.size(), 8u);
  const MembraneOptions mo = membrane_options(params, params.delta_max, bc);
  EXPECT_EQ(mo.model.seam_cables.size(), 4u);
  EXPECT_EQ(mo.required_anchors, bc.cable_ends);
  const auto ps = make_path_system(s, params);
  EXPECT_EQ(ps->num_features(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ps->paths()[i].vertices, s.creases[i].vertices);
  // --creases none: nothing of it.
  DesignParams none = params;
  none.crease_angle_deg = 0;
  const PreparedSurface plain = prepare_surface(in.mesh, none);
  EXPECT_TRUE(plain.creases.empty());
  EXPECT_TRUE(boundary_conditions(plain, none).seam_cables.empty());
  EXPECT_EQ(make_path_system(plain, none)->num_features(), 0);
}
