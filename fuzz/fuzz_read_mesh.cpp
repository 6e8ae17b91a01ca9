// libFuzzer harness of the mesh readers: one binary per format (FUZZ_EXT is
// "obj", "off", "ply" or "stl", set by scripts/fuzz.sh). The input is written
// to a file under /dev/shm (read_mesh takes a path and picks the reader by the
// extension), read, and cleaned with make_surface. The library's typed errors
// (velum::Error: bad input, topology, I/O) are the expected outcome of a
// malformed file; anything else (a crash, a sanitizer report, another
// exception, an allocation beyond -malloc_limit_mb) is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/mesh/io.hpp"
#include "velum/mesh/surface.hpp"

#ifndef FUZZ_EXT
#error "define FUZZ_EXT (obj, off, ply or stl)"
#endif

namespace {

const std::string& scratch_path() {
  static const std::string p = "/dev/shm/velum-fuzz-" + std::to_string(::getpid()) + "." FUZZ_EXT;
  return p;
}

struct RemoveAtExit {
  ~RemoveAtExit() { std::remove(scratch_path().c_str()); }
} remove_at_exit;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = scratch_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const velum::PolygonMesh raw = velum::read_mesh(path);
    // Properties every successful read must have (documented in io.hpp).
    for (const auto& face : raw.faces)
      for (int v : face)
        if (v < 0 || v >= raw.V.rows()) __builtin_trap();  // index out of range slipped through
    if (!raw.V.allFinite()) __builtin_trap();                // NaN/inf slipped through
    const velum::Surface s = velum::make_surface(raw, "fuzz." FUZZ_EXT);
    for (int i = 0; i < s.mesh.F.rows(); ++i)
      for (int k = 0; k < 3; ++k)
        if (s.mesh.F(i, k) < 0 || s.mesh.F(i, k) >= s.mesh.V.rows()) __builtin_trap();
  } catch (const velum::Error&) {
  }
  return 0;
}
