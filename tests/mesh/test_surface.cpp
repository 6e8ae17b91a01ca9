// make_surface: triangulation, welding, degenerate/duplicate faces, orientation,
// the topology errors, components, and every real mesh of the data folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <numbers>
#include <cmath>
#include <set>
#include <string>

#include <Eigen/Geometry>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"

using namespace velum;

namespace {

PolygonMesh polygons(const std::vector<std::array<double, 3>>& pts, std::vector<std::vector<int>> faces) {
  PolygonMesh m;
  m.V.resize(static_cast<int>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) m.V.row(static_cast<int>(i)) << pts[i][0], pts[i][1], pts[i][2];
  m.faces = std::move(faces);
  m.format = "test";
  return m;
}

PolygonMesh from_tri(const TriMesh& t) {
  PolygonMesh m;
  m.V = t.V;
  for (int f = 0; f < t.num_faces(); ++f) m.faces.push_back({t.F(f, 0), t.F(f, 1), t.F(f, 2)});
  return m;
}

/// Message of the InvalidInputError (incl. TopologyError) thrown by make_surface, or "".
std::string clean_error(const PolygonMesh& m, const CleanOptions& o = {}) {
  try {
    make_surface(m, "test-mesh", o);
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

bool has_warning(const Surface& s, const std::string& word) {
  for (const auto& w : s.report.warnings)
    if (w.find(word) != std::string::npos) return true;
  return false;
}

double total_area(const TriMesh& m) { return face_areas(m).sum(); }

/// Sum of face normals times area (twice the vector area).
Vec3 vector_area(const TriMesh& m) {
  Vec3 a = Vec3::Zero();
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 p = m.vertex(m.F(f, 0)), q = m.vertex(m.F(f, 1)), r = m.vertex(m.F(f, 2));
    a += (q - p).cross(r - p);
  }
  return a;
}

}  // namespace

// ------------------------------------------------------------------ triangulation

TEST(Triangulate, ConvexQuadIsAFan) {
  const Surface s = make_surface(polygons({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}}), "quad");
  ASSERT_EQ(s.mesh.num_faces(), 2);
  EXPECT_NEAR(total_area(s.mesh), 2.0, 1e-12);
  EXPECT_GT(vector_area(s.mesh).z(), 0);
  EXPECT_TRUE(has_warning(s, "triangulated 1 polygon"));
  EXPECT_EQ(s.report.input_faces, 1);
}

TEST(Triangulate, NonConvexPolygonByEarClippingKeepsAreaAndOrientation) {
  // An L-shape (area 3) and a star, tilted out of the xy plane and clockwise.
  const std::vector<std::array<double, 3>> L = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  std::vector<std::array<double, 3>> pts;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (const auto& p : L) {
    const Vec3 q = R * Vec3(p[0], p[1], p[2]);
    pts.push_back({q.x(), q.y(), q.z()});
  }
  for (int rev = 0; rev < 2; ++rev) {
    std::vector<int> poly = {0, 1, 2, 3, 4, 5};
    if (rev) std::reverse(poly.begin(), poly.end());
    // Start at corner (2, 0): a fan from there would cover ground outside the L.
    std::rotate(poly.begin(), std::find(poly.begin(), poly.end(), 1), poly.end());
    const Surface s = make_surface(polygons(pts, {poly}), "L");
    ASSERT_EQ(s.mesh.num_faces(), 4);
    EXPECT_NEAR(total_area(s.mesh), 3.0, 1e-12);  // no overlapping triangles
    const Vec3 normal = R * Vec3(0, 0, rev ? -1 : 1);
    EXPECT_NEAR(vector_area(s.mesh).dot(normal), 6.0, 1e-12);  // same orientation as the polygon
    EXPECT_TRUE(has_warning(s, "ear clipping"));
  }
  // A five-pointed star (10 vertices, area known in closed form).
  std::vector<std::array<double, 3>> star;
  std::vector<int> poly;
  const double ro = 1.0, ri = 0.4;
  for (int i = 0; i < 10; ++i) {
    const double a = i * std::numbers::pi / 5, r = i % 2 ? ri : ro;
    star.push_back({r * std::cos(a), r * std::sin(a), 0.01 * (i % 3)});
    poly.push_back(i);
  }
  const Surface st = make_surface(polygons(star, {poly}), "star");
  EXPECT_EQ(st.mesh.num_faces(), 8);
  const double planar_area = 10 * 0.5 * ro * ri * std::sin(std::numbers::pi / 5);
  Vec3 va = vector_area(st.mesh) / 2;
  EXPECT_NEAR(va.z(), planar_area, 1e-9);
  EXPECT_LT(total_area(st.mesh), planar_area * 1.01);
}

// ------------------------------------------------------------------ welding and degenerate faces

TEST(Clean, WeldsExactAndNearDuplicatesOnly) {
  // Two triangles of a unit square stored as a soup: one shared corner copied
  // exactly, the other moved by 1e-9, far under 1e-7 of the diagonal sqrt(2).
  const double eps = 1e-9;
  const PolygonMesh m = polygons({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1 + eps, 0}, {0, 1, 0}, {3, 3, 0}},
                                 {{0, 1, 2}, {3, 4, 5}});
  const Surface s = make_surface(m, "soup");
  EXPECT_EQ(s.mesh.num_vertices(), 4);
  EXPECT_EQ(s.mesh.num_faces(), 2);
  EXPECT_EQ(s.report.merged_vertices, 2);
  EXPECT_EQ(s.report.unreferenced_vertices, 1);
  EXPECT_TRUE(has_warning(s, "welded 2 vertices"));
  EXPECT_TRUE(has_warning(s, "dropped 1 vertex that no face uses"));
  EXPECT_EQ(s.topology.num_edges(), 5);
  EXPECT_EQ(s.topology.num_components, 1);
  // With a tolerance under 1e-9 only the exact copy is welded, and the two
  // faces then touch at a single vertex: refused as a non-manifold vertex.
  CleanOptions tight;
  tight.weld_tolerance = 1e-12;
  const std::string msg = clean_error(m, tight);
  EXPECT_NE(msg.find("1 non-manifold vertex"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vertex 0 at (0, 0, 0)"), std::string::npos) << msg;
  // With both copies moved, nothing is welded: two separate triangles.
  PolygonMesh apart = m;
  apart.V(3, 1) = eps;
  const Surface t = make_surface(apart, "soup", tight);
  EXPECT_EQ(t.report.merged_vertices, 0);
  EXPECT_EQ(t.mesh.num_vertices(), 6);
  EXPECT_EQ(t.topology.num_components, 2);
}

TEST(Clean, WeldingScalesToLargeMeshes) {
  // A soup of 20k triangles (60k vertices) welds back to the grid: hashing, not O(n^2).
  const TriMesh g = make_grid(100, 100);
  PolygonMesh soup;
  soup.V.resize(3 * g.num_faces(), 3);
  for (int f = 0; f < g.num_faces(); ++f) {
    std::vector<int> face;
    for (int k = 0; k < 3; ++k) {
      soup.V.row(3 * f + k) = g.V.row(g.F(f, k));
      face.push_back(3 * f + k);
    }
    soup.faces.push_back(face);
  }
  const Surface s = make_surface(soup, "soup");
  EXPECT_EQ(s.mesh.num_vertices(), g.num_vertices());
  EXPECT_EQ(s.mesh.num_faces(), g.num_faces());
  EXPECT_EQ(s.report.merged_vertices, 3 * g.num_faces() - g.num_vertices());
  EXPECT_EQ(s.topology.boundary_loops.size(), 1u);
}

TEST(Clean, RemovesDegenerateAndDuplicateFaces) {
  // Square (2 triangles) + a repeated-vertex face + a collinear face + a duplicate (reversed).
  const PolygonMesh m = polygons({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}},
                                 {{0, 1, 2}, {0, 2, 3}, {1, 1, 2}, {0, 1, 4}, {2, 1, 0}});
  const Surface s = make_surface(m, "deg");
  EXPECT_EQ(s.mesh.num_faces(), 2);
  EXPECT_EQ(s.report.degenerate_faces, 2);
  EXPECT_EQ(s.report.duplicate_faces, 1);
  EXPECT_TRUE(has_warning(s, "1 with a repeated vertex"));
  EXPECT_TRUE(has_warning(s, "1 of zero or near-zero area"));
  EXPECT_TRUE(has_warning(s, "removed 1 duplicate face"));
  EXPECT_EQ(s.mesh.num_vertices(), 4);  // vertex 4 only belonged to the collinear face
  EXPECT_EQ(s.report.input_vertices, 5);
  EXPECT_EQ(s.report.input_vertices, s.mesh.num_vertices() + s.report.merged_vertices + s.report.unreferenced_vertices);
}

TEST(Clean, NothingLeftIsAnError) {
  const std::string msg = clean_error(polygons({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}, {0, 0, 1}}));
  EXPECT_NE(msg.find("nothing left after cleaning"), std::string::npos) << msg;
  EXPECT_NE(msg.find("test-mesh"), std::string::npos) << msg;
}

TEST(Clean, BasicInputErrors) {
  EXPECT_NE(clean_error(polygons({}, {})).find("empty mesh"), std::string::npos);
  EXPECT_NE(clean_error(polygons({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {})).find("empty mesh"), std::string::npos);
  EXPECT_NE(clean_error(polygons({{0, 0, 0}, {1, NAN, 0}, {0, 1, 0}}, {{0, 1, 2}})).find("vertex 1 has a coordinate that is not finite"),
            std::string::npos);
  EXPECT_NE(clean_error(polygons({{0, 0, 0}, {1, INFINITY, 0}, {0, 1, 0}}, {{0, 1, 2}})).find("not finite"), std::string::npos);
  EXPECT_NE(clean_error(polygons({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}})).find("face 0 has vertex index 3 out of range"),
            std::string::npos);
  EXPECT_NE(clean_error(polygons({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1}})).find("face 0 has 2 vertices"), std::string::npos);
}

// ------------------------------------------------------------------ orientation and topology

TEST(Clean, FlipsTheMinorityOfFaces) {
  TriMesh g = make_grid(6, 5);
  const std::set<int> flipped = {0, 7, 8, 30};
  for (int f : flipped) std::swap(g.F(f, 1), g.F(f, 2));
  const Surface s = make_surface(g, "grid");
  EXPECT_EQ(s.report.flipped_faces, static_cast<int>(flipped.size()));
  EXPECT_TRUE(has_warning(s, "flipped 4 faces"));
  const TriMesh ref = make_grid(6, 5);
  for (int f = 0; f < ref.num_faces(); ++f)  // back to the original orientation, same vertex order
    EXPECT_GT((vector_area(TriMesh{s.mesh.V, s.mesh.F.row(f)}).z()), 0) << "face " << f;
  EXPECT_EQ(s.topology.num_components, 1);
}

TEST(Clean, CleanExampleHasNoWarnings) {
  for (const auto& name : example_names()) {
    const TriMesh m = make_example(name);
    const Surface s = make_surface(m, "example:" + name);
    EXPECT_TRUE(s.report.warnings.empty()) << name << ": " << s.report.warnings.front();
    EXPECT_EQ(s.mesh.num_vertices(), m.num_vertices()) << name;
    EXPECT_EQ((s.mesh.F - m.F).cwiseAbs().maxCoeff(), 0) << name;  // untouched
  }
}

TEST(Clean, NonManifoldEdgeIsRefusedWithPositions) {
  // Three triangles around the edge (0,1).
  const PolygonMesh m = polygons({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  const std::string msg = clean_error(m);
  EXPECT_NE(msg.find("1 non-manifold edge"), std::string::npos) << msg;
  EXPECT_NE(msg.find("edge (0, 1) from (0, 0, 0) to (1, 0, 0) has 3 faces"), std::string::npos) << msg;
  try {
    make_surface(m, "x");
    FAIL();
  } catch (const TopologyError&) {
  }
}

TEST(Clean, NonManifoldVertexIsRefused) {
  // Two triangles touching at vertex 0 only (a bowtie).
  const PolygonMesh bowtie = polygons({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  const std::string msg = clean_error(bowtie);
  EXPECT_NE(msg.find("1 non-manifold vertex"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vertex 0 at (0, 0, 0) joins 2 fans"), std::string::npos) << msg;
  // Two closed tetrahedra sharing a vertex: no boundary, still refused.
  const PolygonMesh tets = polygons({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
                                    {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 5, 4}, {0, 4, 6}, {0, 6, 5}, {4, 5, 6}});
  EXPECT_NE(clean_error(tets).find("1 non-manifold vertex"), std::string::npos);
}

TEST(Clean, MoebiusBandIsNotOrientable) {
  // A band of n quads whose ends are glued with a half twist.
  const int n = 12;
  std::vector<std::array<double, 3>> pts;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    for (int s : {-1, 1}) {
      const double w = 0.3 * s;
      pts.push_back({(1 + w * std::cos(t / 2)) * std::cos(t), (1 + w * std::cos(t / 2)) * std::sin(t), w * std::sin(t / 2)});
    }
  }
  std::vector<std::vector<int>> quads;
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    int c = 2 * ((i + 1) % n) + 1, d = 2 * ((i + 1) % n);
    if (i == n - 1) std::swap(c, d);  // the twist
    quads.push_back({a, d, c, b});
  }
  const std::string msg = clean_error(polygons(pts, quads));
  EXPECT_NE(msg.find("not orientable"), std::string::npos) << msg;
  // Without the twist it is a cylinder: orientable, one component, two loops.
  std::vector<std::vector<int>> ring;
  for (int i = 0; i < n; ++i) ring.push_back({2 * i, 2 * ((i + 1) % n), 2 * ((i + 1) % n) + 1, 2 * i + 1});
  const Surface s = make_surface(polygons(pts, ring), "ring");
  EXPECT_EQ(s.topology.boundary_loops.size(), 2u);
  EXPECT_EQ(s.topology.euler_characteristic(), 0);
}

TEST(Clean, ComponentsAreReportedAndLargestCanBeKept) {
  const TriMesh a = make_grid(4, 4), b = make_grid(2, 2);
  PolygonMesh m = from_tri(a);
  const int off = static_cast<int>(m.V.rows());
  m.V.conservativeResize(off + b.num_vertices(), 3);
  for (int v = 0; v < b.num_vertices(); ++v) m.V.row(off + v) = b.V.row(v) + Eigen::RowVector3d(5, 0, 0);
  for (int f = 0; f < b.num_faces(); ++f) m.faces.push_back({off + b.F(f, 0), off + b.F(f, 1), off + b.F(f, 2)});
  const Surface s = make_surface(m, "two");
  EXPECT_EQ(s.report.components, 2);
  EXPECT_EQ(s.topology.num_components, 2);
  EXPECT_EQ(s.mesh.num_faces(), a.num_faces() + b.num_faces());
  EXPECT_TRUE(has_warning(s, "2 connected components"));
  CleanOptions o;
  o.largest_component = true;
  const Surface l = make_surface(m, "two", o);
  EXPECT_EQ(l.report.components, 2);
  EXPECT_EQ(l.topology.num_components, 1);
  EXPECT_EQ(l.mesh.num_faces(), a.num_faces());
  EXPECT_EQ(l.mesh.num_vertices(), a.num_vertices());
  EXPECT_TRUE(has_warning(l, "kept only the largest of 2"));
}

TEST(SurfaceStats, GridFigures) {
  const Surface s = make_surface(make_grid(4, 2, 4.0, 2.0), "grid");
  const SurfaceStats st = surface_stats(s);
  EXPECT_EQ(st.vertices, 15);
  EXPECT_EQ(st.faces, 16);
  EXPECT_EQ(st.boundary_loops, 1);
  EXPECT_EQ(st.euler_characteristic, 1);
  EXPECT_EQ(st.genus, 0);
  EXPECT_NEAR(st.bbox_diagonal, std::sqrt(20.0), 1e-12);
  EXPECT_NEAR(st.edge_min, 1.0, 1e-12);
  EXPECT_NEAR(st.edge_max, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(st.min_angle_deg, 45.0, 1e-9);
  EXPECT_EQ(st.small_angle_faces, 0);
  const SurfaceStats sphere = surface_stats(make_surface(make_sphere(2), "sphere"));
  EXPECT_EQ(sphere.euler_characteristic, 2);
  EXPECT_EQ(sphere.genus, 0);
  EXPECT_TRUE(sphere.closed);
}

// ------------------------------------------------------------------ the real meshes

namespace {

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

/// Distinct exact positions among the vertices the faces use (independent of the weld code).
int distinct_used_positions(const PolygonMesh& m) {
  std::set<std::array<double, 3>> s;
  for (const auto& f : m.faces)
    for (int i : f) s.insert({m.V(i, 0), m.V(i, 1), m.V(i, 2)});
  return static_cast<int>(s.size());
}

struct Expect {
  const char* file;
  int vertices;  // after cleaning, from SOURCES.md
  int faces;     // triangles: tri + 2 quad + 3 pentagon
  int loops;
  int chi;
};

}  // namespace

class RealMeshClean : public ::testing::TestWithParam<Expect> {};

TEST_P(RealMeshClean, CountsAndTopologyMatchSources) {
  const Expect e = GetParam();
  const PolygonMesh raw = read_mesh(data(e.file));
  const Surface s = make_surface(raw, e.file);
  EXPECT_EQ(s.mesh.num_vertices(), e.vertices);
  EXPECT_EQ(s.mesh.num_vertices(), distinct_used_positions(raw));
  EXPECT_EQ(s.mesh.num_faces(), e.faces);
  EXPECT_EQ(static_cast<int>(s.topology.boundary_loops.size()), e.loops);
  EXPECT_EQ(s.topology.euler_characteristic(), e.chi);
  EXPECT_EQ(s.report.degenerate_faces, 0);
  EXPECT_EQ(s.report.duplicate_faces, 0);
  // The input area is preserved by triangulation (fans of near-planar polygons).
  const SurfaceStats st = surface_stats(s);
  EXPECT_GT(st.min_angle_deg, 0);
  EXPECT_NEAR(st.bbox_diagonal, bbox_diagonal(raw.V), 1e-9 * st.bbox_diagonal);
}

INSTANTIATE_TEST_SUITE_P(
    Data, RealMeshClean,
    ::testing::Values(Expect{"tent.ply", 2569, 4864, 2, 0}, Expect{"british_museum_roof.ply", 1648, 3072, 2, 0},
                      Expect{"station.ply", 2829, 5438, 1, 1}, Expect{"xochimilco.ply", 841, 1480, 1, 1},
                      Expect{"bubble_shell.ply", 1530, 2861, 5, -3}, Expect{"barrel_vault.ply", 8273, 16152, 1, 1},
                      Expect{"aquadom.ply", 4005, 7742, 3, -1}, Expect{"inspired_mesh.obj", 2244, 4288, 1, 1},
                      Expect{"inspired_quads_conjugate.off", 1749, 2 * 1633, 1, 1},
                      Expect{"negshell_anet_quad.obj", 2520, 2 * 2304, 2, 0}, Expect{"hypar_quad.obj", 81, 2 * 64, 1, 1},
                      Expect{"camelhead.off", 11381, 22704, 1, 1}, Expect{"spot.ply", 2930, 5856, 0, 2},
                      Expect{"three_holes.off", 3596, 7200, 0, -4},
                      Expect{"platonic_shelf.obj", 50, 32 + 2 * 6 + 3 * 12, 0, 10},
                      // 51 coincident copies at each of 2 poles (100 duplicates), 3 of them unreferenced.
                      Expect{"sinclastic_pinched.ply", 2131 - 100, 3940, 1, 1},
                      Expect{"stl_box_binary.stl", 8, 12, 0, 2}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(RealMeshClean, NastyMeshesGetTheirErrors) {
  auto error_of = [](const char* f) {
    try {
      load_surface(data(f));
    } catch (const TopologyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string tv = error_of("triple_vierbein.obj");
  EXPECT_NE(tv.find("triple_vierbein.obj: 20 non-manifold edges"), std::string::npos) << tv;
  EXPECT_NE(tv.find("has 3 faces"), std::string::npos) << tv;
  const std::string hg = error_of("hourglass_ico.obj");
  EXPECT_NE(hg.find("hourglass_ico.obj: 1 non-manifold vertex"), std::string::npos) << hg;
  EXPECT_NE(hg.find("vertex 22 at (0, 0, 0)"), std::string::npos) << hg;  // the 23rd OBJ vertex, the touching point
  const std::string mb = error_of("moebius.obj");
  EXPECT_NE(mb.find("moebius.obj: the surface is not orientable"), std::string::npos) << mb;
}

TEST(RealMeshClean, NastyMeshesGetTheirWarnings) {
  const Surface shelf = load_surface(data("platonic_shelf.obj"));
  EXPECT_EQ(shelf.report.components, 5);
  EXPECT_TRUE(has_warning(shelf, "5 connected components"));
  CleanOptions largest;
  largest.largest_component = true;
  const Surface one = load_surface(data("platonic_shelf.obj"), largest);
  EXPECT_EQ(one.topology.num_components, 1);
  EXPECT_EQ(one.topology.euler_characteristic(), 2);
  EXPECT_EQ(one.mesh.num_faces(), 36);  // the dodecahedron: 12 pentagons

  const Surface pinched = load_surface(data("sinclastic_pinched.ply"));
  EXPECT_EQ(pinched.report.merged_vertices, 97);
  EXPECT_EQ(pinched.report.unreferenced_vertices, 3);
  EXPECT_TRUE(has_warning(pinched, "welded 97 vertices"));
  EXPECT_TRUE(has_warning(pinched, "2 points had 8 or more copies each, the largest 50 copies at (-0.255051, 0, 0)"));
  // Each pole ends up as one boundary vertex of valence 51 (a manifold fan of 50 faces).
  for (const double x : {0.255051, -0.255051}) {
    int pole = -1;
    for (int v = 0; v < pinched.mesh.num_vertices(); ++v)
      if (pinched.mesh.vertex(v).isApprox(Vec3(x, 0, 0), 1e-9)) pole = v;
    ASSERT_GE(pole, 0);
    EXPECT_EQ(pinched.topology.neighbors(pole).size(), 51u);
    EXPECT_TRUE(pinched.topology.boundary_vertex[pole]);
  }
  EXPECT_TRUE(has_warning(pinched, "dropped 3 vertices that no face uses"));

  const Surface box = load_surface(data("stl_box_binary.stl"));
  EXPECT_EQ(box.report.merged_vertices, 28);
  EXPECT_NEAR(surface_stats(box).bbox_diagonal, std::sqrt(300.0), 1e-4);
  EXPECT_NEAR(vector_area(box.mesh).norm(), 0, 1e-9);  // closed: the vector area vanishes

  // inspired_mesh: normals point down (-z) but consistently, so nothing is flipped.
  const Surface insp = load_surface(data("inspired_mesh.obj"));
  EXPECT_EQ(insp.report.flipped_faces, 0);
  EXPECT_TRUE(insp.report.warnings.empty());
  EXPECT_LT(vector_area(insp.mesh).z(), 0);
}

TEST(RealMeshClean, AquadomSliversAreKeptAndCounted) {
  const SurfaceStats st = surface_stats(load_surface(data("aquadom.ply")));
  EXPECT_NEAR(st.min_angle_deg, 0.13, 0.005);
  EXPECT_EQ(st.small_angle_faces, 7);
  const SurfaceStats camel = surface_stats(load_surface(data("camelhead.off")));
  EXPECT_EQ(camel.small_angle_faces, 316);
  EXPECT_NEAR(camel.min_angle_deg, 0.55, 0.005);
}
