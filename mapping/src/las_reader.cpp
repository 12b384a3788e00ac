// LAS 1.0-1.4 (ASPRS), point data formats 0-10, and LAZ (LASzip-compressed LAS, decoded by
// file_formats::LazReader): only X, Y, Z are read. Every header value the reader relies on is
// checked against the file before a point is touched.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cloud_readers.hpp"
#include "file_formats/laz.hpp"
#include "mapped_file.hpp"
#include "parallel/parallel_for.hpp"

namespace mapping::detail {

namespace {

template <class T>
T readLE(std::string_view b, std::size_t offset) {  // LAS is little-endian, as is x86/ARM here
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

// Shortest record of each point data format (LAS 1.4 R15, table "Point Data Record Format").
constexpr std::uint16_t kMinRecordLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

/// The points of a LAZ file, its chunks decoded on every core (each chunk is independent).
/// A bad chunk stops the chunks after it; the first bad chunk's error is the one thrown.
std::vector<file_formats::LazPoint> decodeLaz(const std::string& path, std::string_view file,
                                              const file_formats::LasPointData& las) {
  const file_formats::LazReader laz(path, file, las);
  std::vector<file_formats::LazPoint> points(std::size_t(las.point_count));
  const std::size_t chunks = laz.chunkCount();
  std::atomic<std::size_t> first_bad{chunks};
  std::vector<std::exception_ptr> errors(chunks);
  parallel::parallelFor(chunks, 0, [&](std::size_t k) {
    if (k > first_bad) return;
    try {
      laz.decodePoints(k, points.data() + laz.chunkFirstPoint(k));
    } catch (...) {
      errors[k] = std::current_exception();
      for (std::size_t seen = first_bad; k < seen && !first_bad.compare_exchange_weak(seen, k);) {
      }
    }
  });
  if (first_bad < chunks) std::rethrow_exception(errors[first_bad]);
  return points;
}

}  // namespace

RawCloud readLas(const std::string& path) {
  const MappedFile file(path);
  const std::string_view b = file.bytes();
  const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  if (b.size() < 227) fail("truncated: " + std::to_string(b.size()) + " bytes, a LAS header has at least 227");
  if (b.substr(0, 4) != "LASF") fail("not a LAS file (no 'LASF' signature)");
  const unsigned major = std::uint8_t(b[24]), minor = std::uint8_t(b[25]);
  if (major != 1 || minor > 4)
    fail("LAS version " + std::to_string(major) + "." + std::to_string(minor) + " is not supported (1.0-1.4)");
  const auto header_size = readLE<std::uint16_t>(b, 94);
  const auto point_offset = readLE<std::uint32_t>(b, 96);
  const std::uint8_t format_byte = std::uint8_t(b[104]);
  const auto record_length = readLE<std::uint16_t>(b, 105);
  const std::size_t min_header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  if (header_size < min_header)
    fail("header size " + std::to_string(header_size) + " is below LAS 1." + std::to_string(minor) + "'s " +
         std::to_string(min_header));
  if (b.size() < header_size) fail("truncated inside the header");
  const bool compressed = format_byte & 0x80;  // LASzip sets bit 7 (and 6)
  const std::uint8_t format = compressed ? format_byte & 0x3F : format_byte;
  if (format > 10) fail("unknown point data format " + std::to_string(format_byte));
  if (record_length < kMinRecordLength[format])
    fail("point record length " + std::to_string(record_length) + " is below format " + std::to_string(format) +
         "'s " + std::to_string(kMinRecordLength[format]));
  if (point_offset < header_size)
    fail("offset to point data " + std::to_string(point_offset) + " lies inside the header");
  std::uint64_t count = readLE<std::uint32_t>(b, 107);
  if (minor >= 4) {
    const auto count64 = readLE<std::uint64_t>(b, 247);
    if (count64 != 0 || format >= 6) count = count64;
  }
  if (count == 0) fail("empty cloud (the header counts 0 points)");
  const std::uint64_t available = b.size() >= point_offset ? (b.size() - point_offset) / record_length : 0;
  if (!compressed && count > available)
    fail("truncated: the header counts " + std::to_string(count) + " points of " + std::to_string(record_length) +
         " bytes, the file holds " + std::to_string(available));
  double scale[3], offset[3];
  for (int i = 0; i < 3; ++i) {
    scale[i] = readLE<double>(b, 131 + 8 * i);
    offset[i] = readLE<double>(b, 155 + 8 * i);
    if (!std::isfinite(scale[i]) || scale[i] == 0.0 || !std::isfinite(offset[i]))
      fail("bad scale or offset in the header (axis " + std::to_string(i) + ")");
  }
  // The point records: in the file, or decoded from LAZ chunks (x, y, z first in both).
  std::vector<file_formats::LazPoint> decoded;
  std::string_view records;
  std::size_t stride = record_length;
  if (compressed) {
    decoded = decodeLaz(path, b, {header_size, readLE<std::uint32_t>(b, 100), point_offset, format, record_length, count});
    records = {reinterpret_cast<const char*>(decoded.data()), decoded.size() * sizeof(file_formats::LazPoint)};
    stride = sizeof(file_formats::LazPoint);
  } else {
    records = b.substr(point_offset);  // the file holds the points (checked above)
  }
  RawCloud cloud;
  cloud.crs = readLasCrs(path, b, minor, header_size);
  cloud.format = compressed ? "laz" : "las";
  cloud.points.reserve(std::size_t(count));
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::size_t at = std::size_t(k) * stride;
    addPoint(cloud, readLE<std::int32_t>(records, at) * scale[0] + offset[0],
             readLE<std::int32_t>(records, at + 4) * scale[1] + offset[1],
             readLE<std::int32_t>(records, at + 8) * scale[2] + offset[2]);
  }
  return cloud;
}

}  // namespace mapping::detail
