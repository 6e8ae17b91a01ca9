#pragma once
// Exporters of the nested patterns (DESIGN.md "Fabrication", output files
// patterns.svg, patterns.dxf, patterns.pdf). All three are true scale and
// never mirror a pattern (the roll's y axis points up in all of them).
// Contents: the cut line, the sewing (weld) line, the marks (matching notches
// and corner marks) and the labels (patch ids, seam ids with their partner).
// Throw IOError naming the file when it cannot be written.
#include "velum/fabricate/export_dxf.hpp"
#include "velum/fabricate/export_pdf.hpp"
#include "velum/fabricate/export_svg.hpp"
