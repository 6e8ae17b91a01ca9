// DXF exporter through dxflib (DEPENDENCIES.md pitfall 8: out() returns an
// owning writer, and every section has to be written by hand).
#include "velum/fabricate/export_dxf.hpp"

#include <dl_dxf.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "velum/core/errors.hpp"

namespace velum {
namespace {

/// $INSUNITS code of a unit.
int insunits(LengthUnit u) {
  switch (u) {
    case LengthUnit::in: return 1;
    case LengthUnit::mm: return 4;
    case LengthUnit::cm: return 5;
    case LengthUnit::m: return 6;
  }
  return 4;
}

}  // namespace

void write_patterns_dxf(const PatternsResult& r, const std::string& path) {
  const double k = 1.0 / millimetres_per(r.units);  // mm -> output units
  DL_Dxf dxf;
  std::unique_ptr<DL_WriterA> dw(dxf.out(path.c_str(), DL_Codes::AC1015));
  if (!dw) throw IOError("write_patterns_dxf: cannot open '" + path + "' for writing");

  dxf.writeHeader(*dw);
  dw->dxfString(9, "$INSUNITS");
  dw->dxfInt(70, insunits(r.units));
  dw->dxfString(9, "$MEASUREMENT");
  dw->dxfInt(70, r.units == LengthUnit::in ? 0 : 1);
  dw->sectionEnd();

  dw->sectionTables();
  dxf.writeVPort(*dw);
  dw->tableLinetypes(3);
  dxf.writeLinetype(*dw, DL_LinetypeData("BYBLOCK", "BYBLOCK", 0, 0, 0.0));
  dxf.writeLinetype(*dw, DL_LinetypeData("BYLAYER", "BYLAYER", 0, 0, 0.0));
  dxf.writeLinetype(*dw, DL_LinetypeData("CONTINUOUS", "Continuous", 0, 0, 0.0));
  dw->tableEnd();
  struct Layer {
    const char* name;
    int color;
  };
  const Layer layers[] = {{"0", DL_Codes::white}, {"CUT", DL_Codes::red}, {"SEW", DL_Codes::blue},
                          {"MARKS", DL_Codes::green}, {"WARP", DL_Codes::magenta}, {"LABELS", DL_Codes::white}};
  dw->tableLayers(static_cast<int>(std::size(layers)));
  for (const Layer& l : layers)
    dxf.writeLayer(*dw, DL_LayerData(l.name, 0), DL_Attributes("", l.color, 100, "CONTINUOUS", 1.0));
  dw->tableEnd();
  dw->tableStyle(1);
  dxf.writeStyle(*dw, DL_StyleData("standard", 0, 0.0, 1.0, 0.0, 0, 2.5, "txt", ""));
  dw->tableEnd();
  dxf.writeView(*dw);
  dxf.writeUcs(*dw);
  dw->tableAppid(1);
  dxf.writeAppid(*dw, "ACAD");
  dw->tableEnd();
  dxf.writeDimStyle(*dw, 1, 1, 1, 1, 1);
  dxf.writeBlockRecord(*dw);
  dw->tableEnd();
  dw->sectionEnd();

  dw->sectionBlocks();
  dxf.writeBlock(*dw, DL_BlockData("*Model_Space", 0, 0.0, 0.0, 0.0));
  dxf.writeEndBlock(*dw, "*Model_Space");
  dxf.writeBlock(*dw, DL_BlockData("*Paper_Space", 0, 0.0, 0.0, 0.0));
  dxf.writeEndBlock(*dw, "*Paper_Space");
  dxf.writeBlock(*dw, DL_BlockData("*Paper_Space0", 0, 0.0, 0.0, 0.0));
  dxf.writeEndBlock(*dw, "*Paper_Space0");
  dw->sectionEnd();

  dw->sectionEntities();
  auto polyline = [&](const std::vector<Vec2>& poly, const char* layer) {
    const DL_Attributes attr(layer, DL_Codes::bylayer, -1, "BYLAYER", 1.0);
    dxf.writePolyline(*dw, DL_PolylineData(static_cast<int>(poly.size()), 0, 0, 1 /* closed */), attr);
    for (const Vec2& p : poly) dxf.writeVertex(*dw, DL_VertexData(k * p.x(), k * p.y(), 0.0, 0.0));
    dxf.writePolylineEnd(*dw);
  };
  for (const Pattern& p : r.patterns) {
    polyline(p.cut, "CUT");
    polyline(p.sew, "SEW");
  }
  const DL_Attributes marks("MARKS", DL_Codes::bylayer, -1, "BYLAYER", 1.0);
  for (const Pattern& p : r.patterns)
    for (const MarkSegment& m : p.marks)
      dxf.writeLine(*dw, DL_LineData(k * m.a.x(), k * m.a.y(), 0.0, k * m.b.x(), k * m.b.y(), 0.0), marks);
  const DL_Attributes warp("WARP", DL_Codes::bylayer, -1, "BYLAYER", 1.0);
  for (const Pattern& p : r.patterns)
    for (const auto& [a, b] : p.warp_arrow)
      dxf.writeLine(*dw, DL_LineData(k * a.x(), k * a.y(), 0.0, k * b.x(), k * b.y(), 0.0), warp);
  const DL_Attributes labels("LABELS", DL_Codes::bylayer, -1, "BYLAYER", 1.0);
  for (const Pattern& p : r.patterns)
    for (const PatternLabel& l : p.labels) {
      const double x = k * l.position.x(), y = k * l.position.y();
      // Centred both ways (justification 1 / 2): the alignment point is used.
      // dxflib takes the angle in radians and writes degrees.
      dxf.writeText(*dw, DL_TextData(x, y, 0.0, x, y, 0.0, k * l.height_mm, 1.0, 0, 1, 2, l.text, "standard", l.angle),
                    labels);
    }
  dw->sectionEnd();

  dxf.writeObjects(*dw);
  dxf.writeObjectsEnd(*dw);
  dw->dxfEOF();
  dw->close();
  if (!std::ifstream(path)) throw IOError("write_patterns_dxf: writing '" + path + "' failed");
}

}  // namespace velum
