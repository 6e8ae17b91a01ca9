#pragma once
// Small text helpers shared by the writers (SVG patterns, report.html) and
// the parsers of option values (the command line, the Python module).
#include <optional>
#include <string>
#include <string_view>

namespace velum {

/// s with & < > " ' replaced by their XML/HTML character references.
std::string xml_escape(std::string_view s);

/// v printed with a printf format for one double ("%.2f", "%g").
std::string format_double(const char* format, double v);

/// The number the whole of text spells ("1.5", "-2e3"; not "1.5abc", "" or
/// " 1"), or nothing.
std::optional<double> whole_double(const std::string& text);
std::optional<int> whole_int(const std::string& text);

}  // namespace velum
