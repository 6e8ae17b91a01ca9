// detect_symmetry and make_symmetric: generated height fields (even in x, even
// in x and y, asymmetric; symmetric and non-symmetric connectivity; noise),
// the options and errors, and the real meshes of the data folder.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"
#include "velum/mesh/distance.hpp"
#include "velum/mesh/surface.hpp"
#include "velum/mesh/symmetry.hpp"

using namespace velum;

namespace {

std::string data(const std::string& f) { return std::string(VELUM_DATA_DIR) + "/" + f; }

enum class Diagonals {
  Same,       ///< every cell split along the same diagonal: not mirror-symmetric
  MirrorX,    ///< mirror-symmetric about x = 0
  MirrorXY,   ///< mirror-symmetric about x = 0 and y = 0
};

/// The height field z = f(x, y) on an n by n grid of [-1, 1]^2, counter-clockwise
/// seen from +z. jitter moves interior grid lines by up to jitter x spacing
/// (deterministically, not symmetric).
TriMesh height_field(int n, const std::function<double(double, double)>& f, Diagonals diag, double jitter = 0) {
  TriMesh m;
  const double h = 2.0 / n;
  m.V.resize((n + 1) * (n + 1), 3);
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  auto coord = [&](int i, int other) {
    double c = -1 + h * i;
    if (i > 0 && i < n) c += jitter * h * std::sin(1.7 * i + 0.9 * other + 0.3);
    return c;
  };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = coord(i, j), y = coord(j, i);
      m.V.row(id(i, j)) << x, y, f(x, y);
    }
  m.F.resize(2 * n * n, 3);
  int k = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      const double cx = -1 + h * (i + 0.5), cy = -1 + h * (j + 0.5);
      bool rising = true;  // diagonal a-c
      if (diag == Diagonals::MirrorX) rising = cx > 0;
      if (diag == Diagonals::MirrorXY) rising = cx * cy > 0;
      if (rising) {
        m.F.row(k++) << a, b, c;
        m.F.row(k++) << a, c, d;
      } else {
        m.F.row(k++) << a, b, d;
        m.F.row(k++) << b, c, d;
      }
    }
  return m;
}

double even_x(double x, double y) { return 0.4 * (1 - x * x) * (1 - 0.3 * y) + 0.1 * y * y * y + 0.05 * x * x * x * x; }
double even_xy(double x, double y) { return 0.5 * (1 - x * x) * (1 - 0.6 * y * y) + 0.1 * x * x * y * y; }
double asymmetric(double x, double y) { return 0.5 * x * x * x + 0.3 * x * y + 0.25 * y * y * y + 0.2 * x * x * y; }

double total_area(const TriMesh& m) { return face_areas(m).sum(); }

/// Independent check of the maps (the library's check_symmetry_maps is tested against it).
void expect_valid_group(const TriMesh& m, const SymmetryGroup& g) {
  const int nv = m.num_vertices(), nf = m.num_faces();
  for (size_t e = 0; e < g.elements.size(); ++e) {
    const SymmetryElement& el = g.elements[e];
    ASSERT_EQ(static_cast<int>(el.vertex.size()), nv);
    ASSERT_EQ(static_cast<int>(el.face.size()), nf);
    std::vector<int> hit_v(nv, 0), hit_f(nf, 0);
    for (int v = 0; v < nv; ++v) {
      ASSERT_GE(el.vertex[v], 0);
      ASSERT_LT(el.vertex[v], nv);
      ASSERT_EQ(el.vertex[el.vertex[v]], v) << "element " << e << " vertex " << v;
      ++hit_v[el.vertex[v]];
    }
    for (int f = 0; f < nf; ++f) {
      ASSERT_GE(el.face[f], 0);
      ASSERT_LT(el.face[f], nf);
      ASSERT_EQ(el.face[el.face[f]], f);
      ++hit_f[el.face[f]];
      // Corners of f map to the corners of its image, reversed for reflections.
      const int img = el.face[f];
      std::array<int, 3> c{el.vertex[m.F(f, 0)], el.vertex[m.F(f, 1)], el.vertex[m.F(f, 2)]};
      if (el.reflection()) std::swap(c[1], c[2]);
      bool ok = false;
      for (int r = 0; r < 3; ++r)
        ok = ok || (m.F(img, r) == c[0] && m.F(img, (r + 1) % 3) == c[1] && m.F(img, (r + 2) % 3) == c[2]);
      ASSERT_TRUE(ok) << "element " << e << " face " << f;
    }
    EXPECT_EQ(*std::min_element(hit_v.begin(), hit_v.end()), 1);
    EXPECT_EQ(*std::max_element(hit_v.begin(), hit_v.end()), 1);
    EXPECT_EQ(*std::min_element(hit_f.begin(), hit_f.end()), 1);
    EXPECT_EQ(*std::max_element(hit_f.begin(), hit_f.end()), 1);
  }
  EXPECT_EQ(check_symmetry_maps(m, g), "");
}

/// The common checks of a symmetric mesh made from `input`.
void expect_symmetric_copy(const TriMesh& input, const SymmetricMesh& s, double max_distance_rel) {
  const double diag = bbox_diagonal(input.V);
  EXPECT_LT(s.group.asymmetry(s.mesh.V), 1e-9 * diag);
  expect_valid_group(s.mesh, s.group);
  Surface surf;
  ASSERT_NO_THROW(surf = make_surface(s.mesh, "symmetric"));
  EXPECT_EQ(surf.mesh.num_faces(), s.mesh.num_faces());
  const Topology a = build_topology(input), b = build_topology(s.mesh);
  EXPECT_EQ(b.euler_characteristic(), a.euler_characteristic());
  EXPECT_EQ(b.boundary_loops.size(), a.boundary_loops.size());
  EXPECT_EQ(b.num_components, a.num_components);
  EXPECT_NEAR(total_area(s.mesh), total_area(input), 0.01 * total_area(input));
  const double d = two_sided_distance(s.mesh, input).hausdorff / diag;
  EXPECT_LT(d, max_distance_rel);
  if (s.rebuilt) {
    EXPECT_NEAR(s.max_displacement, d, 0.2 * d + 1e-6);
  }
}

bool near_axis(const Vec3& n, const Vec3& axis, double tol) { return (n.cwiseAbs() - axis).norm() < tol; }

}  // namespace

// --- detection on generated meshes --------------------------------------------

TEST(Symmetry, DetectsTheMirrorPlaneOfAnEvenHeightField) {
  const TriMesh m = height_field(20, even_x, Diagonals::MirrorX);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 1u) << d.message;
  ASSERT_EQ(d.distance.size(), 1u);
  EXPECT_TRUE(near_axis(d.planes[0].normal, Vec3::UnitX(), 1e-3)) << d.planes[0].normal.transpose();
  EXPECT_NEAR(d.planes[0].offset, 0, 1e-6);
  EXPECT_LT(d.distance[0], 1e-6);
  EXPECT_NE(d.message.find("mirror plane x"), std::string::npos) << d.message;
  // Every candidate is reported; only the accepted one is flagged.
  int accepted = 0;
  bool has_z = false;
  for (const auto& c : d.candidates) {
    accepted += c.accepted;
    has_z = has_z || c.source == "z";
    if (c.source == "y" || c.source == "z") {
      EXPECT_GT(c.distance, 0.01) << c.source;
    }
  }
  EXPECT_EQ(accepted, 1);
  EXPECT_TRUE(has_z);
}

TEST(Symmetry, AsymmetricSurfaceHasNoPlane) {
  const TriMesh m = height_field(20, asymmetric, Diagonals::Same);
  const SymmetryDetection d = detect_symmetry(m);
  EXPECT_TRUE(d.planes.empty());
  EXPECT_TRUE(d.distance.empty());
  ASSERT_GE(d.candidates.size(), 3u);
  for (const auto& c : d.candidates) {
    EXPECT_FALSE(c.accepted);
    EXPECT_GT(c.distance, 0.02) << c.source;
  }
  EXPECT_EQ(d.message.rfind("no mirror plane within 0.5% of the diagonal; best: ", 0), 0u) << d.message;
}

TEST(Symmetry, NoiseBelowToleranceIsStillDetectedAndSymmetrized) {
  TriMesh m = height_field(20, even_x, Diagonals::MirrorX);
  const double diag = bbox_diagonal(m.V);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int v = 0; v < m.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c) m.V(v, c) += 1e-4 * diag * u(rng);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 1u) << d.message;
  EXPECT_TRUE(near_axis(d.planes[0].normal, Vec3::UnitX(), 1e-3));
  EXPECT_NEAR(d.planes[0].offset, 0, 1e-3);
  EXPECT_GT(d.distance[0], 1e-5);   // the noise is seen...
  EXPECT_LT(d.distance[0], 1e-3);   // ...and is well inside the tolerance
  const SymmetricMesh s = make_symmetric(m, d.planes);
  EXPECT_FALSE(s.rebuilt);
  EXPECT_EQ(s.mesh.num_faces(), m.num_faces());
  EXPECT_GT(s.max_displacement, 1e-6);
  EXPECT_LT(s.max_displacement, 2e-4);  // at most the noise amplitude (x sqrt 3)
  expect_symmetric_copy(m, s, 5e-4);
}

TEST(Symmetry, TwoOrthogonalPlanesAndTheirHalfTurn) {
  const TriMesh m = height_field(16, even_xy, Diagonals::MirrorXY);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 2u) << d.message;
  EXPECT_LT(std::abs(d.planes[0].normal.dot(d.planes[1].normal)), 1e-12);
  const bool xy = near_axis(d.planes[0].normal, Vec3::UnitX(), 1e-3) && near_axis(d.planes[1].normal, Vec3::UnitY(), 1e-3);
  const bool yx = near_axis(d.planes[0].normal, Vec3::UnitY(), 1e-3) && near_axis(d.planes[1].normal, Vec3::UnitX(), 1e-3);
  EXPECT_TRUE(xy || yx);
  EXPECT_LT(d.distance[0], 1e-6);
  EXPECT_LT(d.distance[1], 1e-6);
  EXPECT_NE(d.message.find("two orthogonal mirror planes"), std::string::npos) << d.message;

  const SymmetricMesh s = make_symmetric(m, d.planes);
  EXPECT_FALSE(s.rebuilt);
  ASSERT_EQ(s.group.elements.size(), 3u);
  EXPECT_EQ(s.group.order(), 4);
  EXPECT_TRUE(s.group.elements[0].reflection());
  EXPECT_TRUE(s.group.elements[1].reflection());
  EXPECT_FALSE(s.group.elements[2].reflection());
  EXPECT_LT(s.max_displacement, 1e-12);
  expect_symmetric_copy(m, s, 1e-9);
  // Orbits: 4 off the planes, 2 on one plane, 1 on the axis (the grid has 17 x 17 vertices).
  int size4 = 0, size2 = 0, size1 = 0;
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const auto o = s.group.vertex_orbit(v);
    const Vec3 p = s.mesh.vertex(v);
    const bool on_x = std::abs(p.x()) < 1e-12, on_y = std::abs(p.y()) < 1e-12;
    EXPECT_EQ(static_cast<int>(o.size()), on_x && on_y ? 1 : (on_x || on_y ? 2 : 4)) << v;
    (o.size() == 4 ? size4 : o.size() == 2 ? size2 : size1)++;
  }
  EXPECT_EQ(size4, 16 * 16);
  EXPECT_EQ(size2, 32);
  EXPECT_EQ(size1, 1);
}

TEST(Symmetry, FlatPlateIsNotItsOwnMirrorPlane) {
  // A flat square is at distance 0 from its mirror image in its own plane, but
  // that mirror turns it upside down: only x and y are symmetry planes.
  const TriMesh m = height_field(10, [](double, double) { return 0.0; }, Diagonals::MirrorXY);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 2u) << d.message;
  for (const auto& p : d.planes) EXPECT_LT(std::abs(p.normal.z()), 1e-9);
  bool z_seen = false;
  for (const auto& c : d.candidates)
    if (c.source == "z") {
      z_seen = true;
      EXPECT_LT(c.distance, 1e-9);
      EXPECT_LT(c.orientation_agreement, 0.01);
      EXPECT_FALSE(c.accepted);
    }
  EXPECT_TRUE(z_seen);
}

// --- make_symmetric -------------------------------------------------------------

TEST(Symmetry, KeepsSymmetricConnectivity) {
  const TriMesh m = height_field(20, even_x, Diagonals::MirrorX);
  const SymmetricMesh s = make_symmetric(m, {SymmetryPlane{Vec3::UnitX(), 0}});
  EXPECT_FALSE(s.rebuilt);
  EXPECT_EQ(s.mesh.F, m.F);
  EXPECT_LT(s.max_displacement, 1e-15);
  ASSERT_EQ(s.group.elements.size(), 1u);
  const SymmetryElement& g = s.group.elements[0];
  EXPECT_LT((g.R - Eigen::Vector3d(-1, 1, 1).asDiagonal().toDenseMatrix()).norm(), 1e-15);
  EXPECT_LT(g.t.norm(), 1e-15);
  // Vertex (i, j) maps to (n - i, j).
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i) EXPECT_EQ(g.vertex[j * 21 + i], j * 21 + (20 - i));
  expect_symmetric_copy(m, s, 1e-9);
  // The map check sees broken maps.
  SymmetryGroup broken = s.group;
  std::swap(broken.elements[0].vertex[0], broken.elements[0].vertex[1]);
  EXPECT_NE(check_symmetry_maps(s.mesh, broken), "");
  broken = s.group;
  std::swap(broken.elements[0].face[0], broken.elements[0].face[1]);
  EXPECT_NE(check_symmetry_maps(s.mesh, broken), "");
  broken = s.group;
  broken.planes[0].offset = 0.1;
  EXPECT_NE(check_symmetry_maps(s.mesh, broken), "");
}

TEST(Symmetry, RebuildsWhenTheConnectivityIsNotSymmetric) {
  // n odd: the plane x = 0 cuts through the middle column of cells (vertices
  // at +-h/2, beyond the snap), so the cut makes new vertices.
  for (int n : {21, 20}) {
    SCOPED_TRACE(n);
    const TriMesh m = height_field(n, even_x, Diagonals::Same);
    const SymmetryDetection d = detect_symmetry(m);
    ASSERT_EQ(d.planes.size(), 1u) << d.message;
    EXPECT_TRUE(near_axis(d.planes[0].normal, Vec3::UnitX(), 1e-3));
    const SymmetricMesh s = make_symmetric(m, d.planes);
    EXPECT_TRUE(s.rebuilt);
    EXPECT_GT(s.max_displacement, 0);
    EXPECT_LT(s.max_displacement, 0.01);
    expect_symmetric_copy(m, s, 0.01);
    // The fixed vertices of the reflection are exactly on the plane, the others off it.
    const SymmetryElement& g = s.group.elements[0];
    int fixed = 0;
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      const double sd = std::abs(s.group.planes[0].signed_distance(s.mesh.vertex(v)));
      if (g.vertex[v] == v) {
        ++fixed;
        EXPECT_LT(sd, 1e-14);
      } else {
        EXPECT_GT(sd, 1e-3);
      }
    }
    EXPECT_GE(fixed, n + 1);  // a seam across the grid
  }
}

TEST(Symmetry, RebuildSnapsVerticesNearThePlane) {
  // Jittered grid lines: no vertex has a mirror vertex; vertices near x = 0
  // are snapped onto it instead of leaving slivers.
  const TriMesh m = height_field(20, even_x, Diagonals::MirrorX, 0.3);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 1u) << d.message;
  EXPECT_TRUE(near_axis(d.planes[0].normal, Vec3::UnitX(), 2e-3));
  const SymmetricMesh s = make_symmetric(m, d.planes);
  EXPECT_TRUE(s.rebuilt);
  expect_symmetric_copy(m, s, 0.01);
  EXPECT_GT(min_angle_deg(s.mesh), 1.0);
  SymmetricMeshOptions no_snap;
  no_snap.snap = 0;
  const SymmetricMesh t = make_symmetric(m, d.planes, no_snap);
  expect_symmetric_copy(m, t, 0.01);
  EXPECT_GT(t.mesh.num_faces(), s.mesh.num_faces());
}

TEST(Symmetry, RebuildsWithTwoPlanes) {
  const TriMesh m = height_field(15, even_xy, Diagonals::Same);
  const SymmetryDetection d = detect_symmetry(m);
  ASSERT_EQ(d.planes.size(), 2u) << d.message;
  const SymmetricMesh s = make_symmetric(m, d.planes);
  EXPECT_TRUE(s.rebuilt);
  ASSERT_EQ(s.group.elements.size(), 3u);
  EXPECT_FALSE(s.group.elements[2].reflection());
  expect_symmetric_copy(m, s, 0.01);
  int generic = 0;
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const Vec3 p = s.mesh.vertex(v);
    double sd0 = std::abs(s.group.planes[0].signed_distance(p)), sd1 = std::abs(s.group.planes[1].signed_distance(p));
    if (sd0 > 1e-9 && sd1 > 1e-9) {
      ++generic;
      EXPECT_EQ(s.group.vertex_orbit(v).size(), 4u);
    }
  }
  EXPECT_GT(generic, s.mesh.num_vertices() / 2);
}

// --- options and errors -----------------------------------------------------------

TEST(Symmetry, ModesMeasureButAcceptTheGivenPlanes) {
  const TriMesh m = height_field(12, asymmetric, Diagonals::Same);
  SymmetryOptions o;
  o.mode = SymmetryMode::None;
  SymmetryDetection d = detect_symmetry(m, o);
  EXPECT_TRUE(d.planes.empty());
  EXPECT_TRUE(d.candidates.empty());
  o.mode = SymmetryMode::X;
  d = detect_symmetry(m, o);
  ASSERT_EQ(d.planes.size(), 1u);
  EXPECT_EQ(d.planes[0].normal, Vec3::UnitX());
  EXPECT_GT(d.distance[0], 0.02);  // measured though far from symmetric
  ASSERT_EQ(d.candidates.size(), 1u);
  EXPECT_TRUE(d.candidates[0].accepted);
  o.mode = SymmetryMode::XY;
  d = detect_symmetry(m, o);
  ASSERT_EQ(d.planes.size(), 2u);
  EXPECT_EQ(d.planes[1].normal, Vec3::UnitY());
  o.mode = SymmetryMode::Planes;
  o.planes = {SymmetryPlane{Vec3(0, 3, 0), 0.3}};  // normalized: y = 0.1
  d = detect_symmetry(m, o);
  ASSERT_EQ(d.planes.size(), 1u);
  EXPECT_LT((d.planes[0].normal - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_NEAR(d.planes[0].offset, 0.1, 1e-15);
  EXPECT_EQ(d.candidates[0].source, "user");
  // Slightly non-orthogonal planes are made orthogonal.
  o.planes = {SymmetryPlane{Vec3::UnitX(), 0}, SymmetryPlane{Vec3(0.01, 1, 0), 0}};
  d = detect_symmetry(m, o);
  ASSERT_EQ(d.planes.size(), 2u);
  EXPECT_LT(std::abs(d.planes[0].normal.dot(d.planes[1].normal)), 1e-15);
}

TEST(Symmetry, BadOptionsThrow) {
  const TriMesh m = height_field(6, even_x, Diagonals::MirrorX);
  auto throws = [&](const SymmetryOptions& o) {
    try {
      detect_symmetry(m, o);
    } catch (const InvalidInputError& e) {
      return std::string(e.what()).rfind("detect_symmetry:", 0) == 0;
    }
    return false;
  };
  SymmetryOptions o;
  o.tolerance = 0;
  EXPECT_TRUE(throws(o));
  o = {};
  o.mode = SymmetryMode::Planes;
  EXPECT_TRUE(throws(o));  // no plane
  o.planes.assign(3, SymmetryPlane{});
  EXPECT_TRUE(throws(o));  // three
  o.planes = {SymmetryPlane{Vec3::Zero(), 0}};
  EXPECT_TRUE(throws(o));  // zero normal
  o.planes = {SymmetryPlane{Vec3::UnitX(), 0}, SymmetryPlane{Vec3(1, 1, 0), 0}};
  EXPECT_TRUE(throws(o));  // not orthogonal
  EXPECT_THROW(detect_symmetry(TriMesh{}), InvalidInputError);
  EXPECT_THROW(make_symmetric(m, {SymmetryPlane{Vec3::UnitX(), 0}, SymmetryPlane{Vec3(1, 1, 0), 0}}),
               InvalidInputError);
  SymmetricMeshOptions so;
  so.snap = -1;
  EXPECT_THROW(make_symmetric(m, {SymmetryPlane{}}, so), InvalidInputError);
  // No plane: the mesh as it is.
  const SymmetricMesh none = make_symmetric(m, {});
  EXPECT_TRUE(none.group.empty());
  EXPECT_EQ(none.mesh.V, m.V);
}

TEST(Symmetry, ImpossibleSymmetricMeshesThrowTopologyError) {
  const TriMesh m = height_field(6, even_x, Diagonals::Same);
  auto message = [&](const TriMesh& mesh, const SymmetryPlane& p) {
    try {
      make_symmetric(mesh, {p});
    } catch (const TopologyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Nothing on the positive side of x = 5.
  EXPECT_NE(message(m, SymmetryPlane{Vec3::UnitX(), 5}).find("nothing of the mesh lies on the positive side"),
            std::string::npos);
  // A flat mesh lying in its mirror plane.
  const TriMesh flat = height_field(6, [](double, double) { return 0.0; }, Diagonals::Same);
  EXPECT_NE(message(flat, SymmetryPlane{Vec3::UnitZ(), 0}).find("lies in mirror plane 1"), std::string::npos);
}

// --- real meshes ------------------------------------------------------------------

struct RealCase {
  const char* file;
  std::vector<Vec3> normals;  ///< |normal| of the expected planes, in any order
  double max_distance;        ///< / diagonal
  bool rebuilt;
};

TEST(Symmetry, RealSymmetricRoofs) {
  const double r = std::sqrt(0.5);
  const std::vector<RealCase> cases{
      {"station.ply", {Vec3::UnitX()}, 0.001, true},
      {"british_museum_roof.ply", {Vec3::UnitX(), Vec3::UnitY()}, 0.002, true},
      {"xochimilco.ply", {Vec3::UnitX(), Vec3::UnitY()}, 1e-4, false},
      {"barrel_vault.ply", {Vec3::UnitX(), Vec3::UnitY()}, 1e-4, true},
      {"inspired_mesh.obj", {Vec3::UnitY()}, 0.001, true},
      {"hypar_quad.obj", {Vec3(r, r, 0), Vec3(r, r, 0)}, 1e-9, false},  // the two diagonal planes
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const Surface in = load_surface(data(c.file));
    const SymmetryDetection d = detect_symmetry(in.mesh);
    ASSERT_EQ(d.planes.size(), c.normals.size()) << d.message;
    for (size_t k = 0; k < d.planes.size(); ++k) {
      bool matched = false;
      for (const auto& n : c.normals) matched = matched || near_axis(d.planes[k].normal, n, 2e-3);
      EXPECT_TRUE(matched) << d.planes[k].normal.transpose();
      EXPECT_LT(d.distance[k], c.max_distance);
    }
    const SymmetricMesh s = make_symmetric(in.mesh, d.planes);
    EXPECT_EQ(s.rebuilt, c.rebuilt);
    EXPECT_LE(s.max_displacement, SymmetryOptions{}.tolerance);
    expect_symmetric_copy(in.mesh, s, SymmetryOptions{}.tolerance);
  }
}

TEST(Symmetry, RealAsymmetricShells) {
  for (const char* file : {"tent.ply", "bubble_shell.ply", "negshell_anet_quad.obj", "aquadom.ply",
                           "sinclastic_pinched.ply"}) {
    SCOPED_TRACE(file);
    const Surface in = load_surface(data(file));
    const SymmetryDetection d = detect_symmetry(in.mesh);
    EXPECT_TRUE(d.planes.empty()) << d.message;
    EXPECT_EQ(d.message.rfind("no mirror plane within 0.5% of the diagonal; best: ", 0), 0u) << d.message;
    for (const auto& c : d.candidates) EXPECT_GT(c.distance, 0.02) << c.source;  // 4x the tolerance at least
  }
}
