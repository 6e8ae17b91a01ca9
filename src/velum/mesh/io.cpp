// Mesh readers (OBJ, OFF, PLY ascii/binary, STL ascii/binary) and writers
// (OBJ, ascii PLY). The readers load the whole file into memory and parse it
// with std::from_chars; every error names the file, the line (text formats)
// or the element and record (binary formats), and the reason.
#include "velum/mesh/io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include "velum/core/errors.hpp"

namespace velum {

namespace {

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

/// Parses a double (optionally with a leading '+'); nullopt when the token is not a number.
std::optional<double> parse_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

std::optional<long long> parse_int(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

/// Whitespace tokenizer over a text buffer that knows the line of each token.
/// '#' starts a comment to the end of the line when `comments` is set.
class Lexer {
public:
  Lexer(std::string_view text, bool comments, size_t start = 0, int line = 1)
      : text_(text), pos_(start), line_(line), comments_(comments) {}

  /// Next token, or an empty view at the end of the text.
  std::string_view next() {
    skip_blank();
    const size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && !(comments_ && text_[pos_] == '#')) ++pos_;
    last_line_ = line_;
    return text_.substr(b, pos_ - b);
  }
  /// Skips what is left of the line of the last token returned.
  void skip_rest_of_line() {
    if (line_ > last_line_) return;  // already past it
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  bool at_end() {
    skip_blank();
    return pos_ >= text_.size();
  }
  int line() const { return last_line_; }
  size_t pos() const { return pos_; }

private:
  void skip_blank() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (is_space(c)) {
        ++pos_;
      } else if (comments_ && c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1, last_line_ = 1;
  bool comments_ = true;
};

struct Reader {
  std::string name;  // file name used in messages
  std::string fmt;   // "OBJ", "OFF", ...
  [[noreturn]] void fail(int line, const std::string& why) const {
    throw InvalidInputError("read_mesh: " + name + ": " + fmt + " line " + std::to_string(line) + ": " + why);
  }
  [[noreturn]] void fail(const std::string& where_why) const {
    throw InvalidInputError("read_mesh: " + name + ": " + fmt + " " + where_why);
  }
};

std::string quote(std::string_view s) {
  if (s.size() > 40) return "'" + std::string(s.substr(0, 40)) + "...'";
  return "'" + std::string(s) + "'";
}

void check_finite(const Reader& r, int line, double x) {
  if (!std::isfinite(x)) r.fail(line, "coordinate " + std::to_string(x) + " is not finite (NaN or infinite)");
}

PolygonMesh to_mesh(const std::vector<std::array<double, 3>>& pts, std::vector<std::vector<int>> faces,
                    const std::string& format) {
  PolygonMesh m;
  m.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i)
    for (int c = 0; c < 3; ++c) m.V(static_cast<Eigen::Index>(i), c) = pts[i][c];
  m.faces = std::move(faces);
  m.format = format;
  return m;
}

// ---------------------------------------------------------------- OBJ

PolygonMesh read_obj(const std::string& text, const Reader& r) {
  std::vector<std::array<double, 3>> pts;
  std::vector<std::vector<int>> faces;
  std::vector<int> face_line;
  size_t pos = 0;
  int line_no = 0;
  std::string joined;
  while (pos < text.size()) {
    // One logical line (joining lines that end in a backslash).
    joined.clear();
    const int first_line = line_no + 1;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string_view l(text.data() + pos, end - pos);
      pos = end + 1;
      ++line_no;
      while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
      if (!l.empty() && l.back() == '\\') {
        l.remove_suffix(1);
        joined.append(l);
        joined.push_back(' ');
        continue;
      }
      joined.append(l);
      break;
    }
    Lexer lex(joined, true, 0, first_line);
    const std::string_view key = lex.next();
    if (key.empty()) continue;
    if (key == "v") {
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        const std::string_view tok = lex.next();
        if (tok.empty()) r.fail(first_line, "vertex has fewer than 3 coordinates");
        auto x = parse_double(tok);
        if (!x) r.fail(first_line, "bad number " + quote(tok) + " in a vertex");
        check_finite(r, first_line, *x);
        p[c] = *x;
      }
      pts.push_back(p);
    } else if (key == "f") {
      std::vector<int> face;
      for (std::string_view tok = lex.next(); !tok.empty(); tok = lex.next()) {
        const std::string_view vi = tok.substr(0, tok.find('/'));
        auto i = parse_int(vi);
        if (!i) r.fail(first_line, "bad vertex index " + quote(tok) + " in a face");
        long long idx = *i;
        if (idx == 0) r.fail(first_line, "vertex index 0 in a face (OBJ indices start at 1)");
        if (idx < 0) {
          idx += static_cast<long long>(pts.size());
          if (idx < 0)
            r.fail(first_line, "relative vertex index " + std::to_string(*i) + " points before the first vertex (only " +
                                   std::to_string(pts.size()) + " vertices so far)");
        } else {
          idx -= 1;
        }
        if (idx > std::numeric_limits<int>::max()) r.fail(first_line, "vertex index " + std::to_string(*i) + " is too large");
        face.push_back(static_cast<int>(idx));
      }
      if (face.size() < 3)
        r.fail(first_line, "face has " + std::to_string(face.size()) + " vertices (at least 3 are needed)");
      faces.push_back(std::move(face));
      face_line.push_back(first_line);
    }
    // vt, vn, vp, l, p, o, g, s, usemtl, mtllib and anything else: ignored.
  }
  for (size_t f = 0; f < faces.size(); ++f)
    for (int i : faces[f])
      if (i >= static_cast<int>(pts.size()))
        r.fail(face_line[f], "vertex index " + std::to_string(i + 1) + " is out of range (the file has " +
                                 std::to_string(pts.size()) + " vertices)");
  return to_mesh(pts, std::move(faces), "obj");
}

// ---------------------------------------------------------------- OFF

PolygonMesh read_off(const std::string& text, const Reader& r) {
  Lexer lex(text, true);
  std::string_view head = lex.next();
  if (head.empty()) r.fail(1, "empty file (expected the OFF header)");
  // Header: [ST][C][N][4][n]OFF, possibly followed by the counts on the same line.
  if (head.size() < 3 || head.substr(head.size() - 3) != "OFF") r.fail(lex.line(), "expected 'OFF' header, found " + quote(head));
  std::string_view prefix = head.substr(0, head.size() - 3);
  bool has_st = false, has_c = false, has_n = false;
  if (prefix.starts_with("ST")) {
    has_st = true;
    prefix.remove_prefix(2);
  }
  if (prefix.starts_with("C")) {
    has_c = true;
    prefix.remove_prefix(1);
  }
  if (prefix.starts_with("N")) {
    has_n = true;
    prefix.remove_prefix(1);
  }
  if (!prefix.empty()) r.fail(lex.line(), "unsupported OFF variant " + quote(head) + " (only 3D OFF, COFF, NOFF, STOFF)");
  (void)has_st;
  (void)has_c;
  (void)has_n;  // extra per-vertex values are skipped with the rest of the line
  auto read_count = [&](const char* what) {
    const std::string_view tok = lex.next();
    if (tok.empty()) r.fail(lex.line(), std::string("file ends before the ") + what + " count (truncated header)");
    auto n = parse_int(tok);
    if (!n || *n < 0 || *n > std::numeric_limits<int>::max())
      r.fail(lex.line(), std::string("bad ") + what + " count " + quote(tok));
    return static_cast<int>(*n);
  };
  const int nv = read_count("vertex");
  const int nf = read_count("face");
  read_count("edge");
  lex.skip_rest_of_line();
  // Every vertex takes >= 6 bytes ("0 0 0\n"), every face >= 8: no huge allocation for a lying header.
  if (6.0 * nv + 8.0 * nf > text.size() + 16.0) r.fail(lex.line(), "header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces, more than the " + std::to_string(text.size()) + " bytes of the file can hold (truncated?)");

  std::vector<std::array<double, 3>> pts(nv);
  for (int v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) {
      const std::string_view tok = lex.next();
      if (tok.empty())
        r.fail(lex.line(), "file ends inside vertex " + std::to_string(v) + " of " + std::to_string(nv) + " (truncated)");
      auto x = parse_double(tok);
      if (!x) r.fail(lex.line(), "bad number " + quote(tok) + " in vertex " + std::to_string(v));
      check_finite(r, lex.line(), *x);
      pts[v][c] = *x;
    }
    lex.skip_rest_of_line();  // normals, colours, texture coordinates
  }
  std::vector<std::vector<int>> faces(nf);
  for (int f = 0; f < nf; ++f) {
    std::string_view tok = lex.next();
    if (tok.empty()) r.fail(lex.line(), "file ends before face " + std::to_string(f) + " of " + std::to_string(nf) + " (truncated)");
    auto n = parse_int(tok);
    if (!n || *n < 0) r.fail(lex.line(), "bad vertex count " + quote(tok) + " of face " + std::to_string(f));
    if (*n < 3) r.fail(lex.line(), "face " + std::to_string(f) + " has " + std::to_string(*n) + " vertices (at least 3 are needed)");
    if (*n > 100000) r.fail(lex.line(), "face " + std::to_string(f) + " claims " + std::to_string(*n) + " vertices");
    faces[f].resize(static_cast<size_t>(*n));
    // The record may wrap over several lines: read exactly n indices, then
    // drop what is left of the line of the last one (optional face colour).
    for (long long k = 0; k < *n; ++k) {
      tok = lex.next();
      if (tok.empty()) r.fail(lex.line(), "file ends inside face " + std::to_string(f) + " (truncated)");
      auto i = parse_int(tok);
      if (!i) r.fail(lex.line(), "bad vertex index " + quote(tok) + " in face " + std::to_string(f));
      if (*i < 0 || *i >= nv)
        r.fail(lex.line(), "vertex index " + std::to_string(*i) + " of face " + std::to_string(f) + " is out of range [0, " +
                               std::to_string(nv) + ")");
      faces[f][k] = static_cast<int>(*i);
    }
    lex.skip_rest_of_line();
  }
  return to_mesh(pts, std::move(faces), "off");
}

// ---------------------------------------------------------------- PLY

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<PlyType> ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::i8;
  if (s == "uchar" || s == "uint8") return PlyType::u8;
  if (s == "short" || s == "int16") return PlyType::i16;
  if (s == "ushort" || s == "uint16") return PlyType::u16;
  if (s == "int" || s == "int32") return PlyType::i32;
  if (s == "uint" || s == "uint32") return PlyType::u32;
  if (s == "float" || s == "float32") return PlyType::f32;
  if (s == "double" || s == "float64") return PlyType::f64;
  return std::nullopt;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8:
    case PlyType::u8: return 1;
    case PlyType::i16:
    case PlyType::u16: return 2;
    case PlyType::i32:
    case PlyType::u32:
    case PlyType::f32: return 4;
    case PlyType::f64: return 8;
  }
  return 0;
}

bool ply_is_integer(PlyType t) { return t != PlyType::f32 && t != PlyType::f64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::f32;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
};

/// Reads binary values with the file's byte order.
class BinaryCursor {
public:
  BinaryCursor(std::string_view data, size_t pos, bool big_endian) : data_(data), pos_(pos), swap_(big_endian != (std::endian::native == std::endian::big)) {}
  bool read(PlyType t, double& out) {
    const size_t n = ply_size(t);
    if (pos_ + n > data_.size()) return false;
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (swap_) std::reverse(b, b + n);
    switch (t) {
      case PlyType::i8: out = static_cast<int8_t>(b[0]); break;
      case PlyType::u8: out = b[0]; break;
      case PlyType::i16: out = load<int16_t>(b); break;
      case PlyType::u16: out = load<uint16_t>(b); break;
      case PlyType::i32: out = load<int32_t>(b); break;
      case PlyType::u32: out = load<uint32_t>(b); break;
      case PlyType::f32: out = load<float>(b); break;
      case PlyType::f64: out = load<double>(b); break;
    }
    return true;
  }
  size_t pos() const { return pos_; }

private:
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::string_view data_;
  size_t pos_;
  bool swap_;
};

enum class PlyFormat { ascii, le, be };

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  size_t data = 0;   ///< offset of the first byte after the header
  int lines = 0;     ///< lines of the header
};

// The header, line by line.
PlyHeader read_ply_header(const std::string& text, const Reader& r) {
  PlyHeader h;
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&]() -> std::optional<std::string_view> {
    if (pos >= text.size()) return std::nullopt;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view l(text.data() + pos, end - pos);
    pos = std::min(end + 1, text.size());
    ++line_no;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  };
  auto first = next_line();
  if (!first || *first != "ply") r.fail(1, "expected 'ply' as the first line");
  bool have_format = false, have_end = false;
  std::vector<PlyElement>& elements = h.elements;
  while (auto l = next_line()) {
    Lexer lex(*l, false, 0, line_no);
    const std::string_view key = lex.next();
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      have_end = true;
      break;
    }
    if (key == "format") {
      const std::string_view f = lex.next();
      if (f == "ascii") h.format = PlyFormat::ascii;
      else if (f == "binary_little_endian") h.format = PlyFormat::le;
      else if (f == "binary_big_endian") h.format = PlyFormat::be;
      else r.fail(line_no, "unknown PLY format " + quote(f));
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(lex.next());
      const std::string_view c = lex.next();
      auto n = parse_int(c);
      if (e.name.empty() || !n || *n < 0) r.fail(line_no, "bad element line (expected 'element NAME COUNT')");
      e.count = *n;
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) r.fail(line_no, "property before any element");
      PlyProperty p;
      std::string_view t = lex.next();
      if (t == "list") {
        p.is_list = true;
        const std::string_view ct = lex.next();
        auto c = ply_type(ct);
        if (!c || !ply_is_integer(*c)) r.fail(line_no, "bad list count type " + quote(ct));
        p.count_type = *c;
        t = lex.next();
      }
      auto ty = ply_type(t);
      if (!ty) r.fail(line_no, "unknown property type " + quote(t));
      p.type = *ty;
      p.name = std::string(lex.next());
      if (p.name.empty()) r.fail(line_no, "property without a name");
      elements.back().props.push_back(std::move(p));
    } else {
      r.fail(line_no, "unexpected header line starting with " + quote(key));
    }
  }
  if (!have_end) r.fail("header has no 'end_header' line (truncated file?)");
  if (!have_format) r.fail("header has no 'format' line");
  h.data = pos;
  h.lines = line_no;
  return h;
}

// Which element and property holds what.
struct PlyLayout {
  int vertex_el = -1, face_el = -1;
  std::array<int, 3> xyz{-1, -1, -1};  ///< the x, y, z properties of the vertex element
  int index_prop = -1;                 ///< the vertex index list of the face element
  int nv = 0;
};

PlyLayout locate_ply_properties(const PlyHeader& h, const std::string& text, const Reader& r) {
  const std::vector<PlyElement>& elements = h.elements;
  PlyLayout L;
  for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
    if (elements[i].name == "vertex" && L.vertex_el < 0) L.vertex_el = i;
    if (elements[i].name == "face" && L.face_el < 0) L.face_el = i;
  }
  if (L.vertex_el < 0) r.fail("has no 'vertex' element");
  if (L.face_el < 0) r.fail("has no 'face' element (a point cloud is not a surface)");
  for (int p = 0; p < static_cast<int>(elements[L.vertex_el].props.size()); ++p) {
    const auto& pr = elements[L.vertex_el].props[p];
    for (int c = 0; c < 3; ++c)
      if (!pr.is_list && pr.name == std::string(1, char('x' + c))) L.xyz[c] = p;
  }
  for (int c = 0; c < 3; ++c)
    if (L.xyz[c] < 0) r.fail("vertex element has no '" + std::string(1, char('x' + c)) + "' property");
  for (int p = 0; p < static_cast<int>(elements[L.face_el].props.size()); ++p) {
    const auto& pr = elements[L.face_el].props[p];
    if (pr.is_list && (pr.name == "vertex_indices" || pr.name == "vertex_index")) L.index_prop = p;
  }
  if (L.index_prop < 0) r.fail("face element has no 'vertex_indices' (or 'vertex_index') list property");
  const PlyElement &ve = elements[L.vertex_el], &fe = elements[L.face_el];
  if (ve.count > std::numeric_limits<int>::max() || fe.count > std::numeric_limits<int>::max())
    r.fail("element counts are too large");
  L.nv = static_cast<int>(ve.count);
  // Every record takes at least its smallest encoding (ascii: one digit and a
  // separator per value; binary: the value sizes, a list at least its length),
  // and at least one byte: a lying header can neither allocate nor loop far
  // beyond the file (a 300-byte file once asked for 2^31 vertices).
  double need = 0;
  for (const PlyElement& e : elements) {
    double rec = 0;
    for (const PlyProperty& pr : e.props)
      rec += h.format == PlyFormat::ascii ? 2.0 : static_cast<double>(ply_size(pr.is_list ? pr.count_type : pr.type));
    need += static_cast<double>(e.count) * std::max(rec, 1.0);
  }
  const size_t left = text.size() - std::min(h.data, text.size());
  if (need > static_cast<double>(left) + 1.0)
    r.fail("element counts in the header (" + std::to_string(ve.count) + " vertices, " + std::to_string(fe.count) +
           " faces) need at least " + std::to_string(static_cast<long long>(need)) + " bytes, more than the " +
           std::to_string(left) + " bytes after the header (truncated file?)");
  return L;
}

std::string ply_record(const PlyElement& e, long long i) {
  return "element '" + e.name + "' record " + std::to_string(i) + " of " + std::to_string(e.count);
}

// The values of an ASCII body: value() reads one, fail() says where (the line).
struct PlyAsciiValues {
  Lexer lex;
  const Reader& r;
  double value(const PlyElement& e, long long i, const PlyProperty& p, PlyType t) {
    const std::string_view tok = lex.next();
    if (tok.empty()) fail("file ends inside " + ply_record(e, i) + " (truncated)");
    auto x = parse_double(tok);
    if (!x) fail("bad number " + quote(tok) + " for property '" + p.name + "' of " + ply_record(e, i));
    if (ply_is_integer(t) && *x != std::floor(*x))
      fail("non-integer value " + quote(tok) + " for integer property '" + p.name + "' of " + ply_record(e, i));
    return *x;
  }
  [[noreturn]] void fail(const std::string& why) const { r.fail(lex.line(), why); }
};

// The values of a binary body: fail() says where (the byte).
struct PlyBinaryValues {
  BinaryCursor cur;
  const Reader& r;
  double value(const PlyElement& e, long long i, const PlyProperty&, PlyType t) {
    double x = 0;
    if (!cur.read(t, x))
      fail("binary data ends inside " + ply_record(e, i) + " (truncated file, byte " + std::to_string(cur.pos()) + ")");
    return x;
  }
  [[noreturn]] void fail(const std::string& why) const { r.fail(why); }
};

// The records of every element, in order: the vertices' x, y, z and the
// faces' index lists kept, the rest read and dropped.
template <class Values>
PolygonMesh read_ply_records(const PlyHeader& h, const PlyLayout& L, Values& in) {
  std::vector<std::array<double, 3>> pts;
  pts.reserve(L.nv);
  std::vector<std::vector<int>> faces;
  faces.reserve(static_cast<size_t>(h.elements[L.face_el].count));
  for (int ei = 0; ei < static_cast<int>(h.elements.size()); ++ei) {
    const PlyElement& e = h.elements[ei];
    for (long long i = 0; i < e.count; ++i) {
      std::array<double, 3> p{};
      std::vector<int> face;
      for (int pi = 0; pi < static_cast<int>(e.props.size()); ++pi) {
        const PlyProperty& pr = e.props[pi];
        if (pr.is_list) {
          const double n = in.value(e, i, pr, pr.count_type);
          if (!(n >= 0 && n < 1e9))
            in.fail("bad list length " + std::to_string(n) + " for '" + pr.name + "' of " + ply_record(e, i));
          const bool indices = ei == L.face_el && pi == L.index_prop;
          for (long long k = 0; k < static_cast<long long>(n); ++k) {
            const double x = in.value(e, i, pr, pr.type);
            if (!indices) continue;
            if (!(x >= 0 && x < L.nv))  // also NaN; no cast of huge values (UB) in the message
              in.fail("vertex index " +
                      (std::fabs(x) < 1e18 ? std::to_string(static_cast<long long>(x)) : std::to_string(x)) + " of " +
                      ply_record(e, i) + " is out of range [0, " + std::to_string(L.nv) + ")");
            face.push_back(static_cast<int>(x));
          }
          if (indices && face.size() < 3)
            in.fail(ply_record(e, i) + " has " + std::to_string(face.size()) + " vertices (at least 3 are needed)");
        } else {
          const double x = in.value(e, i, pr, pr.type);
          if (ei == L.vertex_el)
            for (int c = 0; c < 3; ++c)
              if (pi == L.xyz[c]) {
                if (!std::isfinite(x)) in.fail("coordinate of " + ply_record(e, i) + " is not finite (NaN or infinite)");
                p[c] = x;
              }
        }
      }
      if (ei == L.vertex_el) pts.push_back(p);
      if (ei == L.face_el) faces.push_back(std::move(face));
    }
  }
  return to_mesh(pts, std::move(faces), "ply");
}

PolygonMesh read_ply(const std::string& text, const Reader& r) {
  const PlyHeader h = read_ply_header(text, r);
  const PlyLayout L = locate_ply_properties(h, text, r);
  if (h.format == PlyFormat::ascii) {
    PlyAsciiValues in{Lexer(text, false, h.data, h.lines + 1), r};
    return read_ply_records(h, L, in);
  }
  PlyBinaryValues in{BinaryCursor(text, h.data, h.format == PlyFormat::be), r};
  return read_ply_records(h, L, in);
}

// ---------------------------------------------------------------- STL

uint32_t swap32(uint32_t x) {
  return (x >> 24) | ((x >> 8) & 0xff00u) | ((x << 8) & 0xff0000u) | (x << 24);
}

PolygonMesh read_stl_binary(const std::string& data, const Reader& r) {
  if (data.size() < 84) r.fail("binary file has " + std::to_string(data.size()) + " bytes, less than the 84-byte header (truncated)");
  uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  if constexpr (std::endian::native == std::endian::big) n = swap32(n);
  const unsigned long long need = 84ull + 50ull * n;
  if (data.size() < need)
    r.fail("binary file says " + std::to_string(n) + " triangles, which need " + std::to_string(need) + " bytes, but has " +
           std::to_string(data.size()) + " (truncated)");
  std::vector<std::array<double, 3>> pts;
  pts.reserve(3ull * n);
  std::vector<std::vector<int>> faces;
  faces.reserve(n);
  for (uint32_t t = 0; t < n; ++t) {
    const char* rec = data.data() + 84 + 50ull * t;
    std::vector<int> face;
    for (int k = 0; k < 3; ++k) {
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        uint32_t bits;
        std::memcpy(&bits, rec + 12 + 12 * k + 4 * c, 4);
        if constexpr (std::endian::native == std::endian::big) bits = swap32(bits);
        const float x = std::bit_cast<float>(bits);
        if (!std::isfinite(x)) r.fail("triangle " + std::to_string(t) + " has a coordinate that is not finite (NaN or infinite)");
        p[c] = x;
      }
      face.push_back(static_cast<int>(pts.size()));
      pts.push_back(p);
    }
    faces.push_back(std::move(face));
  }
  return to_mesh(pts, std::move(faces), "stl");
}

PolygonMesh read_stl_ascii(const std::string& text, const Reader& r) {
  Lexer lex(text, false);
  std::vector<std::array<double, 3>> pts;
  std::vector<std::vector<int>> faces;
  std::vector<int> loop;
  int facet_line = 0;
  bool in_facet = false;
  for (std::string_view tok = lex.next(); !tok.empty(); tok = lex.next()) {
    if (tok == "facet") {
      if (in_facet) r.fail(lex.line(), "'facet' inside another facet (missing 'endfacet')");
      in_facet = true;
      facet_line = lex.line();
      loop.clear();
      lex.skip_rest_of_line();  // normal
    } else if (tok == "vertex") {
      if (!in_facet) r.fail(lex.line(), "'vertex' outside a facet");
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        const std::string_view v = lex.next();
        if (v.empty()) r.fail(lex.line(), "file ends inside a vertex (truncated)");
        auto x = parse_double(v);
        if (!x) r.fail(lex.line(), "bad number " + quote(v) + " in a vertex");
        check_finite(r, lex.line(), *x);
        p[c] = *x;
      }
      loop.push_back(static_cast<int>(pts.size()));
      pts.push_back(p);
    } else if (tok == "endfacet") {
      if (!in_facet) r.fail(lex.line(), "'endfacet' without 'facet'");
      if (loop.size() < 3)
        r.fail(facet_line, "facet has " + std::to_string(loop.size()) + " vertices (at least 3 are needed)");
      faces.push_back(loop);
      in_facet = false;
    }
    // solid, outer, loop, endloop, endsolid and names: ignored.
  }
  if (in_facet) r.fail(facet_line, "file ends inside the facet that starts here (truncated)");
  return to_mesh(pts, std::move(faces), "stl");
}

PolygonMesh read_stl(const std::string& data, Reader& r) {
  // Binary when the size matches the triangle count, even if the header starts with "solid".
  if (data.size() >= 84) {
    uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big) n = swap32(n);
    if (data.size() == 84ull + 50ull * n) {
      r.fmt = "STL (binary)";
      return read_stl_binary(data, r);
    }
  }
  size_t b = 0;
  while (b < data.size() && is_space(data[b])) ++b;
  if (data.compare(b, 5, "solid") == 0) {
    r.fmt = "STL (ascii)";
    return read_stl_ascii(data, r);
  }
  r.fmt = "STL (binary)";
  return read_stl_binary(data, r);  // throws the size mismatch
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// ---------------------------------------------------------------- writing helpers

/// Shortest text that reads back as the same double.
void put_double(std::string& out, double x) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), x);
  (void)ec;
  out.append(buf, p);
}

void put_int(std::string& out, long long x) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), x);
  (void)ec;
  out.append(buf, p);
}

}  // namespace

std::string read_file(const std::string& path, const char* fn) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IOError(std::string(fn) + ": cannot read " + path + ": it is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IOError(std::string(fn) + ": cannot open " + path + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IOError(std::string(fn) + ": error while reading " + path);
  return std::move(ss).str();
}

void write_file(const std::string& path, const std::string& content, const char* fn) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IOError(std::string(fn) + ": cannot open " + path + " for writing: " + std::strerror(errno));
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw IOError(std::string(fn) + ": writing " + path + " failed (disk full?)");
}

PolygonMesh read_mesh(const std::string& path) {
  Reader r;
  r.name = file_name(path);
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    throw InvalidInputError("read_mesh: " + r.name + ": unknown mesh format '" + ext +
                            "' (expected .obj, .off, .ply or .stl)");
  const std::string data = read_file(path, "read_mesh");
  if (ext == ".obj") {
    r.fmt = "OBJ";
    return read_obj(data, r);
  }
  if (ext == ".off") {
    r.fmt = "OFF";
    return read_off(data, r);
  }
  if (ext == ".ply") {
    r.fmt = "PLY";
    return read_ply(data, r);
  }
  return read_stl(data, r);
}

void write_obj(const std::string& path, const TriMesh& m, const ObjWriteOptions& o) {
  const int nv = m.num_vertices(), nf = m.num_faces();
  if (o.face_groups && static_cast<int>(o.face_groups->size()) != nf)
    throw InvalidInputError("write_obj: face_groups has " + std::to_string(o.face_groups->size()) + " entries for " +
                            std::to_string(nf) + " faces");
  if (o.uv_faces && (!o.uv || o.uv_faces->rows() != nf))
    throw InvalidInputError("write_obj: uv_faces needs uv and one row per face");
  if (o.uv && !o.uv_faces && o.uv->rows() != nv)
    throw InvalidInputError("write_obj: uv has " + std::to_string(o.uv->rows()) + " rows for " + std::to_string(nv) +
                            " vertices (give uv_faces when the layouts differ)");
  if (o.uv_faces)
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
        if ((*o.uv_faces)(f, k) < 0 || (*o.uv_faces)(f, k) >= o.uv->rows())
          throw InvalidInputError("write_obj: uv_faces(" + std::to_string(f) + ", " + std::to_string(k) + ") is out of range");
  std::string out;
  out.reserve(static_cast<size_t>(nv) * 40 + static_cast<size_t>(nf) * 24);
  out += "# written by velum\n";
  for (int v = 0; v < nv; ++v) {
    out += "v ";
    for (int c = 0; c < 3; ++c) {
      put_double(out, m.V(v, c));
      out += c < 2 ? ' ' : '\n';
    }
  }
  if (o.uv)
    for (int i = 0; i < o.uv->rows(); ++i) {
      out += "vt ";
      put_double(out, (*o.uv)(i, 0));
      out += ' ';
      put_double(out, (*o.uv)(i, 1));
      out += '\n';
    }
  auto put_face = [&](int f) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      put_int(out, m.F(f, k) + 1);
      if (o.uv) {
        out += '/';
        put_int(out, (o.uv_faces ? (*o.uv_faces)(f, k) : m.F(f, k)) + 1);
      }
    }
    out += '\n';
  };
  if (o.face_groups) {
    // Faces grouped by id (ascending), in their original order within a group.
    std::vector<int> order(nf);
    for (int f = 0; f < nf; ++f) order[f] = f;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return (*o.face_groups)[a] < (*o.face_groups)[b]; });
    for (int i = 0; i < nf; ++i) {
      const int g = (*o.face_groups)[order[i]];
      if (i == 0 || g != (*o.face_groups)[order[i - 1]]) {
        out += "g " + o.group_prefix;
        put_int(out, g);
        out += '\n';
      }
      put_face(order[i]);
    }
  } else {
    for (int f = 0; f < nf; ++f) put_face(f);
  }
  if (o.lines) {
    if (!o.lines->empty()) out += "g lines\n";
    for (size_t l = 0; l < o.lines->size(); ++l) {
      const auto& line = (*o.lines)[l];
      if (line.size() < 2) continue;
      out += 'l';
      for (int v : line) {
        if (v < 0 || v >= nv) throw InvalidInputError("write_obj: polyline " + std::to_string(l) + " has vertex " + std::to_string(v) + " out of range");
        out += ' ';
        put_int(out, v + 1);
      }
      out += '\n';
    }
  }
  write_file(path, out, "write_obj");
}

void write_ply(const std::string& path, const TriMesh& m, const Eigen::MatrixX3i* face_colors) {
  const int nv = m.num_vertices(), nf = m.num_faces();
  if (face_colors && face_colors->rows() != nf)
    throw InvalidInputError("write_ply: face_colors has " + std::to_string(face_colors->rows()) + " rows for " +
                            std::to_string(nf) + " faces");
  std::string out;
  out.reserve(static_cast<size_t>(nv) * 40 + static_cast<size_t>(nf) * 24 + 300);
  out += "ply\nformat ascii 1.0\ncomment written by velum\nelement vertex ";
  put_int(out, nv);
  out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  put_int(out, nf);
  out += "\nproperty list uchar int vertex_indices\n";
  if (face_colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "end_header\n";
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c) {
      put_double(out, m.V(v, c));
      out += c < 2 ? ' ' : '\n';
    }
  for (int f = 0; f < nf; ++f) {
    out += '3';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      put_int(out, m.F(f, k));
    }
    if (face_colors)
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        put_int(out, std::clamp((*face_colors)(f, c), 0, 255));
      }
    out += '\n';
  }
  write_file(path, out, "write_ply");
}

}  // namespace velum
