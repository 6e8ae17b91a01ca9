// Regression corpus of the mesh readers (tests/faults/corpus/, see its README):
// hand-made hostile files and the inputs the fuzzers (fuzz/, scripts/fuzz.sh)
// found. Lives in test_mesh so that the sanitizer build runs it too.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "velum/core/errors.hpp"
#include "velum/mesh/io.hpp"
#include "velum/mesh/surface.hpp"

namespace fs = std::filesystem;

namespace {

fs::path corpus_dir() { return fs::path(__FILE__).parent_path().parent_path() / "faults" / "corpus"; }

std::vector<fs::path> corpus(const std::string& prefix) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(corpus_dir()))
    if (e.is_regular_file() && e.path().filename().string().rfind(prefix, 0) == 0 && e.path().extension() != ".md")
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(FuzzCorpus, GoodFilesLoad) {
  const auto files = corpus("ok_");
  ASSERT_GE(files.size(), 2u) << corpus_dir();
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const velum::Surface s = velum::load_surface(f.string());
    EXPECT_GE(s.mesh.num_faces(), 1);
    EXPECT_TRUE(s.mesh.V.allFinite());
  }
}

TEST(FuzzCorpus, BadFilesAreRejectedWithTheirName) {
  const auto files = corpus("bad_");
  ASSERT_GE(files.size(), 10u) << corpus_dir();
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    try {
      const velum::PolygonMesh raw = velum::read_mesh(f.string());
      velum::make_surface(raw, f.filename().string());
      ADD_FAILURE() << "accepted";
    } catch (const velum::Error& e) {
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
    }
  }
}

TEST(FuzzCorpus, FuzzerFindingsNoLongerCrash) {
  int n = 0;
  for (const auto& f : corpus("crash_")) {
    SCOPED_TRACE(f.filename().string());
    ++n;
    try {
      const velum::PolygonMesh raw = velum::read_mesh(f.string());
      for (const auto& face : raw.faces)
        for (int v : face) ASSERT_TRUE(v >= 0 && v < raw.V.rows());
      velum::make_surface(raw, f.filename().string());
    } catch (const velum::Error&) {
    }
  }
  // The corpus holds the crash_* inputs of every fuzzer finding so far.
  EXPECT_GT(n, 0) << "no crash_* file in tests/faults/corpus: the regression inputs are missing";
}
