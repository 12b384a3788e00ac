// .xyz / .txt / .csv: one point per line, fields separated by whitespace, ',' or ';'; an
// optional first line naming the columns (x, y, z found by name); '#' and '//' comments.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <stdexcept>
#include <string>
#include <vector>

#include "cloud_readers.hpp"
#include "file_util.hpp"
#include "mapped_file.hpp"

namespace mapping::detail {

namespace {

bool isSeparator(char c) { return c == ',' || c == ';' || c == ' ' || c == '\t'; }

/// Splits on separators; consecutive blanks count once, but ",," is an empty field.
void splitFields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  while (i <= line.size()) {
    std::size_t j = i;
    while (j < line.size() && !isSeparator(line[j])) ++j;
    out.push_back(line.substr(i, j - i));
    // Skip blanks around one separator.
    while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
    if (j < line.size() && (line[j] == ',' || line[j] == ';')) {
      ++j;
      while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
    } else if (j >= line.size()) {
      break;
    }
    i = j;
  }
}

enum class Number { Ok, OutOfRange, No };

Number parseNumber(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ptr != s.data() + s.size()) return Number::No;
  return r.ec == std::errc() ? Number::Ok : r.ec == std::errc::result_out_of_range ? Number::OutOfRange : Number::No;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  // Strip quotes and a leading "//" (CloudCompare writes "//X,Y,Z").
  out.erase(std::remove(out.begin(), out.end(), '"'), out.end());
  if (out.rfind("//", 0) == 0) out.erase(0, 2);
  return out;
}

}  // namespace

RawCloud readText(const std::string& path) {
  const MappedFile file(path);
  const std::string_view text = file.bytes();
  RawCloud cloud;
  cloud.format = extensionOf(path) == ".csv" ? "csv" : "xyz";
  if (text.find('\0') != std::string_view::npos)
    throw std::runtime_error(path + ": binary data in a text cloud file");
  std::size_t col[3] = {0, 1, 2};
  bool first = true;
  std::vector<std::string_view> fields;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::string_view line = nextLine(text, pos);
    ++line_no;
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string_view::npos || line[start] == '#' ||
        (line.substr(start, 2) == "//" && !first))
      continue;
    splitFields(line, fields);
    double v[3];
    if (first) {
      first = false;
      double probe;
      if (parseNumber(fields[0], probe) == Number::No) {  // a header line: find the columns by name
        std::size_t found = 0;
        for (int a = 0; a < 3; ++a) {
          const char* name[] = {"x", "y", "z"};
          for (std::size_t f = 0; f < fields.size(); ++f) {
            if (lower(fields[f]) == name[a]) {
              col[a] = f;
              ++found;
              break;
            }
          }
        }
        if (found != 3)
          throw std::runtime_error(path + ": line " + std::to_string(line_no) +
                                   ": the header names no x, y and z columns ('" + std::string(line) + "')");
        continue;
      }
    }
    const std::size_t need = std::max({col[0], col[1], col[2]}) + 1;
    if (fields.size() < need)
      throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                               " fields, x/y/z need " + std::to_string(need));
    for (int a = 0; a < 3; ++a) {
      const Number n = parseNumber(fields[col[a]], v[a]);
      if (n != Number::Ok)
        throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": '" + std::string(fields[col[a]]) +
                                 (n == Number::OutOfRange ? "' is out of range" : "' is not a number"));
    }
    addPoint(cloud, v[0], v[1], v[2]);
  }
  return cloud;
}

}  // namespace mapping::detail
