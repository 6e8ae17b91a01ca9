// The style sheet of report.html (its 3D view, kViewerJs, is web/report-viewer.js
// bundled with three.js at build time: CMakeLists.txt, cmake/embed_js.cmake).
#include "velum/report/html_viewer.hpp"

namespace velum::report_detail {

const char* const kReportCss = R"CSS(
:root { --fg: #202428; --muted: #60646a; --bg: #f6f7f9; --line: #d4d8de; --card: #ffffff; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--fg); background: var(--bg); }
header { padding: 18px 28px 8px; }
header h1 { margin: 0 0 4px; font-size: 22px; }
header .sub { color: var(--muted); }
main { padding: 0 28px 28px; }
section { background: var(--card); border: 1px solid var(--line); border-radius: 6px; padding: 14px 18px; margin: 14px 0; overflow-x: auto; }
section h2 { margin: 0 0 10px; font-size: 16px; }
table { border-collapse: collapse; }
th, td { padding: 3px 10px; border-bottom: 1px solid var(--line); text-align: right; white-space: nowrap; }
th { background: #eef0f3; white-space: normal; vertical-align: bottom; }
td.l, th.l { text-align: left; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; font-size: 12px; font-weight: 600; }
.ok { background: #d8f2dc; color: #17602a; }
.bad { background: #fbdcdc; color: #8a1c1c; }
.scroll { max-height: 360px; overflow: auto; }
#velum-view { width: 100%; height: 620px; display: block; background: #eceef1; border-radius: 4px; touch-action: none; cursor: grab; }
.controls { display: flex; flex-wrap: wrap; gap: 6px 18px; margin: 8px 0; align-items: center; }
.controls label { user-select: none; }
.legend { display: flex; align-items: center; gap: 8px; color: var(--muted); min-height: 22px; }
.legend .bar { width: 260px; height: 12px; border: 1px solid #888; background: linear-gradient(to right, #ffffff, #ffec96, #fdb450, #f0642d, #d21414); }
figure { margin: 10px 0 18px; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { color: var(--muted); }
.grid2 { display: grid; grid-template-columns: repeat(auto-fit, minmax(320px, 1fr)); gap: 14px; }
footer { color: var(--muted); padding: 0 28px 24px; }
)CSS";


}  // namespace velum::report_detail
