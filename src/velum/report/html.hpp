#pragma once
// report.html of a design folder (DESIGN.md "Report"): one self-contained
// page that works offline from disk: the Table-1 row, the parameters, the
// per-patch verdicts, the preview pictures (base64 data URIs) and an
// interactive 3D view of the target and the membrane (patch colours, seams,
// anchors, supports; error and distortion colourings; a layer toggle each).
//
// The 3D view is three.js (WebGL: smooth shading, orbit, pan, zoom), the
// same library as the editor's page: web/report-viewer.js bundled with it at
// build time into one minified script that the page carries inline, so it
// fetches nothing.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "velum/pipeline/design.hpp"
#include "velum/report/preview.hpp"

namespace velum {

struct ReportHtmlOptions {
  /// Same colour scales as the previews (percent drawn in full red).
  double error_red_pct = 5.0;
  double distortion_red_pct = 1.0;
  /// Coordinates in the viewer data are rounded to this fraction of the bbox diagonal.
  double coordinate_resolution = 1e-5;
};

/// The viewer's code of an anchor kind (viewer_data "anchor_kind"): 0
/// selected, 1 ground, 2 rigid-edge vertex, 3 mast.
inline int viewer_anchor_kind(AnchorKind k) {
  return k == AnchorKind::Fixed ? 1 : k == AnchorKind::Edge ? 2 : k == AnchorKind::Mast ? 3 : 0;
}

/// The frame of viewer_data's coordinates: centred on the bbox centre of the
/// design's target, divided by its bbox diagonal, rounded to
/// options.coordinate_resolution (the editor's preview draws in it too).
struct ViewerFrame {
  Vec3 centre = Vec3::Zero();
  double diagonal = 1;
  double resolution = 1e-5;
  /// Appends p's three coordinates in the frame to out (a JSON array).
  void append(const Vec3& p, nlohmann::json& out) const;
};
/// Throws InvalidInputError when options.coordinate_resolution is not > 0.
ViewerFrame viewer_frame(const TriMesh& target, const ReportHtmlOptions& options = {});

/// Base64 (RFC 4648, with padding) of bytes.
std::string base64_encode(const std::vector<unsigned char>& bytes);

/// The data the 3D view draws, as one JSON object: coordinates centred on the
/// bbox centre and divided by the bbox diagonal (`center`, `diagonal` give the
/// input units back), flat arrays "target" and "membrane" (#V*3), "faces"
/// (#F*3), "face_patch" (#F), "patch_colors" (#P, "#rrggbb"), "seams" and
/// "boundary" (vertex pairs, 2 per edge), "anchor_positions" (3 per anchor),
/// "anchor_fixed" (0/1), "vertex_error_pct" (#V), "face_stretch_pct" (#F,
/// null without a flat map), "poles"/"ropes" (6 per segment), "summary".
nlohmann::json viewer_data(const DesignResult& r, const ReportHtmlOptions& options = {},
                           const PreviewSupports& supports = {});

/// The whole page as a string. design_doc is design.json (design_json());
/// pictures are embedded in the given order.
std::string report_html(const DesignResult& r, const nlohmann::json& design_doc,
                        const std::vector<PreviewFile>& pictures, const ReportHtmlOptions& options = {},
                        const PreviewSupports& supports = {});

/// Poles and ropes from the "supports" object of design.json (support stage:
/// poles with "foot" and "height", ropes with "anchor" (index into
/// r.anchors), "pole" and "height" above the foot). Malformed entries are
/// skipped; no "supports" gives none.
PreviewSupports supports_from_design_json(const nlohmann::json& design_doc, const DesignResult& r);

/// Writes the previews (write_previews) and report.html into the folder dir
/// (which must exist). When `supports` is empty the poles and ropes of
/// design_doc["supports"] are drawn. Throws IOError when a write fails.
void write_report(const std::string& dir, const DesignResult& r, const nlohmann::json& design_doc,
                  const PreviewOptions& previews = {}, const PreviewSupports& supports = {},
                  const PatternsResult* roll = nullptr, const std::vector<PreviewFile>& extra_pictures = {});

}  // namespace velum
