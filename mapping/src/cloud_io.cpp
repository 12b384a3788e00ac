#include "mapping/cloud_io.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include "cloud_readers.hpp"
#include "file_formats/atomic_file.hpp"
#include "file_util.hpp"
#include "parallel/parallel_for.hpp"

namespace mapping {

namespace {
/// An empty file, before a reader calls it a lying header (missing files and folders are
/// named by the readers' open).
void requireNonEmpty(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0 && !ec)
    throw std::runtime_error(path + ": empty cloud file (0 bytes)");
}

/// The shift of one axis (see LoadedCloud): none for a file in a local frame, else the centre.
double axisShift(double lo, double hi, bool georeferenced) {
  if (georeferenced) return std::round(0.5 * (lo + hi) * 1024.0) / 1024.0;
  if (lo >= -kUnshiftedRange && hi <= kUnshiftedRange) return 0.0;
  return std::round(0.5 * (lo + hi));
}

/// The packed points less the shift, in float, in file order: each chunk on a core of its
/// own, written where the finite points before it end.
std::vector<Eigen::Vector3f> shiftedPacked(const detail::PackedXyz& packed, const Eigen::Vector3d& shift) {
  std::vector<std::size_t> first(packed.chunks() + 1, 0);
  for (std::size_t k = 0; k < packed.chunks(); ++k) first[k + 1] = first[k] + packed.finite[k];
  std::vector<Eigen::Vector3f> out(first.back());
  parallel::parallelFor(packed.chunks(), 0, [&](std::size_t k) {
    std::size_t at = first[k];
    const std::size_t end = std::min(packed.count, (k + 1) * detail::PackedXyz::kChunk);
    for (std::size_t i = k * detail::PackedXyz::kChunk; i < end; ++i) {
      const Eigen::Vector3d p = packed.point(i);
      if (p.allFinite()) out[at++] = (p - shift).cast<float>();
    }
  });
  return out;
}

/// The file's points, shifted in double, then stored in float.
LoadedCloud shifted(detail::RawCloud raw, FileFrame frame) {
  const bool georeferenced = frame == FileFrame::Georeferenced || !raw.crs.empty();
  LoadedCloud cloud;
  cloud.format = std::move(raw.format);
  cloud.crs = std::move(raw.crs);
  cloud.dropped_non_finite = raw.dropped_non_finite;
  if (raw.packed) {
    cloud.file_box = raw.packed->box;
  } else {
    for (const Eigen::Vector3d& p : raw.points) cloud.file_box.extend(p);
  }
  if (cloud.file_box.isEmpty()) return cloud;
  for (int a = 0; a < 3; ++a)
    cloud.shift[a] = axisShift(cloud.file_box.min()[a], cloud.file_box.max()[a], georeferenced && a < 2);
  if (raw.packed) {
    cloud.points = shiftedPacked(*raw.packed, cloud.shift);
    return cloud;
  }
  cloud.points.reserve(raw.points.size());
  for (const Eigen::Vector3d& p : raw.points) cloud.points.push_back((p - cloud.shift).cast<float>());
  return cloud;
}

std::string describe(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", v.x(), v.y(), v.z());
  return buf;
}

detail::RawCloud readRaw(const std::string& path) {
  requireNonEmpty(path);
  const std::string ext = detail::extensionOf(path);
  detail::RawCloud cloud;
  if (ext == ".pcd") {
    cloud = detail::readPcd(path);
  } else if (ext == ".ply") {
    cloud = detail::readPly(path);
  } else if (ext == ".xyz" || ext == ".txt" || ext == ".csv") {
    cloud = detail::readText(path);
  } else if (ext == ".las" || ext == ".laz") {  // the header tells which
    cloud = detail::readLas(path);
  } else {
    throw std::runtime_error(path + ": unknown cloud format '" + ext +
                             "' (expected .pcd, .ply, .xyz, .txt, .csv, .las or .laz)");
  }
  if (cloud.dropped_non_finite > 0)
    spdlog::warn("mapping: {}: dropped {} non-finite points", path, cloud.dropped_non_finite);
  if (cloud.size() == 0) {
    throw std::runtime_error(path + (cloud.dropped_non_finite > 0 ? ": no finite point (all " +
                                                                        std::to_string(cloud.dropped_non_finite) +
                                                                        " are NaN/Inf)"
                                                                  : ": empty cloud (no points)"));
  }
  return cloud;
}

LoadedCloud logged(const std::string& path, LoadedCloud cloud) {
  spdlog::info("mapping: loaded {} points from {} ({}); a file has no sensor origins", cloud.points.size(),
               path, cloud.format);
  if (cloud.shift != Eigen::Vector3d::Zero())
    spdlog::info("mapping: {}: bounds min {} max {}; stored less {} (the local frame's origin)", path,
                 describe(cloud.file_box.min()), describe(cloud.file_box.max()), describe(cloud.shift));
  return cloud;
}
/// The words of a text header's lines up to (and with) the line starting with `last`.
std::vector<std::vector<std::string>> headerLines(std::istream& in, const std::string& last) {
  std::vector<std::vector<std::string>> lines;
  std::string line;
  for (int n = 0; n < 256 && std::getline(in, line); ++n) {
    std::istringstream words(line);
    lines.emplace_back(std::istream_iterator<std::string>(words), std::istream_iterator<std::string>());
    if (!lines.back().empty() && lines.back()[0] == last) break;
  }
  return lines;
}

std::uint64_t number(const std::string& text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return ec == std::errc() && end == text.data() + text.size() ? v : 0;
}

/// The file's bytes after the header just read.
std::uint64_t bodyBytes(std::istream& in, std::uint64_t size) {
  const std::streamoff at = in.tellg();
  return at < 0 || std::uint64_t(at) > size ? 0 : size - std::uint64_t(at);
}

/// PCD: POINTS, at most one per point's bytes in the file (binary) or per "0 " field (ASCII).
std::uint64_t pcdPoints(std::istream& in, std::uint64_t size) {
  std::uint64_t points = 0, point_bytes = 0, fields = 0;
  for (const auto& w : headerLines(in, "DATA")) {
    if (w.size() >= 2 && w[0] == "POINTS") points = number(w[1]);
    if (w.size() >= 2 && w[0] == "SIZE")
      for (std::size_t i = 1; i < w.size(); ++i) point_bytes += number(w[i]), ++fields;
    if (w.size() >= 2 && w[0] == "DATA" && w[1] != "binary") point_bytes = 2 * fields;
  }
  return std::min(points, bodyBytes(in, size) / std::max<std::uint64_t>(1, point_bytes));
}

/// PLY: the vertex element's count, at most one per 3 bytes (three floats' shortest text).
std::uint64_t plyVertices(std::istream& in, std::uint64_t size) {
  std::uint64_t vertices = 0;
  for (const auto& w : headerLines(in, "end_header"))
    if (w.size() == 3 && w[0] == "element" && w[1] == "vertex") vertices = number(w[2]);
  return std::min(vertices, bodyBytes(in, size) / 3);
}

/// LAS/LAZ: the header's point count (LAS 1.4's 64-bit one where set), at most one per
/// record (LAS) or per byte (LAZ).
std::uint64_t lasPoints(std::istream& in, std::uint64_t size) {
  char h[255] = {};
  in.read(h, sizeof h);
  if (in.gcount() < 227 || std::string_view(h, 4) != "LASF") return 0;
  const auto le = [&](std::size_t offset, std::size_t bytes) {
    std::uint64_t v = 0;
    std::memcpy(&v, h + offset, bytes);  // LAS is little-endian, as is x86/ARM here
    return v;
  };
  std::uint64_t points = le(107, 4);
  if (std::uint8_t(h[25]) >= 4 && in.gcount() >= 255 && le(247, 8) > 0) points = le(247, 8);
  const bool compressed = std::uint8_t(h[104]) & 0x80;
  const std::uint64_t record = compressed ? 1 : std::max<std::uint64_t>(1, le(105, 2));
  return std::min(points, size / record);
}
}  // namespace

std::uint64_t cloudPointBound(const std::string& path) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return 0;
  const std::string ext = detail::extensionOf(path);
  if (ext == ".pcd") return pcdPoints(in, size);
  if (ext == ".ply") return plyVertices(in, size);
  if (ext == ".las" || ext == ".laz") return lasPoints(in, size);
  return size / 6;
}

LoadedCloud loadCloud(const std::string& path, FileFrame frame) { return logged(path, shifted(readRaw(path), frame)); }

LoadedCloud loadCloud(const std::string& path, const Eigen::AlignedBox3d& box) {
  detail::RawCloud cloud = readRaw(path);
  cloud.unpack();
  const std::size_t all = cloud.points.size();
  std::size_t kept = 0;
  for (const Eigen::Vector3d& p : cloud.points)
    if (box.contains(p)) cloud.points[kept++] = p;
  cloud.points.resize(kept);
  if (kept == 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ": none of its %zu points lies in the box [%g, %g, %g] - [%g, %g, %g]", all,
                  box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z());
    throw std::runtime_error(path + buf);
  }
  if (kept < all) spdlog::info("mapping: {}: kept {} of {} points inside the box", path, kept, all);
  return logged(path, shifted(std::move(cloud), FileFrame::Auto));
}

void saveCloud(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const std::string ext = detail::extensionOf(path);
  if (ext != ".pcd" && ext != ".ply" && ext != ".xyz")
    throw std::runtime_error(path + ": clouds are saved as .pcd, .ply or .xyz, not '" + ext + "'");
  if (points.empty()) throw std::runtime_error(path + ": no points to save");
  if (ext == ".pcd") {
    detail::writePcd(path, points);
  } else if (ext == ".ply") {
    detail::writePly(path, points);
  } else {
    file_formats::writeFileAtomically(path, [&](std::ostream& out) {
      char line[96];
      for (const Eigen::Vector3f& p : points) {
        // %.9g: a float survives the round trip exactly.
        const int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
        out.write(line, n);
      }
    });
  }
}

}  // namespace mapping
