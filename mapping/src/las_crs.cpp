// The CRS of a LAS file (LAS 1.4 R15, "Coordinate Reference System Information"): an OGC WKT
// VLR (record 2112, required for point formats 6-10) or the GeoTIFF GeoKeyDirectory (record
// 34735, with its double and ASCII parameter records 34736/34737), both under the user id
// "LASF_Projection", as VLRs after the header or, in LAS 1.4, as EVLRs after the points.
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cloud_readers.hpp"

namespace mapping::detail {

namespace {

template <class T>
T readLE(std::string_view b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

constexpr std::uint16_t kWktRecord = 2112;
constexpr std::uint16_t kGeoKeyDirectory = 34735;
constexpr char kProjectionUser[] = "LASF_Projection";

/// A LAS (E)VLR: its user id, record id and payload.
struct Record {
  std::string user;
  std::uint16_t id = 0;
  std::string_view payload;
  std::string where;  ///< "VLR 2" / "EVLR 1", for messages
};

std::string userId(std::string_view b, std::size_t at) {
  std::string user(b.substr(at, 16));
  user.resize(std::strlen(user.c_str()));  // NUL-padded
  return user;
}

/// Every VLR and EVLR, bounds-checked against the file.
std::vector<Record> records(const std::string& path, std::string_view b, unsigned minor, std::uint16_t header_size) {
  const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  std::vector<Record> out;
  const std::uint32_t vlrs = readLE<std::uint32_t>(b, 100);
  std::size_t at = header_size;
  for (std::uint32_t k = 0; k < vlrs; ++k) {
    const std::string where = "VLR " + std::to_string(k + 1) + " of " + std::to_string(vlrs);
    if (at + 54 > b.size()) fail(where + ": its header runs past the end of the file");
    const std::size_t length = readLE<std::uint16_t>(b, at + 20);
    if (at + 54 + length > b.size()) fail(where + ": record length " + std::to_string(length) + " runs past the end of the file");
    out.push_back({userId(b, at + 2), readLE<std::uint16_t>(b, at + 18), b.substr(at + 54, length), where});
    at += 54 + length;
  }
  if (minor < 4) return out;
  const auto evlr_start = readLE<std::uint64_t>(b, 235);
  const std::uint32_t evlrs = readLE<std::uint32_t>(b, 243);
  at = std::size_t(evlr_start);
  for (std::uint32_t k = 0; k < evlrs; ++k) {
    const std::string where = "EVLR " + std::to_string(k + 1) + " of " + std::to_string(evlrs);
    if (evlr_start > b.size() || at + 60 > b.size()) fail(where + ": its header runs past the end of the file");
    const auto length = readLE<std::uint64_t>(b, at + 20);
    if (length > b.size() - at - 60) fail(where + ": record length " + std::to_string(length) + " runs past the end of the file");
    out.push_back({userId(b, at + 2), readLE<std::uint16_t>(b, at + 18), b.substr(at + 60, std::size_t(length)), where});
    at += 60 + std::size_t(length);
  }
  return out;
}

/// GeoTIFF GeoKey ids (GeoTIFF 1.0, section 6) and the unit codes of VerticalUnitsGeoKey.
constexpr std::uint16_t kModelType = 1024, kGeographicType = 2048, kProjectedType = 3072, kVerticalType = 4096,
                        kVerticalUnits = 4099;
constexpr std::uint16_t kUserDefined = 32767;

double unitMetres(std::uint16_t code) {
  switch (code) {
    case 9001: return 1.0;                // metre
    case 9002: return 0.3048;             // international foot
    case 9003: return 1200.0 / 3937.0;    // US survey foot
    default: return 0.0;
  }
}

CloudCrs fromGeoKeys(const std::string& path, const Record& r) {
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ": GeoTIFF GeoKeyDirectory (" + r.where + "): " + what);
  };
  const std::string_view k = r.payload;
  if (k.size() < 8) fail("shorter than its 8-byte header");
  if (readLE<std::uint16_t>(k, 0) != 1) fail("KeyDirectoryVersion " + std::to_string(readLE<std::uint16_t>(k, 0)) + ", expected 1");
  const std::size_t keys = readLE<std::uint16_t>(k, 6);
  if (k.size() < 8 + 8 * keys)
    fail("NumberOfKeys " + std::to_string(keys) + " needs " + std::to_string(8 + 8 * keys) + " bytes, the record has " +
         std::to_string(k.size()));
  std::uint16_t horizontal = 0, vertical = 0, vertical_units = 0, model = 0;
  for (std::size_t i = 0; i < keys; ++i) {
    const std::size_t at = 8 + 8 * i;
    const std::uint16_t id = readLE<std::uint16_t>(k, at), location = readLE<std::uint16_t>(k, at + 2);
    const std::uint16_t value = readLE<std::uint16_t>(k, at + 6);
    if (location != 0) continue;  // the keys read here are SHORT values held in the directory
    if (id == kModelType) model = value;
    if (id == kProjectedType || (id == kGeographicType && horizontal == 0)) horizontal = value;
    if (id == kVerticalType) vertical = value;
    if (id == kVerticalUnits) vertical_units = value;
  }
  if (model == 3) fail("GTModelTypeGeoKey 3 (geocentric) is not supported: give the CRS with --crs");
  for (const auto& [name, code] : {std::pair{"ProjectedCSTypeGeoKey/GeographicTypeGeoKey", horizontal},
                                   std::pair{"VerticalCSTypeGeoKey", vertical}}) {
    if (code == kUserDefined)
      fail(std::string(name) + " is 32767 (user-defined, parameters in other keys): not supported, give the CRS with --crs");
  }
  CloudCrs crs;
  if (horizontal == 0) return crs;  // only units or a model type: no CRS named
  crs.definition = "EPSG:" + std::to_string(horizontal) + (vertical ? "+" + std::to_string(vertical) : "");
  crs.source = "LAS GeoTIFF keys";
  if (!vertical && vertical_units) {
    crs.vertical_unit_m = unitMetres(vertical_units);
    if (crs.vertical_unit_m == 0.0) fail("VerticalUnitsGeoKey " + std::to_string(vertical_units) + " is not a known linear unit (9001, 9002, 9003)");
  }
  return crs;
}

CloudCrs fromWkt(const std::string& path, const Record& r) {
  std::string wkt(r.payload);
  wkt.resize(std::strlen(wkt.c_str()));  // NUL-terminated
  while (!wkt.empty() && (wkt.back() == ' ' || wkt.back() == '\n' || wkt.back() == '\r')) wkt.pop_back();
  if (wkt.empty()) throw std::runtime_error(path + ": OGC WKT CRS record (" + r.where + ") is empty");
  CloudCrs crs;
  crs.definition = wkt;
  crs.source = "LAS OGC WKT VLR";
  return crs;
}

}  // namespace

CloudCrs readLasCrs(const std::string& path, std::string_view file, unsigned minor, std::uint16_t header_size) {
  std::optional<Record> wkt, keys;
  for (Record& r : records(path, file, minor, header_size)) {
    if (r.user != kProjectionUser) continue;
    if (r.id == kWktRecord && !wkt) wkt = r;
    if (r.id == kGeoKeyDirectory && !keys) keys = r;
  }
  if (wkt) return fromWkt(path, *wkt);  // LAS 1.4 asks for WKT where both are present
  if (keys) return fromGeoKeys(path, *keys);
  return {};
}

}  // namespace mapping::detail
