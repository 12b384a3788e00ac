#pragma once
// Test support: LAS files as a survey writes them (LAS 1.2 with GeoTIFF keys, LAS 1.4 point
// format 6 with an OGC WKT record as VLR or EVLR), built byte by byte from the ASPRS layout.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace nbv_test {

/// One (extended) variable length record.
struct LasRecord {
  std::string user;  ///< user id, e.g. "LASF_Projection"
  std::uint16_t id = 0;
  std::string payload;
};

/// A GeoTIFF GeoKeyDirectory payload (record 34735) of SHORT keys held in the directory.
inline std::string geoKeyDirectory(const std::vector<std::pair<std::uint16_t, std::uint16_t>>& keys) {
  std::vector<std::uint16_t> v = {1, 1, 0, std::uint16_t(keys.size())};
  for (const auto& [id, value] : keys) v.insert(v.end(), {id, 0, 1, value});
  return std::string(reinterpret_cast<const char*>(v.data()), 2 * v.size());
}

struct LasLayout {
  int minor = 2;       ///< LAS 1.minor
  int format = 1;      ///< point data format
  double scale = 0.001;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<LasRecord> vlrs;
  std::vector<LasRecord> evlrs;  ///< LAS 1.4 only, after the points
};

/// The file's bytes holding `pts` (rounded to the scale), with the header's bounds set.
inline std::string lasFile(const LasLayout& l, const std::vector<Eigen::Vector3d>& pts) {
  static const std::uint16_t record[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  const std::uint16_t header = l.minor >= 4 ? 375 : l.minor == 3 ? 235 : 227;
  std::string h(header, '\0');
  const auto put = [&](std::size_t at, auto v) { std::memcpy(&h[at], &v, sizeof v); };
  std::memcpy(&h[0], "LASF", 4);
  if (l.minor >= 4 && l.format >= 6) put(6, std::uint16_t(1u << 4));  // global encoding: WKT
  h[24] = 1;
  h[25] = char(l.minor);
  std::string vlrs;
  for (const LasRecord& r : l.vlrs) {
    std::string v(54, '\0');
    std::memcpy(&v[2], r.user.data(), std::min<std::size_t>(16, r.user.size()));
    std::memcpy(&v[18], &r.id, 2);
    const std::uint16_t n = std::uint16_t(r.payload.size());
    std::memcpy(&v[20], &n, 2);
    vlrs += v + r.payload;
  }
  put(94, header);
  put(96, std::uint32_t(header + vlrs.size()));
  put(100, std::uint32_t(l.vlrs.size()));
  put(104, std::uint8_t(l.format));
  put(105, record[l.format]);
  put(107, std::uint32_t(l.format >= 6 ? 0 : pts.size()));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int i = 0; i < 3; ++i) {
    put(131 + 8 * i, l.scale);
    put(155 + 8 * i, l.offset[i]);
    put(179 + 16 * i, hi[i]);
    put(187 + 16 * i, lo[i]);
  }
  std::string body;
  for (const auto& p : pts) {
    std::string r(record[l.format], '\0');
    for (int i = 0; i < 3; ++i) {
      const std::int32_t v = std::int32_t(std::llround((p[i] - l.offset[i]) / l.scale));
      std::memcpy(&r[4 * i], &v, 4);
    }
    body += r;
  }
  std::string evlrs;
  for (const LasRecord& r : l.evlrs) {
    std::string v(60, '\0');
    std::memcpy(&v[2], r.user.data(), std::min<std::size_t>(16, r.user.size()));
    std::memcpy(&v[18], &r.id, 2);
    const std::uint64_t n = r.payload.size();
    std::memcpy(&v[20], &n, 8);
    evlrs += v + r.payload;
  }
  if (l.minor >= 4) {
    put(235, std::uint64_t(h.size() + vlrs.size() + body.size()));
    put(243, std::uint32_t(l.evlrs.size()));
    put(247, std::uint64_t(pts.size()));
  }
  return h + vlrs + body + evlrs;
}

}  // namespace nbv_test
