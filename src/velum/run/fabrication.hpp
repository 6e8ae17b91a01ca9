#pragma once
// The fabrication outputs of a design (DESIGN.md "Fabrication"), shared by
// `velum design`, `velum patterns` and the Python module: the flat pieces made
// into nested patterns, their summary (design.json "fabrication") and the
// files patterns.svg, patterns.dxf, patterns.pdf and pieces.json (the pieces,
// so patterns can be re-made without recomputing the design).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "velum/fabricate/export_pdf.hpp"
#include "velum/fabricate/patterns.hpp"

namespace velum {

struct FabricationOptions {
  /// Units, scale, allowances, compensation (warp, weft), marks, roll, panels.
  /// `orientation` follows `warp`.
  PatternOptions patterns;
  /// Warp of each pattern: "curvature" (along its patch's principal curvature
  /// direction, the outline's long side where the patch has none: the pieces'
  /// warp_angle), "outline" (the long side of the outline's minimal
  /// rectangle) or "u" (the flattening's +u).
  std::string warp = "curvature";
  double page_length_mm = 2000.0;  ///< roll length per PDF page; > 0
};

/// Throws InvalidInputError naming the bad option (the CLI's flag names).
void validate(const FabricationOptions& o);

struct Fabrication {
  std::vector<PatternPiece> pieces;  ///< as given (pieces.json keeps the curvature's warp)
  PatternsResult patterns;           ///< as nested, drawn in preview-patterns.png
  PdfOptions pdf;
  nlohmann::json summary;            ///< design.json "fabrication"
  std::vector<std::string> notes;    ///< for the user: a wider sheet, patterns split into panels
};

/// Makes the patterns of the pieces. A pattern wider than the roll is split
/// into cloth panels; with patterns.panels = false the sheet is widened until
/// every pattern fits (and a note says so). Throws InvalidInputError when the
/// patterns cannot be made.
Fabrication make_fabrication(const std::vector<PatternPiece>& pieces, const FabricationOptions& o);

/// Writes patterns.svg, patterns.dxf, patterns.pdf and pieces.json into dir.
/// Throws IOError naming the file that cannot be written.
void write_fabrication_files(const std::string& dir, const Fabrication& f);

/// pieces.json (schema 1) and back; pieces_from_json throws InvalidInputError
/// naming `source` when j is not a pieces file.
nlohmann::json pieces_json(const std::vector<PatternPiece>& pieces);
std::vector<PatternPiece> pieces_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace velum
