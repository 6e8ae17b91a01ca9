// Readers and writers of mesh/io.hpp: each format on small files written here,
// the error messages, exact round trips, and the raw counts of the real meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <unistd.h>

#include "velum/core/errors.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/io.hpp"

using namespace velum;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("velum_test_io_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = (temp_dir() / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// Message of the InvalidInputError thrown by read_mesh(path), or "" when none.
std::string read_error(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

/// Appends the bytes of x in the given byte order.
template <class T>
void put(std::string& out, T x, bool big) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &x, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// A unit square split into two triangles plus a quad on top: 6 vertices.
const double kPts[6][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 2, 0.5}, {1, 2, 0.25}};

void expect_square_mesh(const PolygonMesh& m) {
  ASSERT_EQ(m.V.rows(), 6);
  for (int v = 0; v < 6; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(m.V(v, c), kPts[v][c]) << "vertex " << v;
  ASSERT_EQ(m.faces.size(), 3u);
  EXPECT_EQ(m.faces[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(m.faces[2], (std::vector<int>{3, 2, 5, 4}));
}

/// The square mesh as binary PLY with mixed property types and an extra element.
std::string binary_ply(bool big) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment test\nelement vertex 6\nproperty double x\nproperty float y\nproperty double z\n"
                  "property int flags\nproperty uchar red\nproperty list uchar short extra\n"
                  "element face 3\nproperty uchar tag\nproperty list uchar uint vertex_indices\nproperty float quality\n"
                  "element material 1\nproperty uchar ambient_red\nproperty list ushort int junk\nend_header\n";
  for (int v = 0; v < 6; ++v) {
    put<double>(s, kPts[v][0], big);
    put<float>(s, static_cast<float>(kPts[v][1]), big);
    put<double>(s, kPts[v][2], big);
    put<int32_t>(s, -v, big);
    put<uint8_t>(s, 200, big);
    put<uint8_t>(s, 2, big);
    put<int16_t>(s, 7, big);
    put<int16_t>(s, -7, big);
  }
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2}, {0, 2, 3}, {3, 2, 5, 4}};
  for (const auto& f : faces) {
    put<uint8_t>(s, 9, big);
    put<uint8_t>(s, static_cast<uint8_t>(f.size()), big);
    for (uint32_t i : f) put<uint32_t>(s, i, big);
    put<float>(s, 0.5f, big);
  }
  put<uint8_t>(s, 1, big);
  put<uint16_t>(s, 2, big);
  put<int32_t>(s, 1, big);
  put<int32_t>(s, 2, big);
  return s;
}

}  // namespace

// ------------------------------------------------------------------ OBJ

TEST(ReadObj, PolygonsNegativeIndicesAndIgnoredLines) {
  const std::string p = write_text("a.obj",
                                   "# comment\nmtllib x.mtl\no thing\ng group1\ns 1\nusemtl red\n"
                                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                   "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                                   "f 1/1/1 2/2/1 3/3/1\n"
                                   "f -4//1 -2//1 -1//1\n"  // 1 3 4
                                   "v 0 2 0.5\r\nv +1 2 2.5e-1 1.0\n"
                                   "s off\nf 4/1 3/2 \\\n 6/3 -2/1\nl 1 2\n");
  const PolygonMesh m = read_mesh(p);
  EXPECT_EQ(m.format, "obj");
  expect_square_mesh(m);
}

TEST(ReadObj, Errors) {
  EXPECT_NE(read_error(write_text("e1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")).find("line 4"), std::string::npos);
  EXPECT_NE(read_error(write_text("e1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")).find("out of range"), std::string::npos);
  EXPECT_NE(read_error(write_text("e2.obj", "v 0 0 0\nv 1 x 0\n")).find("line 2: bad number 'x'"), std::string::npos);
  EXPECT_NE(read_error(write_text("e3.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n")).find("face has 2 vertices"), std::string::npos);
  EXPECT_NE(read_error(write_text("e4.obj", "v 0 0 0\nv 1 nan 0\n")).find("not finite"), std::string::npos);
  EXPECT_NE(read_error(write_text("e5.obj", "v 0 0 0\nv 1 inf 0\n")).find("not finite"), std::string::npos);
  EXPECT_NE(read_error(write_text("e6.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")).find("index 0"), std::string::npos);
  EXPECT_NE(read_error(write_text("e7.obj", "v 0 0 0\nf -2 -1 1\n")).find("before the first vertex"), std::string::npos);
  EXPECT_NE(read_error(write_text("e8.obj", "v 0 0\n")).find("fewer than 3 coordinates"), std::string::npos);
  // The file is named in every message.
  EXPECT_NE(read_error(write_text("e9.obj", "v 0 0\n")).find("e9.obj"), std::string::npos);
}

// ------------------------------------------------------------------ OFF

TEST(ReadOff, WrappedRecordsCommentsAndColours) {
  const std::string p = write_text("a.off",
                                   "OFF\n# a comment\n6 3 0\n"
                                   "0 0 0\n1 0 0 # trailing comment\n1 1 0\n0 1 0\n0 2 0.5\n1 2 0.25\n"
                                   "3 0 1 2 255 0 0\n"   // face colour on the same line
                                   "3 0\n2\n3\n\n"       // wrapped over lines
                                   "4 3\n 2\n5\n4\n");
  expect_square_mesh(read_mesh(p));
  const std::string q = write_text("c.off",
                                   "COFF 6 3 0\n"
                                   "0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n1 1 0 1 1 1 1\n0 1 0 1 1 1 1\n0 2 0.5 1 1 1 1\n1 2 0.25 1 1 1 1\n"
                                   "3 0 1 2\n3 0 2 3\n4 3 2 5 4\n");
  expect_square_mesh(read_mesh(q));
  const std::string n = write_text("n.off",
                                   "NOFF\n6 3 0\n"
                                   "0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n0 2 0.5 0 0 1\n1 2 0.25 0 0 1\n"
                                   "3 0 1 2\n3 0 2 3\n4 3 2 5 4\n");
  expect_square_mesh(read_mesh(n));
}

TEST(ReadOff, Errors) {
  const std::string trunc = read_error(write_text("t.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2\n"));
  EXPECT_NE(trunc.find("truncated"), std::string::npos) << trunc;
  EXPECT_NE(trunc.find("face 1"), std::string::npos) << trunc;
  const std::string range = read_error(write_text("r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 3\n"));
  EXPECT_NE(range.find("line 6"), std::string::npos) << range;
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
  EXPECT_NE(read_error(write_text("h.off", "OFX\n")).find("header"), std::string::npos);
  EXPECT_NE(read_error(write_text("v.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n")).find("vertex 2"), std::string::npos);
  EXPECT_NE(read_error(write_text("b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1e 0\n3 0 1 2\n")).find("bad number"),
            std::string::npos);
  EXPECT_NE(read_error(write_text("s.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n2 0 1\n")).find("at least 3"),
            std::string::npos);
}

// ------------------------------------------------------------------ PLY

TEST(ReadPly, AsciiWithExtraPropertiesAndElements) {
  const std::string p = write_text("a.ply",
                                   "ply\nformat ascii 1.0\ncomment VCGLIB generated\nelement vertex 6\n"
                                   "property float x\nproperty float y\nproperty float z\nproperty int flags\n"
                                   "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
                                   "element face 3\nproperty list uchar int vertex_indices\n"
                                   "element material 1\nproperty uchar ambient_red\nproperty float shininess\nend_header\n"
                                   "0 0 0 0 255 255 255 255\n1 0 0 0 1 2 3 4\n1 1 0 0 1 2 3 4\n0 1 0 0 1 2 3 4\n"
                                   "0 2 0.5 0 1 2 3 4\n1 2 0.25 0 1 2 3 4\n"
                                   "3 0 1 2\n3 0 2 3\n4 3 2 5 4\n"
                                   "12 0.5\n");
  const PolygonMesh m = read_mesh(p);
  EXPECT_EQ(m.format, "ply");
  expect_square_mesh(m);
  // vertex_index (singular) and CRLF line ends.
  const std::string q = write_text("b.ply",
                                   "ply\r\nformat ascii 1.0\r\nelement vertex 6\r\nproperty double x\r\nproperty double y\r\n"
                                   "property double z\r\nelement face 3\r\nproperty list int int vertex_index\r\nend_header\r\n"
                                   "0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n0 2 0.5\r\n1 2 0.25\r\n3 0 1 2\r\n3 0 2 3\r\n4 3 2 5 4\r\n");
  expect_square_mesh(read_mesh(q));
}

TEST(ReadPly, BinaryBothEndians) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    expect_square_mesh(read_mesh(write_text(big ? "be.ply" : "le.ply", binary_ply(big))));
  }
}

TEST(ReadPly, Errors) {
  std::string bin = binary_ply(false);
  bin.resize(bin.size() - 20);  // cuts into the last face
  const std::string trunc = read_error(write_text("t.ply", bin));
  EXPECT_NE(trunc.find("truncated"), std::string::npos) << trunc;
  EXPECT_NE(trunc.find("element 'face' record 2"), std::string::npos) << trunc;

  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string range = read_error(write_text("r.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"));
  EXPECT_NE(range.find("vertex index 7"), std::string::npos) << range;
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
  const std::string nan = read_error(write_text("n.ply", head + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_NE(nan.find("not finite"), std::string::npos) << nan;
  EXPECT_NE(nan.find("element 'vertex' record 1"), std::string::npos) << nan;
  EXPECT_NE(read_error(write_text("a.ply", head + "0 0 0\n1 0 0\n")).find("truncated"), std::string::npos);
  EXPECT_NE(read_error(write_text("b.ply", head + "0 0 0\n1 0 0\n0 1 zz\n3 0 1 2\n")).find("bad number 'zz'"),
            std::string::npos);
  EXPECT_NE(read_error(write_text("c.ply", "ply\nformat ascii 1.0\nelement vertex 3\n")).find("end_header"),
            std::string::npos);
  EXPECT_NE(read_error(write_text("d.ply", head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n")).find("at least 3"), std::string::npos);
}

// ------------------------------------------------------------------ STL

TEST(ReadStl, AsciiAndBinary) {
  const std::string ascii = write_text("a.stl",
                                       "solid test\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
                                       "   vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n"
                                       "   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid test\n");
  const PolygonMesh a = read_mesh(ascii);
  EXPECT_EQ(a.format, "stl");
  ASSERT_EQ(a.V.rows(), 6);  // not welded by the reader
  ASSERT_EQ(a.faces.size(), 2u);
  EXPECT_EQ(a.faces[1], (std::vector<int>{3, 4, 5}));
  EXPECT_DOUBLE_EQ(a.V(5, 1), 1.0);

  // Binary whose 80-byte header starts with "solid" (as many exporters write).
  std::string bin(80, ' ');
  std::memcpy(bin.data(), "solid binary but not ascii", 26);
  put<uint32_t>(bin, 2, false);
  const float tri[2][3][3] = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}};
  for (const auto& t : tri) {
    for (int c = 0; c < 3; ++c) put<float>(bin, c == 2 ? 1.f : 0.f, false);
    for (const auto& v : t)
      for (float x : v) put<float>(bin, x, false);
    put<uint16_t>(bin, 0, false);
  }
  const PolygonMesh b = read_mesh(write_text("b.stl", bin));
  ASSERT_EQ(b.V.rows(), 6);
  ASSERT_EQ(b.faces.size(), 2u);
  for (int v = 0; v < 6; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(b.V(v, c), a.V(v, c));

  std::string cut = bin.substr(0, bin.size() - 10);
  cut[0] = 'x';  // not "solid": must be binary, and it is truncated
  const std::string trunc = read_error(write_text("t.stl", cut));
  EXPECT_NE(trunc.find("truncated"), std::string::npos) << trunc;
  EXPECT_NE(trunc.find("2 triangles"), std::string::npos) << trunc;
  EXPECT_NE(read_error(write_text("s.stl", std::string(40, 'x'))).find("84-byte header"), std::string::npos);
  const std::string unfinished = read_error(write_text("u.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"));
  EXPECT_NE(unfinished.find("truncated"), std::string::npos) << unfinished;
  EXPECT_NE(unfinished.find("line 2"), std::string::npos) << unfinished;
}

// ------------------------------------------------------------------ general

TEST(ReadMesh, UnknownExtensionAndMissingFile) {
  const std::string p = write_text("mesh.xyz", "1 2 3\n");
  const std::string msg = read_error(p);
  EXPECT_NE(msg.find("mesh.xyz"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown mesh format"), std::string::npos) << msg;
  EXPECT_THROW(read_mesh((temp_dir() / "does_not_exist.obj").string()), IOError);
  // Extension is case-insensitive.
  const std::string up = write_text("UP.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(read_mesh(up).faces.size(), 1u);
}

// ------------------------------------------------------------------ writers

namespace {

PolygonMesh as_polygons(const TriMesh& m) {
  PolygonMesh p;
  p.V = m.V;
  for (int f = 0; f < m.num_faces(); ++f) p.faces.push_back({m.F(f, 0), m.F(f, 1), m.F(f, 2)});
  return p;
}

void expect_identical(const TriMesh& m, const PolygonMesh& r) {
  ASSERT_EQ(r.V.rows(), m.V.rows());
  EXPECT_EQ((r.V - m.V).cwiseAbs().maxCoeff(), 0.0);  // bit-exact
  EXPECT_EQ(r.faces, as_polygons(m).faces);
}

TriMesh awkward_mesh() {
  // Values with long decimal expansions, tiny and huge magnitudes.
  TriMesh m = make_disk(3);
  for (int v = 0; v < m.num_vertices(); ++v) {
    m.V(v, 0) = m.V(v, 0) / 3.0 + 1e-17 * v;
    m.V(v, 1) = m.V(v, 1) * std::numbers::pi * 1e6;
    m.V(v, 2) = std::sqrt(2.0) * 1e-9 * v;
  }
  return m;
}

}  // namespace

TEST(WriteMesh, ObjAndPlyRoundTripsAreExact) {
  const TriMesh m = awkward_mesh();
  const std::string obj = (temp_dir() / "rt.obj").string();
  write_obj(obj, m);
  expect_identical(m, read_mesh(obj));
  const std::string ply = (temp_dir() / "rt.ply").string();
  Eigen::MatrixX3i colors(m.num_faces(), 3);
  for (int f = 0; f < m.num_faces(); ++f) colors.row(f) << f % 256, 255 - f % 256, 7;
  write_ply(ply, m, &colors);
  expect_identical(m, read_mesh(ply));
  write_ply(ply, m);
  expect_identical(m, read_mesh(ply));
}

TEST(WriteMesh, ObjGroupsUvAndLines) {
  const TriMesh m = make_grid(2, 1);  // 6 vertices, 4 faces
  Eigen::MatrixX2d uv(m.num_vertices(), 2);
  for (int v = 0; v < m.num_vertices(); ++v) uv.row(v) << m.V(v, 0) * 2, m.V(v, 1) * 2;
  const std::vector<int> groups = {1, 0, 1, 0};
  const std::vector<std::vector<int>> lines = {{0, 1, 2}, {3, 4}};
  ObjWriteOptions o;
  o.uv = &uv;
  o.face_groups = &groups;
  o.lines = &lines;
  const std::string p = (temp_dir() / "groups.obj").string();
  write_obj(p, m, o);
  std::ifstream in(p);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("g patch_0\n"), std::string::npos);
  EXPECT_NE(text.find("g patch_1\n"), std::string::npos);
  EXPECT_NE(text.find("l 1 2 3\n"), std::string::npos);
  EXPECT_NE(text.find("l 4 5\n"), std::string::npos);
  EXPECT_LT(text.find("g patch_0"), text.find("g patch_1"));
  // Faces come back grouped: group 0 (faces 1, 3) then group 1 (faces 0, 2), with v/vt references.
  const PolygonMesh r = read_mesh(p);
  ASSERT_EQ(r.faces.size(), 4u);
  const int order[4] = {1, 3, 0, 2};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(r.faces[i], (std::vector<int>{m.F(order[i], 0), m.F(order[i], 1), m.F(order[i], 2)}));
  const std::string f0 = "f " + std::to_string(m.F(1, 0) + 1) + "/" + std::to_string(m.F(1, 0) + 1) + " ";
  EXPECT_NE(text.find(f0), std::string::npos);

  // Separate uv layout.
  Eigen::MatrixX2d uv2(3, 2);
  uv2 << 0, 0, 1, 0, 0, 1;
  Eigen::MatrixX3i uvf(m.num_faces(), 3);
  for (int f = 0; f < m.num_faces(); ++f) uvf.row(f) << 0, 1, 2;
  ObjWriteOptions o2;
  o2.uv = &uv2;
  o2.uv_faces = &uvf;
  write_obj(p, m, o2);
  std::ifstream in2(p);
  std::string text2((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  EXPECT_NE(text2.find("/3\n"), std::string::npos);
  EXPECT_EQ(read_mesh(p).faces, as_polygons(m).faces);
  // Bad uv_faces are refused.
  uvf(0, 0) = 5;
  EXPECT_THROW(write_obj(p, m, o2), InvalidInputError);
}

TEST(WriteMesh, UnwritablePathThrowsIOError) {
  const TriMesh m = make_grid(1, 1);
  EXPECT_THROW(write_obj((temp_dir() / "no_such_dir" / "x.obj").string(), m), IOError);
  EXPECT_THROW(write_ply((temp_dir() / "no_such_dir" / "x.ply").string(), m), IOError);
}

// ------------------------------------------------------------------ real meshes

struct RawCount {
  const char* file;
  int vertices;  // records in the file (SOURCES.md "V"; raw 3 x triangles for STL)
  int faces;     // records
};

class RealMeshRead : public ::testing::TestWithParam<RawCount> {};

TEST_P(RealMeshRead, CountsMatchSources) {
  const RawCount c = GetParam();
  const PolygonMesh m = read_mesh(std::string(VELUM_DATA_DIR) + "/" + c.file);
  EXPECT_EQ(m.V.rows(), c.vertices);
  EXPECT_EQ(static_cast<int>(m.faces.size()), c.faces);
  for (const auto& f : m.faces) {
    ASSERT_GE(f.size(), 3u);
    for (int i : f) ASSERT_TRUE(i >= 0 && i < m.V.rows());
  }
  EXPECT_TRUE(m.V.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Data, RealMeshRead,
                         ::testing::Values(RawCount{"tent.ply", 2569, 4864}, RawCount{"british_museum_roof.ply", 1648, 3072},
                                           RawCount{"station.ply", 2829, 5438}, RawCount{"xochimilco.ply", 841, 1480},
                                           RawCount{"bubble_shell.ply", 1530, 2861}, RawCount{"barrel_vault.ply", 8273, 16152},
                                           RawCount{"aquadom.ply", 4005, 7742}, RawCount{"inspired_mesh.obj", 2244, 4288},
                                           RawCount{"inspired_quads_conjugate.off", 1749, 1633},
                                           RawCount{"negshell_anet_quad.obj", 2520, 2304}, RawCount{"hypar_quad.obj", 81, 64},
                                           RawCount{"camelhead.off", 11381, 22704}, RawCount{"spot.ply", 2930, 5856},
                                           RawCount{"three_holes.off", 3596, 7200}, RawCount{"moebius.obj", 280, 224},
                                           RawCount{"triple_vierbein.obj", 75, 108}, RawCount{"hourglass_ico.obj", 23, 40},
                                           RawCount{"platonic_shelf.obj", 50, 50}, RawCount{"sinclastic_pinched.ply", 2131, 3940},
                                           RawCount{"stl_box_binary.stl", 36, 12}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(RealMeshRead, PolygonSizesMatchSources) {
  auto sizes = [](const char* file) {
    std::map<size_t, int> h;
    for (const auto& f : read_mesh(std::string(VELUM_DATA_DIR) + "/" + file).faces) ++h[f.size()];
    return h;
  };
  EXPECT_EQ(sizes("inspired_quads_conjugate.off"), (std::map<size_t, int>{{4, 1633}}));
  EXPECT_EQ(sizes("negshell_anet_quad.obj"), (std::map<size_t, int>{{4, 2304}}));
  EXPECT_EQ(sizes("platonic_shelf.obj"), (std::map<size_t, int>{{3, 32}, {4, 6}, {5, 12}}));
  EXPECT_EQ(sizes("moebius.obj"), (std::map<size_t, int>{{4, 224}}));
}
