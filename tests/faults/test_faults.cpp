// Faults through the real binary: output folders that cannot be created, a
// disk that fills up while writing, SIGINT/SIGTERM in the middle of a design
// (with and without --force over an existing folder), too large inputs. Each
// must end with a clear message, a non-zero exit code and no partial output
// (neither the target folder nor a leftover .NAME.tmp-XXXX folder), and an
// existing design folder must come out intact.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "faults/spawn.hpp"

namespace fs = std::filesystem;
using velum_test::leftovers;
using velum_test::listing;
using velum_test::slurp;
using velum_test::run_velum;

namespace {

const fs::path& scratch() {
  static const fs::path d = velum_test::temp_dir("faults");
  return d;
}

// A fresh empty folder under scratch().
fs::path fresh(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A small design that takes a few tenths of a second (Release).
const char* kSmall = "--example dome --resolution 12 -q";

uintmax_t folder_bytes(const fs::path& d, uintmax_t* largest = nullptr) {
  uintmax_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(d))
    if (e.is_regular_file()) {
      total += e.file_size();
      if (largest) *largest = std::max(*largest, e.file_size());
    }
  return total;
}

// Reference output of kSmall (computed once): total and largest file size.
struct Reference {
  uintmax_t total = 0, largest = 0;
  int code = -1;
};
const Reference& reference() {
  static const Reference r = [] {
    Reference ref;
    const fs::path d = fresh("reference");
    const auto run = run_velum(std::string("design ") + kSmall + " -o " + (d / "out").string(), d);
    ref.code = run.code;
    if (run.code == 0) ref.total = folder_bytes(d / "out", &ref.largest);
    return ref;
  }();
  return r;
}

}  // namespace

TEST(Faults, OutputUnderARegularFile) {
  const fs::path d = fresh("under_file");
  std::ofstream(d / "plain.txt") << "a regular file\n";
  const auto r = run_velum(std::string("design ") + kSmall + " -o " + (d / "plain.txt" / "out").string(), d);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("plain.txt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_regular_file(d / "plain.txt"));
  EXPECT_EQ(slurp(d / "plain.txt"), "a regular file\n");
}

TEST(Faults, OutputInProcFs) {
  // /proc accepts no new folders, even for root (tests run as root, so chmod-based tests would not fail).
  const fs::path d = fresh("procfs");
  const auto r = run_velum(std::string("design ") + kSmall + " -o /proc/velum_test_out/x", d);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("/proc/velum_test_out"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/proc/velum_test_out"));
}

TEST(Faults, OutputIsARegularFile) {
  const fs::path d = fresh("is_file");
  std::ofstream(d / "out") << "keep me\n";
  const auto r = run_velum(std::string("design ") + kSmall + " --force -o " + (d / "out").string(), d);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "out"), "keep me\n");
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, FileSizeLimitWhileWriting) {
  // RLIMIT_FSIZE below the largest output file: that write fails with EFBIG
  // (velum ignores SIGXFSZ), as on a full disk.
  const Reference& ref = reference();
  ASSERT_EQ(ref.code, 0);
  ASSERT_GT(ref.largest, 4096u);
  const fs::path d = fresh("fsize");
  const std::string cmd = "prlimit --fsize=" + std::to_string(ref.largest / 2) + " " +
                          velum_test::shell_quote(VELUM_CLI) + " design " + kSmall + " -o " + (d / "out").string() +
                          " 2>" + (d / "err.txt").string() + " </dev/null >/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal (SIGXFSZ not ignored?)";
  const int code = WEXITSTATUS(status);
  const std::string err = slurp(d / "err.txt");
  EXPECT_NE(code, 0) << err;
  EXPECT_NE(code, 1) << "a full disk is not an internal error: " << err;
  EXPECT_NE(err.find("error"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "out")) << "a partial output folder was committed";
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, DiskFullOnTinyTmpfs) {
  // A real ENOSPC: a tmpfs of half the output's size, mounted in a private
  // mount namespace (gone with the process, nothing to unmount).
  const Reference& ref = reference();
  ASSERT_EQ(ref.code, 0);
  const fs::path d = fresh("tmpfs");
  const fs::path mnt = d / "mnt";
  fs::create_directories(mnt);
  const uintmax_t size_k = std::max<uintmax_t>(8, ref.total / 2 / 4096 * 4);
  const std::string script = "mount -t tmpfs -o size=" + std::to_string(size_k) + "k velum_test " + mnt.string() +
                             " || exit 99; " + velum_test::shell_quote(VELUM_CLI) + " design " + kSmall + " -o " +
                             (mnt / "out").string() + " 2>" + (d / "err.txt").string() + " >/dev/null; echo $? >" +
                             (d / "code.txt").string() + "; ls -A " + mnt.string() + " >" + (d / "ls.txt").string();
  const int status =
      std::system(("unshare -m sh -c " + velum_test::shell_quote(script) + " </dev/null 2>/dev/null").c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) GTEST_SKIP() << "cannot mount a tmpfs here (unshare -m)";
  const std::string err = slurp(d / "err.txt");
  EXPECT_NE(std::atoi(slurp(d / "code.txt").c_str()), 0) << err;
  EXPECT_NE(std::atoi(slurp(d / "code.txt").c_str()), 1) << "a full disk is not an internal error: " << err;
  EXPECT_NE(err.find("error"), std::string::npos) << err;
  EXPECT_EQ(slurp(d / "ls.txt"), "") << "partial output on the full disk: " << slurp(d / "ls.txt");
}

namespace {

// Starts `velum design ARGS -o dir/out`, waits until it writes its temporary
// folder and reports progress, sends `sig` (then `sig2` unless 0), and returns
// the exit code; err receives stderr.
int interrupt_design(const fs::path& d, const std::string& extra, int sig, int sig2, std::string& err,
                     bool& finished_first) {
  // dome at resolution 40: a few seconds of work, enough to be caught midway.
  std::vector<std::string> args = {"design", "--example", "dome", "--resolution", "40", "-o", (d / "out").string()};
  if (!extra.empty()) args.push_back(extra);
  auto child = velum_test::spawn(args, d, "design");
  EXPECT_GT(child.pid, 0);
  // In the middle: the temporary folder exists and the field stage has begun.
  const bool started = velum_test::wait_for(
      [&] { return !leftovers(d, "out").empty() && slurp(child.err).find("field") != std::string::npos; }, 60);
  finished_first = !child.running();
  EXPECT_TRUE(started) << slurp(child.err);
  ::kill(child.pid, sig);
  if (sig2) ::kill(child.pid, sig2);
  const int code = child.wait();
  err = slurp(child.err);
  return code;
}

}  // namespace

TEST(Faults, SigintInTheMiddleOfADesign) {
  const fs::path d = fresh("sigint");
  std::string err;
  bool finished = false;
  const int code = interrupt_design(d, "", SIGINT, 0, err, finished);
  ASSERT_FALSE(finished) << "the design ended before the signal";
  EXPECT_EQ(code, 130) << err;
  // The cooperative stop: at the next progress report, through main's handler.
  EXPECT_NE(err.find("velum design: interrupted (SIGINT); no output written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, SigtermInTheMiddleOfADesign) {
  const fs::path d = fresh("sigterm");
  std::string err;
  bool finished = false;
  const int code = interrupt_design(d, "", SIGTERM, 0, err, finished);
  ASSERT_FALSE(finished);
  EXPECT_EQ(code, 143) << err;
  EXPECT_NE(err.find("velum design: interrupted (SIGTERM); no output written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, SecondSignalExitsAtOnceAndCleansUp) {
  const fs::path d = fresh("sigint2");
  std::string err;
  bool finished = false;
  // Two different signals (two of the same kind would merge while pending):
  // the second one finds the first pending stop and exits from the handler.
  const int code = interrupt_design(d, "", SIGINT, SIGTERM, err, finished);
  ASSERT_FALSE(finished);
  EXPECT_TRUE(code == 130 || code == 143) << code << " " << err;
  EXPECT_NE(err.find("velum: interrupted (SIG"), std::string::npos) << "not the immediate exit: " << err;
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(leftovers(d, "out").empty()) << listing(d).size();
}

namespace {

// Starts `velum <args> -o d/out`, sends SIGINT once its stderr shows the
// exact anchor search's progress, and checks that it stops within
// max_seconds (the search's time limit is 60 s or more), exit code 130,
// nothing written.
void interrupt_exact_search(const std::string& tag, std::vector<std::string> args, double max_seconds) {
  const fs::path d = fresh(tag);
  const std::string command = args.front();
  args.push_back("-o");
  args.push_back((d / "out").string());
  auto child = velum_test::spawn(args, d, command);
  ASSERT_GT(child.pid, 0);
  const bool searching =
      velum_test::wait_for([&] { return slurp(child.err).find("exact anchor search") != std::string::npos; }, 90);
  ASSERT_TRUE(searching) << slurp(child.err);
  ASSERT_TRUE(child.running()) << "the search ended before the signal";
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(child.pid, SIGINT);
  const int code = child.wait();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string err = slurp(child.err);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("velum " + command + ": interrupted (SIGINT); no output written"), std::string::npos) << err;
  EXPECT_LT(seconds, max_seconds) << "the signal waited (the search's limit is 60 s)";
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(leftovers(d, "out").empty());
}

}  // namespace

TEST(Faults, SigintStopsTheExactAnchorSearchAtItsNextReport) {
  // The exact search runs up to a minute without a stage boundary; its
  // progress reports (every 2 s) are where a first Ctrl-C stops it. Before
  // them, the command finished its minute and only then said "interrupted".
  interrupt_exact_search(
      "exact", {"membrane", "--example", "wave", "--edges", "cable", "--delta", "0.02", "--paths", "4", "--exact"}, 20);
}

TEST(Faults, SigintStopsADesignsExactAnchorSearchDuringAnLP) {
  // velum design passes its progress on to the anchor searches. Its first
  // layout (one patch, ~300 candidates) gives the exact search dense LPs of
  // 10-20 s. Clp's own SIGINT handler, installed during each LP, used to
  // take the signal (the design ran on and wrote its folder); and without
  // reports from inside the LP (its event handler) the signal would wait
  // for the LP's end. A report is due every 2 s.
  interrupt_exact_search("design-exact", {"design", "--example", "wave", "--exact"}, 10);
}

TEST(Faults, InterruptedForceKeepsTheOldFolder) {
  const fs::path d = fresh("force");
  fs::create_directories(d / "out" / "sub");
  std::ofstream(d / "out" / "design.json") << "{\"old\": true}\n";
  std::ofstream(d / "out" / "sub" / "note.txt") << "old note\n";
  std::string err;
  bool finished = false;
  const int code = interrupt_design(d, "--force", SIGINT, 0, err, finished);
  ASSERT_FALSE(finished);
  EXPECT_EQ(code, 130) << err;
  EXPECT_EQ(slurp(d / "out" / "design.json"), "{\"old\": true}\n");
  EXPECT_EQ(slurp(d / "out" / "sub" / "note.txt"), "old note\n");
  EXPECT_EQ(listing(d / "out").size(), 2u);
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, SignalBeforeAnyOutputExitsAtOnce) {
  // No output folder yet (reading the input): the process stops right away.
  const fs::path d = fresh("early");
  auto child = velum_test::spawn({"design", "--example", "canopy", "--resolution", "300", "-o", (d / "out").string()},
                                 d, "early");
  ASSERT_GT(child.pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(child.pid, SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  const int code = child.wait();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 143) << slurp(child.err);
  EXPECT_LT(s, 30.0);
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(leftovers(d, "out").empty());
}

TEST(Faults, MaxFacesGuard) {
  const fs::path d = fresh("max_faces");
  // hypar at resolution 12 has 2 * 12 * 12 = 288 triangles.
  auto r = run_velum("info --example hypar --resolution 12 --max-faces 100", d);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("288 triangles"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--remesh"), std::string::npos) << r.err;
  r = run_velum("info --example hypar --resolution 12 --max-faces 288", d);
  EXPECT_EQ(r.code, 0) << r.err;
  // With --remesh the limit applies to the remeshed mesh.
  r = run_velum("info --example hypar --resolution 12 --max-faces 100 --remesh 0.2", d);
  EXPECT_EQ(r.code, 0) << r.err;
  // The default (500000) stops a 720000-triangle mesh before any long work.
  r = run_velum("design --example canopy --resolution 600 -q -o " + (d / "out").string(), d);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("--max-faces 500000"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}
