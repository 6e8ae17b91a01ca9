#pragma once
// Small text helpers shared by the writers (SVG patterns, report.html).
#include <string>
#include <string_view>

namespace velum {

/// s with & < > " ' replaced by their XML/HTML character references.
std::string xml_escape(std::string_view s);

}  // namespace velum
