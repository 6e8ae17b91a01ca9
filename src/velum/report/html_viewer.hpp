#pragma once
// Internal to report/: the JavaScript and CSS of report.html.
namespace velum::report_detail {

/// The 3D viewer, one minified script (web/report-viewer.js with three.js,
/// bundled by esbuild at build time): reads the JSON in <script
/// id="velum-data">, draws into <canvas id="velum-view"> with WebGL, wires
/// the controls with ids velum-layer-* and velum-color-*.
extern const char* const kViewerJs;

/// The page's style sheet.
extern const char* const kReportCss;

}  // namespace velum::report_detail
