// PCD and PLY layout checks (see layout_check.hpp). PCL's and Assimp's readers trust their
// headers and have crashed on files that lie, so each header is parsed here as those
// readers parse it and checked against the body.
#include "file_formats/layout_check.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <functional>
#include <iterator>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace file_formats {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

std::vector<std::string> tokens(std::string_view line) {
  std::istringstream s{std::string(line)};
  std::vector<std::string> out;
  for (std::string t; s >> t;) out.push_back(t);
  return out;
}

/// PCL's limit on a count (its widths, heights and element counts are 32-bit).
constexpr std::uint64_t kMaxCount = 0xffffffffu;

/// A header count: a whole number in [0, max]; the message names the field and the value.
std::uint64_t parseCount(const std::string& path, const std::string& field, const std::string& value,
                         std::uint64_t max = kMaxCount) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
  if (r.ec == std::errc::result_out_of_range || (r.ec == std::errc() && r.ptr == value.data() + value.size() && v > max))
    fail(path, field + " " + value + " is out of range (at most " + std::to_string(max) + ")");
  if (r.ec != std::errc() || r.ptr != value.data() + value.size())
    fail(path, "bad " + field + " '" + value + "' in the header");
  return v;
}

/// A number as PCL's ASCII readers take it (decimal, exponent, nan, inf; an optional '+').
bool isNumber(std::string_view s) {
  if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ptr == s.data() + s.size() &&
         (r.ec == std::errc() || r.ec == std::errc::result_out_of_range);
}

/// Checks an ASCII body from `pos` on: every value of every line that is not blank must be
/// a number (PCL reads a word as 0, silently), and line k (from 0, blank lines not counted)
/// must hold values_in_row(k, its values) values, where that is not 0. Returns how many
/// lines are not blank.
std::size_t checkAsciiBody(
    const std::string& path, std::string_view text, std::size_t pos,
    const std::function<std::size_t(std::size_t row, const std::vector<std::string>& values)>& values_in_row) {
  std::size_t line_no = std::size_t(std::count(text.begin(), text.begin() + long(pos), '\n'));
  std::size_t n = 0;
  while (pos < text.size()) {
    const std::string_view line = nextLine(text, pos);
    ++line_no;
    const std::vector<std::string> values = tokens(line);
    if (values.empty()) continue;
    for (const std::string& v : values)
      if (!isNumber(v)) fail(path, "line " + std::to_string(line_no) + ": '" + v.substr(0, 40) + "' is not a number");
    const std::size_t need = values_in_row(n, values);
    if (need > 0 && values.size() != need)
      fail(path, "line " + std::to_string(line_no) + ": " + std::to_string(values.size()) +
                     " values, the header's fields need " + std::to_string(need));
    ++n;
  }
  return n;
}

// ---- PCD -------------------------------------------------------------------------------

constexpr const char* kPcdHeaderWords[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                            "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

void checkPcdImpl(const std::string& path, std::string_view b) {
  std::map<std::string, std::vector<std::string>> h;
  std::size_t pos = 0;
  // PCL's header reader skips empty lines and comments, ends the header at the first line
  // that does not start with a header word (then crashes on the rest), and reads on after
  // DATA: a body that starts with header words redefines the layout. Lines here are split
  // as PCL's getline does, on '\n' only.
  const auto rawLine = [&](std::size_t& at) {
    const std::size_t eol = std::min(b.find('\n', at), b.size());
    const std::string_view line = b.substr(at, eol - at);
    at = std::min(eol + 1, b.size());
    return line;
  };
  while (pos < b.size() && !h.count("DATA")) {
    const std::string_view line = rawLine(pos);
    if (line.empty()) continue;
    const std::vector<std::string> t = tokens(line);
    if (t.empty()) fail(path, "corrupt header (a line of only blanks)");
    if (t[0][0] == '#') continue;
    if (std::find(std::begin(kPcdHeaderWords), std::end(kPcdHeaderWords), t[0]) == std::end(kPcdHeaderWords))
      fail(path, "not a PCD file or corrupt header (unknown line '" + t[0].substr(0, 20) + "')");
    if (h.count(t[0])) fail(path, "header repeats " + t[0]);
    h[t[0]] = std::vector<std::string>(t.begin() + 1, t.end());
  }
  for (std::size_t at = pos; at < b.size();) {
    const std::string_view line = rawLine(at);
    if (line.empty()) continue;
    const std::vector<std::string> t = tokens(line);
    if (t.empty()) break;
    if (t[0][0] == '#') continue;
    for (const char* word : kPcdHeaderWords)  // PCL compares prefixes
      if (t[0].rfind(word, 0) == 0 || t[0].rfind("COLUMNS", 0) == 0)
        fail(path, "corrupt header (a header line '" + t[0].substr(0, 20) + "' after DATA)");
    break;
  }
  if (h.count("VIEWPOINT") && h["VIEWPOINT"].size() != 7) fail(path, "VIEWPOINT takes 7 values");
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"})
    if (!h.count(key)) fail(path, std::string("not a PCD file or header lacks ") + key);
  const auto& fields = h["FIELDS"];
  for (const char* key : {"SIZE", "TYPE", "COUNT"}) {
    if (h.count(key) && h[key].size() != fields.size())
      fail(path, std::string(key) + " lists " + std::to_string(h[key].size()) + " entries for " +
                     std::to_string(fields.size()) + " fields");
  }
  int xyz = 0;
  for (const std::string& f : fields) xyz += f == "x" || f == "y" || f == "z";
  if (xyz != 3) fail(path, "no x/y/z fields (FIELDS " + std::to_string(fields.size()) + ")");
  std::size_t point_size = 0, values_per_point = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::uint64_t size = parseCount(path, "SIZE", h["SIZE"][i]);
    const std::uint64_t count = h.count("COUNT") ? parseCount(path, "COUNT", h["COUNT"][i]) : 1;
    const std::string& type = h["TYPE"][i];
    if ((size != 1 && size != 2 && size != 4 && size != 8) || (type != "I" && type != "U" && type != "F") ||
        (type == "F" && size < 4) || count < 1 || count > 1 << 20)
      fail(path, "field " + fields[i] + " has a bad SIZE/TYPE/COUNT");
    point_size += std::size_t(size * count);
    values_per_point += std::size_t(count);
  }
  if (h["WIDTH"].size() != 1 || h["POINTS"].size() != 1 || h["DATA"].size() != 1)
    fail(path, "WIDTH, POINTS and DATA take one value each");
  const std::uint64_t width = parseCount(path, "WIDTH", h["WIDTH"][0]);
  const std::uint64_t height = h.count("HEIGHT") && !h["HEIGHT"].empty() ? parseCount(path, "HEIGHT", h["HEIGHT"][0]) : 1;
  const std::uint64_t points = parseCount(path, "POINTS", h["POINTS"][0]);
  if (width * height != points)  // no overflow: both are below 2^32
    fail(path, "WIDTH x HEIGHT (" + std::to_string(width * height) + ") differs from POINTS (" +
                   std::to_string(points) + ")");
  if (points == 0) fail(path, "empty cloud (POINTS 0)");
  const std::string& data = h["DATA"][0];
  const std::size_t body = b.size() - pos;
  std::size_t need = 0;
  if (__builtin_mul_overflow(std::size_t(points), point_size, &need))
    fail(path, "POINTS " + std::to_string(points) + " of " + std::to_string(point_size) + " bytes overflow a size");
  if (data == "binary") {
    if (body < need)
      fail(path, "truncated: the binary body has " + std::to_string(body) + " bytes, " + std::to_string(points) +
                     " points need " + std::to_string(need));
  } else if (data == "binary_compressed") {
    if (body < 8) fail(path, "truncated: no compressed-size words after the header");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, b.data() + pos, 4);
    std::memcpy(&uncompressed, b.data() + pos + 4, 4);
    if (uncompressed != need)
      fail(path, "compressed body unpacks to " + std::to_string(uncompressed) + " bytes, " + std::to_string(points) +
                     " points need " + std::to_string(need));
    if (compressed > body - 8)
      fail(path, "truncated: the compressed body claims " + std::to_string(compressed) + " bytes, the file holds " +
                     std::to_string(body - 8));
  } else if (data == "ascii") {
    const std::size_t lines =
        checkAsciiBody(path, b, pos, [&](std::size_t row, const std::vector<std::string>&) {
          return row < points ? values_per_point : 0;
        });
    if (lines < std::size_t(points))
      fail(path, "truncated: " + std::to_string(lines) + " data lines, POINTS says " + std::to_string(points));
  } else {
    fail(path, "unknown DATA '" + data + "'");
  }
}

// ---- PLY -------------------------------------------------------------------------------

struct PlyProperty {
  std::string name;
  int size = 0;          // bytes of a scalar, or of each list item
  int count_size = 0;    // > 0: a list, with a count of this many bytes
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

int plyTypeSize(const std::string& path, const std::string& t) {
  static const std::map<std::string, int> sizes = {
      {"char", 1}, {"uchar", 1}, {"int8", 1},  {"uint8", 1},  {"short", 2},   {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4}, {"uint", 4},   {"int32", 4},   {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(t);
  if (it == sizes.end()) fail(path, "unknown PLY property type '" + t + "'");
  return it->second;
}

/// Unsigned value of a little- or big-endian integer of `size` bytes.
std::uint64_t readCount(const char* p, int size, bool big_endian) {
  std::uint64_t v = 0;
  for (int i = 0; i < size; ++i) {
    const std::uint64_t byte = std::uint8_t(p[big_endian ? i : size - 1 - i]);
    v = (v << 8) | byte;
  }
  return v;
}

PlyLayout checkPlyImpl(const std::string& path, std::string_view b) {
  std::size_t pos = 0;
  if (nextLine(b, pos) != "ply") fail(path, "not a PLY file (first line is not 'ply')");
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (pos < b.size() && !ended) {
    const std::vector<std::string> t = tokens(nextLine(b, pos));
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format" && t.size() >= 2) {
      format = t[1];
    } else if (t[0] == "element" && t.size() == 3) {
      elements.push_back({t[1], std::size_t(parseCount(path, "element '" + t[1] + "' count", t[2])), {}});
    } else if (t[0] == "property" && !elements.empty()) {
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        p = {t[4], plyTypeSize(path, t[3]), plyTypeSize(path, t[2])};
      } else if (t.size() == 3) {
        p = {t[2], plyTypeSize(path, t[1]), 0};
      } else {
        fail(path, "bad property line in the header");
      }
      elements.back().properties.push_back(p);
    } else if (t[0] == "end_header") {
      ended = true;
    } else {
      fail(path, "unexpected header line starting '" + t[0] + "'");
    }
  }
  if (!ended) fail(path, "truncated: no end_header");
  // Assimp's header parser loops for ever on control characters (form feed, vertical tab,
  // NUL) that our tokens() take for blanks.
  for (std::size_t i = 0; i < pos; ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", c);
      fail(path, std::string("control character ") + code + " in the header (byte " + std::to_string(i) + ")");
    }
  }
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    fail(path, "unknown PLY format '" + format + "'");
  const PlyElement* vertex = nullptr;
  std::size_t rows = 0;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") vertex = &e;
    rows += e.count;
  }
  if (!vertex) fail(path, "no vertex element");
  for (const PlyElement& e : elements)  // rows of no bytes: a reader would loop over them for nothing
    if (e.count > 0 && e.properties.empty())
      fail(path, "element '" + e.name + "' has " + std::to_string(e.count) + " rows but no properties");
  int xyz = 0;
  for (const PlyProperty& p : vertex->properties)
    xyz += p.count_size == 0 && (p.name == "x" || p.name == "y" || p.name == "z");
  if (xyz != 3) fail(path, "no x/y/z vertex properties");
  for (const PlyProperty& p : vertex->properties) {  // PCL asserts on a list among a vertex's properties
    if (p.count_size > 0) fail(path, "vertex property '" + p.name + "' is a list; vertex properties must be scalars");
  }
  if (vertex->count == 0) fail(path, "empty cloud (0 vertices)");
  PlyLayout layout;
  layout.binary = format != "ascii";
  layout.body_offset = pos;
  const auto countCorners = [&](const PlyElement& e, std::uint64_t corners) {
    if (e.name != "face") return;
    layout.min_face_corners = layout.faces++ == 0 ? corners : std::min(layout.min_face_corners, corners);
  };
  if (format == "ascii") {
    // Rows of elements without lists hold one value per property; rows of an element that is
    // one list (a face) hold its count and as many values.
    const std::size_t lines = checkAsciiBody(path, b, pos, [&](std::size_t row, const std::vector<std::string>& values) -> std::size_t {
      for (const PlyElement& e : elements) {
        if (row < e.count) {
          if (e.properties.size() == 1 && e.properties[0].count_size > 0) {
            std::uint64_t count = 0;
            const std::string& c = values[0];
            if (std::from_chars(c.data(), c.data() + c.size(), count).ptr != c.data() + c.size())
              fail(path, "element '" + e.name + "' row " + std::to_string(row) + ": list count '" + c + "' is not a count");
            countCorners(e, count);
            return std::size_t(count) + 1;
          }
          for (const PlyProperty& p : e.properties)
            if (p.count_size > 0) return 0;
          return e.properties.size();
        }
        row -= e.count;
      }
      return 0;
    });
    if (lines < rows)
      fail(path, "truncated: " + std::to_string(lines) + " data lines, the elements need " + std::to_string(rows));
    return layout;
  }
  // Binary: walk every row of every element, lists included.
  const bool big = format == "binary_big_endian";
  std::size_t at = pos;
  for (const PlyElement& e : elements) {
    for (std::size_t r = 0; r < e.count; ++r) {
      for (const PlyProperty& p : e.properties) {
        std::uint64_t bytes = std::uint64_t(p.size);
        if (p.count_size > 0) {
          if (at + std::size_t(p.count_size) > b.size()) at = b.size() + 1;
          else {
            const std::uint64_t count = readCount(b.data() + at, p.count_size, big);
            if (&p == &e.properties.front()) countCorners(e, count);
            bytes = count * std::uint64_t(p.size);
            at += std::size_t(p.count_size);
          }
        }
        if (at > b.size() || bytes > b.size() - at)
          fail(path, "truncated: the body ends inside element '" + e.name + "' row " + std::to_string(r));
        at += std::size_t(bytes);
      }
    }
  }
  return layout;
}

}  // namespace

void checkPcdLayout(const std::string& path, std::string_view bytes) { checkPcdImpl(path, bytes); }

PlyLayout checkPlyLayout(const std::string& path, std::string_view bytes) { return checkPlyImpl(path, bytes); }

}  // namespace file_formats
