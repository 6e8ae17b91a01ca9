#pragma once
// Shared by the report tests: one small design (dome, resolution 6: four
// patches, no finalization; a fraction of a second) and one design folder with
// the previews and report.html written once per test program.
#include <cairo.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "velum/examples/shapes.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/report/design_files.hpp"
#include "velum/report/html.hpp"
#include "velum/report/preview.hpp"

namespace velum::test {

inline const DesignParams& small_params() {
  static const DesignParams p = [] {
    DesignParams q;
    q.max_paths = 6;
    q.finalize = false;
    q.threads = 1;
    return q;
  }();
  return p;
}

inline const DesignResult& small_design() {
  static const DesignResult r = design(make_example("dome", 6), small_params());
  return r;
}

inline nlohmann::json small_doc() {
  DesignInput in;
  in.path = "example:dome";
  in.vertices = small_design().target.num_vertices();
  in.faces = small_design().target.num_faces();
  in.bbox_diagonal = small_design().bbox_diagonal;
  return design_json(small_design(), in, small_params(), "test");
}

/// A temporary folder removed at exit.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// The folder with preview-*.png and report.html of small_design().
inline const std::filesystem::path& report_dir() {
  static const TempDir dir("velum_test_report");
  static const bool written = [] {
    write_report(dir.path.string(), small_design(), small_doc());
    return true;
  }();
  (void)written;
  return dir.path;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A PNG read back with Cairo: size, status and 0xRRGGBB pixels.
struct DecodedPng {
  bool ok = false;
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;
  std::uint32_t at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

inline DecodedPng decode_surface(cairo_surface_t* s) {
  DecodedPng d;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(s);
    d.ok = true;
    d.width = cairo_image_surface_get_width(s);
    d.height = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    d.pixels.resize(static_cast<size_t>(d.width) * d.height);
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x)
        d.pixels[static_cast<size_t>(y) * d.width + x] =
            *reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride + 4 * x) & 0xFFFFFF;
  }
  cairo_surface_destroy(s);
  return d;
}

inline DecodedPng decode_png_file(const std::filesystem::path& p) {
  return decode_surface(cairo_image_surface_create_from_png(p.string().c_str()));
}

/// A PNG in memory read back with Cairo.
inline DecodedPng decode_png_bytes(const std::vector<unsigned char>& png) {
  struct Reader {
    const std::vector<unsigned char>* bytes;
    size_t pos = 0;
  } reader{&png};
  auto read = [](void* closure, unsigned char* data, unsigned int length) -> cairo_status_t {
    auto* r = static_cast<Reader*>(closure);
    if (r->pos + length > r->bytes->size()) return CAIRO_STATUS_READ_ERROR;
    std::copy_n(r->bytes->data() + r->pos, length, data);
    r->pos += length;
    return CAIRO_STATUS_SUCCESS;
  };
  return decode_surface(cairo_image_surface_create_from_png_stream(read, &reader));
}

/// Base64 (RFC 4648) back to bytes; stops at the first character outside the alphabet.
inline std::vector<unsigned char> base64_decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  unsigned buf = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) break;
    buf = (buf << 6) | v;
    bits += 6;
    if (bits >= 8) bits -= 8, out.push_back(static_cast<unsigned char>((buf >> bits) & 255));
  }
  return out;
}

inline std::uint32_t rgb_of(const Eigen::Vector3i& c) {
  return (static_cast<std::uint32_t>(c.x()) << 16) | (static_cast<std::uint32_t>(c.y()) << 8) |
         static_cast<std::uint32_t>(c.z());
}

}  // namespace velum::test
