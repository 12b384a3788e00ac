#pragma once
// Layout checks of point-cloud and mesh files, run before a third-party reader (PCL,
// Assimp) sees them: those readers trust their headers and crash, allocate without bound or
// read garbage on files that lie. Used by mapping (clouds) and sim_world (world files).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace file_formats {

/// Checks a .pcd file's bytes as PCL's PCDReader will read them: the header (known lines
/// only, one each, no header word after DATA, SIZE/TYPE/COUNT per field, x/y/z fields,
/// WIDTH x HEIGHT = POINTS, counts within PCL's 32 bits) against the body (binary size,
/// compressed sizes, ASCII rows of numbers of the fields' width). Throws std::runtime_error
/// "PATH: what is wrong".
void checkPcdLayout(const std::string& path, std::string_view bytes);

/// What checkPlyLayout learnt of a file's faces (element "face", its first list).
struct PlyLayout {
  std::uint64_t faces = 0;             ///< face rows
  std::uint64_t min_face_corners = 0;  ///< fewest indices of a face (0 without faces)
  bool binary = false;                 ///< binary_little_endian or binary_big_endian
  std::size_t body_offset = 0;         ///< first byte after end_header's line
};

/// Checks a .ply file's bytes: the header (format, elements with properties, x/y/z vertex
/// properties, counts within 32 bits) against the body (every binary row, lists included;
/// ASCII rows of numbers, a face row as long as its count says). Throws std::runtime_error
/// "PATH: what is wrong".
PlyLayout checkPlyLayout(const std::string& path, std::string_view bytes);

/// Next line of `text` from `pos` (without '\n' and a trailing '\r'); advances pos.
inline std::string_view nextLine(std::string_view text, std::size_t& pos) {
  const std::size_t eol = text.find('\n', pos);
  const std::size_t end = eol == std::string_view::npos ? text.size() : eol;
  std::string_view line = text.substr(pos, end - pos);
  pos = eol == std::string_view::npos ? text.size() : eol + 1;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace file_formats
