#pragma once
// PNG previews of a design folder (DESIGN.md "Report"): a small software
// renderer (orthographic z-buffer rasterizer, flat/Lambert shading, into an
// RGB buffer) with Cairo for lines, dots, text, legends and the PNG writer.
//
// Each 3D preview shows a fixed three-quarter view fitted to the bounding box
// (left panel, Lambert-shaded) and a top view (right panel, unshaded: a plan,
// so colours read exactly as in the legend):
//   preview-layout.png      patches in patch_color, seams dark, anchors as dots
//                           (ground anchors square, others round), poles and
//                           ropes when given;
//   preview-error.png       per-vertex |membrane - target| in % of the bbox
//                           diagonal, red = 5% (paper Fig. 2);
//   preview-distortion.png  per-triangle edge stretch max |l3D/l2D - 1| of the
//                           flat patterns, red = 1% (paper Fig. 4);
//   preview-smoothness.png  per-triangle extra bend of the membrane over its
//                           reference (max over its edges of the bend between
//                           two faces' normals minus the larger of the
//                           target's and the equilibrium membrane's: the
//                           smoothness rule's reference) as a share of the
//                           edge's crease limit, red = creased by the rule
//                           (physics/smoothness.hpp): pleats and folds show
//                           as red speckle;
//   preview-patterns.png    the flat patterns side by side (or the nested roll).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velum/core/mesh.hpp"
#include "velum/fabricate/patterns.hpp"
#include "velum/pipeline/design.hpp"

namespace velum {

/// An RGB image, row-major from the top-left, each pixel 0x00RRGGBB.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;  ///< width * height
  std::uint32_t at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

struct PreviewOptions {
  /// Size of each PNG in pixels (two panels side by side); both >= 64.
  int width = 1600, height = 800;
  /// Supersampling factor of the rasterized surfaces (1..4): anti-aliased edges.
  int supersample = 2;
  /// Deviation (percent of the bbox diagonal) drawn in full red (paper Fig. 2).
  double error_red_pct = 5.0;
  /// Edge stretch (percent) drawn in full red (paper Fig. 4).
  double distortion_red_pct = 1.0;
  /// Direction the three-quarter view looks from: azimuth around +z from +x
  /// and elevation above the xy plane, degrees. z is up.
  double azimuth_deg = -60.0, elevation_deg = 30.0;
};

/// The polygon where a mirror plane meets the bounding box of m (in order
/// around it; empty when the plane misses the box): how previews draw it.
std::vector<Vec3> plane_section(const TriMesh& m, const SymmetryPlane& plane);

/// The segments (vertex pairs) of r's seam cables (ridge and valley cables),
/// drawn over the seams by the previews and the report's 3D view.
std::vector<std::array<int, 2>> seam_cable_pairs(const DesignResult& r);

/// Optional supports drawn in the layout preview and the 3D view (a later
/// stage computes them). Segments in input units.
struct PreviewSupports {
  std::vector<std::array<Vec3, 2>> poles;  ///< base, top
  std::vector<std::array<Vec3, 2>> ropes;  ///< anchor, pole top
};

/// Pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Where a preview of the given size puts its parts: the two views, the
/// header (title) and the footer (legend). The patterns preview uses `single`
/// (both panels and the gap between them).
struct PreviewFrame {
  PixelRect header, three_quarter, top, single, footer;
};
PreviewFrame preview_frame(const PreviewOptions& options = {});

/// Per-vertex deviation |membrane_i - target_i| in percent of r.bbox_diagonal
/// (#V). Throws InvalidInputError when the two meshes differ in size.
Eigen::VectorXd vertex_deviation_pct(const DesignResult& r);

/// Per-face edge stretch max over the three edges |l3D/l2D - 1| in percent
/// (#F), l3D on r.membrane, l2D on the face's pattern (r.patterns); NaN for a
/// face whose patch has no flat map. Throws InvalidInputError for pattern
/// indices out of range.
Eigen::VectorXd face_stretch_pct(const DesignResult& r);
/// #F extra bend of each membrane triangle over its reference, degrees: max
/// over its interior edges of (bend on the membrane - the larger bend on the
/// target and on r.equilibrium when it has the target's vertices), >= 0.
Eigen::VectorXd face_extra_bend_deg(const DesignResult& r);
/// #F the same as a share of the crease limit: max over the triangle's
/// interior edges of extra bend / max(crease_allowance_deg, crease_ratio x
/// reference) (SmoothnessOptions defaults); > 1 where an edge is creased
/// (anchors' cone points included: the rule exempts them, the map shows them).
Eigen::VectorXd face_crease_share(const DesignResult& r);

/// Colour (0xRRGGBB) of value t in [0, 1] on the error/distortion map: white
/// at 0 through yellow and orange to red at 1 (clamped outside).
std::uint32_t heat_color(double t);

/// The four previews. Throw InvalidInputError for bad options or a result
/// whose arrays do not match (target/membrane sizes, face_patch).
RgbImage render_layout_preview(const DesignResult& r, const PreviewOptions& options = {},
                               const PreviewSupports& supports = {});
RgbImage render_error_preview(const DesignResult& r, const PreviewOptions& options = {});
RgbImage render_distortion_preview(const DesignResult& r, const PreviewOptions& options = {});
RgbImage render_smoothness_preview(const DesignResult& r, const PreviewOptions& options = {});
/// The flat patterns side by side, or, when roll is given, the patterns as
/// nested on the fabric roll (cut lines filled, sewing lines stroked).
RgbImage render_patterns_preview(const DesignResult& r, const PreviewOptions& options = {},
                                 const PatternsResult* roll = nullptr);

/// The legend of render_face_map: a heat bar from 0 to red_value.
struct FaceMapLegend {
  std::string title, caption, stats;
  double red_value = 1, step = 0.5;
  std::string tick_unit = "%";
};
/// Any surface with one colour per face (e.g. heat_color of a value, or a
/// flat colour for a state), its boundary drawn, in the two views of the
/// other previews. Throws InvalidInputError when the sizes differ.
RgbImage render_face_map(const TriMesh& m, const std::vector<std::uint32_t>& face_colors, const FaceMapLegend& legend,
                         const PreviewOptions& options = {});

/// PNG encoding of an image (Cairo's PNG writer). Throws IOError on failure.
std::vector<unsigned char> encode_png(const RgbImage& image);

/// A written preview: file name (no folder) and its PNG bytes.
struct PreviewFile {
  std::string name;
  std::string title;
  std::vector<unsigned char> png;
};

/// Renders the four previews and writes preview-layout.png,
/// preview-error.png, preview-distortion.png and preview-patterns.png into
/// the folder dir (which must exist). Returns them in that order. Throws
/// IOError when a write fails.
std::vector<PreviewFile> write_previews(const std::string& dir, const DesignResult& r,
                                        const PreviewOptions& options = {}, const PreviewSupports& supports = {},
                                        const PatternsResult* roll = nullptr);

/// Writes a preview's PNG into dir under its name; throws IOError when it cannot.
void write_preview_file(const std::string& dir, const PreviewFile& preview);

}  // namespace velum
