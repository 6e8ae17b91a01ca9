// report.html in a real headless Chromium (found at configure time; CI must
// have it), driven through the DevTools protocol: the page loads from disk
// with no console error, the 3D canvas renders (the screenshot is not
// uniform), every layer toggle and colouring changes the picture and
// toggling back restores it pixel for pixel, orbiting changes it and a
// double click resets it, and every request the page makes stays in the file
// (the document itself or data: URIs). A deliberately bad page checks that the
// error and request checks do catch what they look for.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <thread>

#include "browser.hpp"
#include "fixture.hpp"

using namespace velum;
using namespace velum::test;

// The deadline holds: a "browser" that never answers fails the call once its
// budget is spent, and its whole process group is gone afterwards.
TEST(ReportHtmlBrowser, AHungBrowserFailsWithinItsBudget) {
  const TempDir dir("velum_test_browser_hang");
  const std::filesystem::path fake = dir.path / "hung-browser.sh", child = dir.path / "child.pid";
  {
    std::ofstream out(fake);
    out << "#!/bin/sh\nsleep 60 &\necho $! > '" << child.string() << "'\nwait\n";
  }
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  const auto start = std::chrono::steady_clock::now();
  std::string what;
  {
    HeadlessChromium browser(fake.string(), std::chrono::seconds(2));
    try {
      browser.call("Target.getTargets", nlohmann::json::object(), "");
    } catch (const std::exception& e) {
      what = e.what();
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(what.find("timed out"), std::string::npos) << what;
  EXPECT_GE(seconds, 1.9);
  EXPECT_LT(seconds, 10.0) << "bounded by the budget, not by the hung process";
  const int pid = std::stoi(read_text(child));
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    // Gone, or a zombie left for an init that does not reap (some containers).
    const std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");
    const size_t paren = stat.rfind(')');
    gone = ::kill(pid, 0) != 0 || (paren != std::string::npos && stat.compare(paren, 3, ") Z") == 0);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(gone) << "the hung browser's child " << pid << " was killed with its group";
}

#ifdef VELUM_CHROMIUM
namespace {

constexpr std::uint32_t kCanvasBackground = 0xECEEF1;  // the viewer's clear colour

/// Requests of a page that go anywhere but the file itself or a data: URI.
std::vector<std::string> outside_requests(const BrowserPage& page, const std::string& file_url) {
  std::vector<std::string> out;
  for (const std::string& u : page.requests())
    if (u != file_url && u.rfind("data:", 0) != 0) out.push_back(u);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "\n  " + x.substr(0, 400);
  return s;
}

/// Share of pixels that differ (1 when the sizes differ).
double changed(const DecodedPng& a, const DecodedPng& b) {
  if (a.width != b.width || a.height != b.height || a.pixels.empty()) return 1.0;
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i];
  return double(n) / a.pixels.size();
}

/// The small design with a pole under each of three anchors and a rope from
/// the anchor to the pole top, so that the "poles & ropes" layer has content.
nlohmann::json doc_with_supports() {
  const DesignResult& r = small_design();
  nlohmann::json doc = small_doc();
  const double zmin = r.target.V.col(2).minCoeff(), d = r.bbox_diagonal;
  nlohmann::json poles = nlohmann::json::array(), ropes = nlohmann::json::array();
  const int n = static_cast<int>(r.anchors.size());
  for (int k = 0; k < 3 && k < n; ++k) {
    const Vec3 a = r.anchors[k * n / 3].position;
    const double foot_z = zmin - 0.1 * d, top = a.z() - foot_z + 0.1 * d;
    poles.push_back({{"foot", {a.x(), a.y(), foot_z}}, {"height", top}});
    ropes.push_back({{"anchor", k * n / 3}, {"pole", k}, {"height", top}});
  }
  doc["supports"] = {{"poles", poles}, {"ropes", ropes}};
  return doc;
}

class ReportPage {
 public:
  ReportPage(BrowserPage& page) : page_(page) {}

  DecodedPng canvas_shot() {
    const nlohmann::json r = page_.eval(
        "(() => { const r = document.getElementById('velum-view').getBoundingClientRect();"
        " return [r.left + scrollX, r.top + scrollY, r.width, r.height]; })()");
    const std::vector<unsigned char> png = base64_decode(page_.screenshot_base64(r[0], r[1], r[2], r[3]));
    if (const char* keep = std::getenv("VELUM_TEST_KEEP_SHOTS")) {  // a folder to look at the pictures in
      std::ofstream out(std::filesystem::path(keep) / ("shot-" + std::to_string(shots_++) + ".png"), std::ios::binary);
      out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    }
    return decode_png_bytes(png);
  }

  int frames() { return std::stoi(page_.eval("document.getElementById('velum-view').dataset.frames || '0'").get<std::string>()); }

  /// Waits two animation frames: a redraw the viewer requested before is done.
  void settle() { page_.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"); }

  /// Clicks the middle of the element with this id like a user; returns whether it is checked after.
  bool click(const std::string& id) {
    const nlohmann::json c = page_.eval("(() => { const e = document.getElementById('" + id +
                                        "'); const r = e.getBoundingClientRect();"
                                        " return [r.left + r.width / 2, r.top + r.height / 2]; })()");
    page_.click(c[0], c[1]);
    settle();
    return page_.eval("document.getElementById('" + id + "').checked").get<bool>();
  }

 private:
  BrowserPage& page_;
  int shots_ = 0;
};

}  // namespace

TEST(ReportHtmlBrowser, RendersOfflineWithoutErrorsAndEveryToggleRedraws) {
  const TempDir dir("velum_test_browser");
  write_report(dir.path.string(), small_design(), doc_with_supports());
  const std::string url = "file://" + (dir.path / "report.html").string();
  HeadlessChromium browser(VELUM_CHROMIUM, std::chrono::seconds(60));
  try {
    // Tall enough that the canvas is inside the viewport: no scrolling, no resize.
    BrowserPage page(browser, 1280, 1200);
    page.load(url);
    ReportPage report(page);
    report.settle();
    EXPECT_TRUE(page.errors().empty()) << joined(page.errors());
    EXPECT_GE(report.frames(), 1) << "the viewer drew";
    // The page fits a 1280 px window: wide tables scroll inside their card.
    const int page_width = page.eval("document.documentElement.scrollWidth").get<int>();
    const int window_width = page.eval("window.innerWidth").get<int>();
    EXPECT_LE(page_width, window_width) << "the page is wider than the window";

    // The canvas renders: many colours, the membrane covers a good part of it.
    const DecodedPng s0 = report.canvas_shot();
    ASSERT_TRUE(s0.ok);
    EXPECT_GE(s0.width, 1000);
    EXPECT_GE(s0.height, 600);
    std::set<std::uint32_t> colours(s0.pixels.begin(), s0.pixels.end());
    size_t background = 0;
    for (std::uint32_t p : s0.pixels) background += p == kCanvasBackground;
    const double covered = 1.0 - double(background) / s0.pixels.size();
    EXPECT_GE(colours.size(), 50u);
    EXPECT_GT(covered, 0.15);
    EXPECT_LT(covered, 0.98);
    // The surface is drawn in the layout's patch colours, shaded: pixels
    // q = lambda * colour with one lambda in the viewer's Lambert range
    // [0.32, 1] for all channels. (A patch may face away from this view.)
    size_t patch_pixels = 0;
    int patches_seen = 0;
    for (int i = 0; i < small_design().summary.patches; ++i) {
      const Eigen::Vector3d c = patch_color(i).cast<double>();
      size_t n = 0;
      for (std::uint32_t p : s0.pixels) {
        const Eigen::Vector3d q((p >> 16) & 255, (p >> 8) & 255, p & 255);
        const double lambda = q.dot(c) / c.dot(c);
        n += lambda >= 0.31 && lambda <= 1.01 && (q - lambda * c).cwiseAbs().maxCoeff() <= 1.5;
      }
      patch_pixels += n;
      patches_seen += n > 100;
    }
    EXPECT_GE(patches_seen, std::min(2, small_design().summary.patches));
    EXPECT_GT(double(patch_pixels), 0.8 * (s0.pixels.size() - background)) << "of the covered pixels";
    // Layers: a toggle changes at least this many pixels (surfaces: a share
    // of the canvas; lines and dots: a few hundred); toggling back restores
    // the picture exactly.
    const double px = 1.0 / s0.pixels.size();
    const std::vector<std::pair<std::string, double>> layers = {
        {"velum-layer-membrane", 0.10},     {"velum-layer-target", 0.02},      {"velum-layer-seams", 200 * px},
        {"velum-layer-boundary", 200 * px}, {"velum-layer-anchors", 500 * px}, {"velum-layer-supports", 300 * px}};
    for (const auto& [id, least] : layers) {
      const int before = report.frames();
      const bool was = page.eval("document.getElementById('" + id + "').checked").get<bool>();
      EXPECT_NE(report.click(id), was) << id;
      EXPECT_GT(report.frames(), before) << id << ": no redraw";
      const double c1 = changed(s0, report.canvas_shot());
      EXPECT_GT(c1, least) << id;
      EXPECT_EQ(report.click(id), was) << id;
      const double c2 = changed(s0, report.canvas_shot());
      EXPECT_EQ(c2, 0.0) << id << ": toggled back";
      std::printf("[ browser  ] %-22s toggled: %.4f of the canvas (%.0f px) changed, back: %.4f\n", id.c_str(), c1,
                  c1 / px, c2);
    }
    // Colourings: each differs from the patches and from the one before; back to patches restores it.
    DecodedPng previous = s0;
    for (const char* id : {"velum-color-error", "velum-color-distortion", "velum-color-plain"}) {
      EXPECT_TRUE(report.click(id)) << id;
      const DecodedPng s = report.canvas_shot();
      const double c0 = changed(s0, s), cp = changed(previous, s);
      EXPECT_GT(c0, 0.10) << id;
      EXPECT_GT(cp, 0.10) << id;
      std::printf("[ browser  ] %-22s %.4f changed vs patches, %.4f vs the previous colouring\n", id, c0, cp);
      previous = s;
    }
    EXPECT_TRUE(report.click("velum-color-patches"));
    EXPECT_EQ(changed(s0, report.canvas_shot()), 0.0) << "back to the patch colours";
    EXPECT_FALSE(page.eval("document.getElementById('velum-legend').textContent").get<std::string>().empty());

    // Orbit with a drag across the canvas; a double click goes home.
    const nlohmann::json r = page.eval(
        "(() => { const r = document.getElementById('velum-view').getBoundingClientRect();"
        " return [r.left + r.width / 2, r.top + r.height / 2]; })()");
    const double cx = r[0], cy = r[1];
    page.drag(cx, cy, cx + 150, cy + 40, 6);
    report.settle();
    const double orbit = changed(s0, report.canvas_shot());
    EXPECT_GT(orbit, 0.10) << "orbiting changes the picture";
    page.click(cx, cy, 2);
    report.settle();
    EXPECT_EQ(changed(s0, report.canvas_shot()), 0.0) << "a double click resets the view";
    std::printf("[ browser  ] orbit drag: %.4f changed; %.1f s of the budget left\n", orbit, browser.seconds_left());

    // Nothing went wrong and nothing left the file, during load and interaction.
    EXPECT_TRUE(page.errors().empty()) << joined(page.errors());
    const std::vector<std::string> requests = page.requests();
    EXPECT_GE(requests.size(), 5u) << "the document and its 4 pictures: the request log works";
    EXPECT_EQ(requests.empty() ? "" : requests.front(), url);
    EXPECT_TRUE(outside_requests(page, url).empty()) << joined(outside_requests(page, url));
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
}

TEST(ReportHtmlBrowser, ChecksCatchErrorsAndRequestsOutsideTheFile) {
  // The same checks on a page that breaks every rule: they must fire.
  const TempDir dir("velum_test_browser_bad");
  const std::filesystem::path file = dir.path / "bad.html";
  {
    std::ofstream out(file);
    out << "<!DOCTYPE html><html><body><img src=\"http://velum-test.invalid/x.png\">"
           "<img src=\"sibling.png\"><script>console.error('velum-test-error'); no_such_function();</script>"
           "</body></html>\n";
  }
  const std::string url = "file://" + file.string();
  HeadlessChromium browser(VELUM_CHROMIUM, std::chrono::seconds(30));
  try {
    BrowserPage page(browser, 800, 600);
    page.load(url);
    const std::string errors = joined(page.errors());
    EXPECT_NE(errors.find("velum-test-error"), std::string::npos) << errors;
    EXPECT_NE(errors.find("no_such_function"), std::string::npos) << errors;
    const std::vector<std::string> outside = outside_requests(page, url);
    const std::set<std::string> got(outside.begin(), outside.end());
    EXPECT_EQ(got.count("http://velum-test.invalid/x.png"), 1u) << joined(outside);
    EXPECT_EQ(got.count("file://" + (dir.path / "sibling.png").string()), 1u) << joined(outside);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
}

#else

// Without chromium these tests do not exist; that is only acceptable outside CI.
TEST(ReportHtmlBrowser, ChromiumWasFoundAtConfigureTime) {
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true")
    FAIL() << "CI=true but CMake did not find chromium: the report.html browser tests did not run";
  GTEST_SKIP() << "chromium not found at configure time: report.html browser tests skipped";
}

#endif
