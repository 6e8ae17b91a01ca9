#include "velum/core/text.hpp"

#include <cstdio>
#include <exception>

namespace velum {

namespace {

// The number the whole of text spells (parse: std::stod or std::stoi), or nothing.
template <class Parse>
auto whole_number(const std::string& text, Parse parse) -> std::optional<decltype(parse(text, nullptr))> {
  size_t used = 0;
  try {
    const auto x = parse(text, &used);
    if (used == 0 || used != text.size()) return std::nullopt;
    return x;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::optional<double> whole_double(const std::string& text) {
  return whole_number(text, [](const std::string& t, size_t* used) { return std::stod(t, used); });
}

std::optional<int> whole_int(const std::string& text) {
  return whole_number(text, [](const std::string& t, size_t* used) { return std::stoi(t, used); });
}

std::string format_double(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace velum
