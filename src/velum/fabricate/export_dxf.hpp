#pragma once
// The DXF export (patterns.dxf) of the nested patterns; the conventions the three
// exporters share are in export.hpp.
#include <string>

#include "velum/fabricate/patterns.hpp"

namespace velum {

/// DXF R2000 through dxflib, coordinates in `patterns.units` ($INSUNITS set):
/// layers CUT, SEW, MARKS, LABELS; one closed LWPOLYLINE per pattern on CUT
/// and on SEW, a LINE per mark, a TEXT per label.
void write_patterns_dxf(const PatternsResult& patterns, const std::string& path);

}  // namespace velum
