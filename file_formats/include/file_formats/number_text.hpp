#pragma once
// Exact, locale-independent number text for the file formats.
#include <charconv>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace file_formats {

/// The shortest text that reads back to the same double ("0.1", "47.397742", "1e-05").
inline std::string formatNumber(double value) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, ec == std::errc() ? end : buf);
}

/// The shortest text that reads back to the same float (0.1f gives "0.1", not 0.100000001).
inline std::string formatNumber(float value) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, ec == std::errc() ? end : buf);
}

/// Parses the whole of `text` as a number (int or double); false when anything is left over.
template <typename T>
bool parseNumber(std::string_view text, T& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return !text.empty() && ec == std::errc() && ptr == end;
}

/// The fields of `text` between `delimiter`s (n delimiters give n + 1 fields, empty ones too).
inline std::vector<std::string_view> splitFields(std::string_view text, char delimiter) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t at = text.find(delimiter, start);
    fields.push_back(text.substr(start, at - start));
    if (at == std::string_view::npos) return fields;
    start = at + 1;
  }
}

}  // namespace file_formats
