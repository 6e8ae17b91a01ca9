#pragma once
// Mesh readers and writers (the only file I/O of the library besides the
// exporters of fabricate/ and report/). Formats: OBJ, OFF, PLY (ascii, binary
// little and big endian), STL (ascii and binary).
#include <string>
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

/// A mesh as read from a file: positions and polygons (any size >= 3), not yet
/// triangulated, welded or checked beyond index ranges.
struct PolygonMesh {
  Eigen::MatrixX3d V;                    ///< #V by 3
  std::vector<std::vector<int>> faces;   ///< 0-based vertex indices
  std::string format;                    ///< "obj", "off", "ply", "stl"
};

/// Reads a mesh, choosing the format by the file's extension (case-insensitive)
/// and, for STL, by content. Throws IOError when the file cannot be opened and
/// InvalidInputError naming the file, the line or element and the reason for
/// unknown formats, truncated files, bad numbers, NaN/inf coordinates, and
/// indices out of range.
PolygonMesh read_mesh(const std::string& path);

/// Options of the OBJ writer.
struct ObjWriteOptions {
  /// Optional #V by 2 texture coordinates written as vt (faces then as v/vt).
  const Eigen::MatrixX2d* uv = nullptr;
  /// Optional #F by 3 per-corner indices into uv (when the uv layout differs
  /// from the vertex layout, e.g. patches cut along seams).
  const Eigen::MatrixX3i* uv_faces = nullptr;
  /// Optional #F group id per face: faces are written in groups `g <prefix>K`.
  const std::vector<int>* face_groups = nullptr;
  std::string group_prefix = "patch_";
  /// Polylines written as `l` elements (vertex indices into V).
  const std::vector<std::vector<int>>* lines = nullptr;
};

/// The whole file as bytes; throws IOError naming fn and the file when it is
/// a folder or cannot be opened or read.
std::string read_file(const std::string& path, const char* fn);

/// Writes content to path (replacing it); throws IOError naming fn and the
/// file when it cannot be opened or written (disk full, ...).
void write_file(const std::string& path, const std::string& content, const char* fn);

/// Writes an OBJ file. Throws IOError when writing fails (disk full, ...).
void write_obj(const std::string& path, const TriMesh& m, const ObjWriteOptions& options = {});

/// Writes an ascii PLY file, with per-face RGB colours when given (#F by 3, 0..255).
void write_ply(const std::string& path, const TriMesh& m, const Eigen::MatrixX3i* face_colors = nullptr);

}  // namespace velum
