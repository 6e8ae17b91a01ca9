#pragma once
// Internal to report/: the JavaScript and CSS of report.html.
namespace velum::report_detail {

/// The 3D viewer: reads the JSON in <script id="velum-data">, draws into
/// <canvas id="velum-view"> with its own z-buffer rasterizer (ImageData),
/// wires the controls with ids velum-layer-* and velum-color-*.
extern const char* const kViewerJs;

/// The page's style sheet.
extern const char* const kReportCss;

}  // namespace velum::report_detail
