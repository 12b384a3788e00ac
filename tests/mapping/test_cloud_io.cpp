#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapping/cloud_io.hpp"
#include "../support/las_file.hpp"

namespace {

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "cloud_io_" + name; }

std::string write(const std::string& name, const std::string& bytes) {
  const std::string path = tempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <class T>
std::string bytesOf(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof v);
}

/// Loading `path` fails with a std::runtime_error naming the file and containing `what`.
void expectError(const std::string& path, const std::string& what) {
  try {
    mapping::loadCloud(path);
    ADD_FAILURE() << path << ": loaded, expected an error containing '" << what << "'";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "'" << msg << "' lacks '" << what << "'";
  }
}

std::vector<Eigen::Vector3f> somePoints(std::size_t n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& q : p) q = {u(rng), u(rng), u(rng)};
  return p;
}

/// A LAS file of the given version and point format holding `pts` (scale 1 mm, offset).
std::string lasBytes(int minor, int format, const std::vector<Eigen::Vector3d>& pts) {
  static const std::uint16_t record[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  const std::uint16_t header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  std::string h(header, '\0');
  std::memcpy(&h[0], "LASF", 4);
  h[24] = 1;
  h[25] = char(minor);
  const auto put = [&](std::size_t at, auto v) { std::memcpy(&h[at], &v, sizeof v); };
  put(94, header);
  put(96, std::uint32_t(header));
  put(104, std::uint8_t(format));
  put(105, record[format]);
  put(107, std::uint32_t(format >= 6 ? 0 : pts.size()));
  const double scale = 0.001, offset[3] = {100.0, -200.0, 10.0};
  for (int i = 0; i < 3; ++i) {
    put(131 + 8 * i, scale);
    put(155 + 8 * i, offset[i]);
  }
  if (minor >= 4) put(247, std::uint64_t(pts.size()));
  std::string body;
  for (const auto& p : pts) {
    std::string r(record[format], '\0');
    for (int i = 0; i < 3; ++i) {
      const std::int32_t v = std::int32_t(std::lround((p[i] - offset[i]) / scale));
      std::memcpy(&r[4 * i], &v, 4);
    }
    body += r;
  }
  return h + body;
}

const char* kPcdHeader =
    "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
    "COUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n";

std::string pcdHeader(int points, const char* data, int width = -1) {
  char buf[512];
  std::snprintf(buf, sizeof buf, kPcdHeader, width < 0 ? points : width, points, data);
  return buf;
}

std::string floats(const std::vector<float>& v) { return std::string(reinterpret_cast<const char*>(v.data()), 4 * v.size()); }

}  // namespace

TEST(CloudIo, PcdPlyXyzRoundTrip) {
  const auto pts = somePoints(500);
  for (const char* ext : {".pcd", ".ply", ".xyz"}) {
    const std::string path = tempPath(std::string("round") + ext);
    mapping::saveCloud(path, pts);
    const mapping::LoadedCloud back = mapping::loadCloud(path);
    ASSERT_EQ(back.points.size(), pts.size()) << ext;
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(back.points[i], pts[i]) << ext << " point " << i;
    EXPECT_EQ(back.dropped_non_finite, 0u);
  }
  EXPECT_THROW(mapping::saveCloud(tempPath("x.obj"), pts), std::runtime_error);
  EXPECT_THROW(mapping::saveCloud(tempPath("x.pcd"), {}), std::runtime_error);
}

TEST(CloudIo, PcdAsciiAndDoubleFieldsLoadAndNonFiniteIsDropped) {
  const auto a = mapping::loadCloud(write("ascii.pcd", pcdHeader(3, "ascii") + "1 2 3\nnan 0 0\n4 5 6\n"));
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.dropped_non_finite, 1u);
  EXPECT_EQ(a.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(a.format, "pcd");
  const double d[] = {1.5, -2.5, 3.25, 7, 8, 9};
  const auto b = mapping::loadCloud(write(
      "double.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" +
                        std::string(reinterpret_cast<const char*>(d), sizeof d)));
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.points[0], Eigen::Vector3f(1.5f, -2.5f, 3.25f));
}

TEST(CloudIo, MalformedPcdFilesGetTheirErrors) {
  const std::string ten = floats(std::vector<float>(30, 1.f));
  expectError(write("lying.pcd", pcdHeader(100, "binary") + ten), "truncated");
  expectError(write("size.pcd", pcdHeader(10, "binary", 5) + ten), "differs from POINTS");
  expectError(write("empty.pcd", pcdHeader(0, "binary")), "empty cloud");
  expectError(write("ascii_short.pcd", pcdHeader(5, "ascii") + "1 2 3\n4 5 6\n"), "truncated");
  expectError(write("noxyz.pcd", "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n" + ten),
              "no x/y/z");
  expectError(write("sizes.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 10\nPOINTS 10\nDATA binary\n" + ten),
              "SIZE lists 2");
  expectError(write("nodata.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"), "lacks");
  expectError(write("garbage.pcd", std::string(300, '\x9c')), "not a PCD");
  expectError(write("comp_claim.pcd", pcdHeader(10, "binary_compressed") + bytesOf(std::uint32_t(5000)) +
                                          bytesOf(std::uint32_t(120)) + std::string(40, 'a')),
              "truncated");
  expectError(write("comp_size.pcd", pcdHeader(10, "binary_compressed") + bytesOf(std::uint32_t(4)) +
                                         bytesOf(std::uint32_t(999)) + std::string(4, 'a')),
              "unpacks to 999");
  // Sizes that add up, but the LZF stream inside is garbage: PCL's own error, caught.
  expectError(write("comp_garbage.pcd", pcdHeader(10, "binary_compressed") + bytesOf(std::uint32_t(40)) +
                                            bytesOf(std::uint32_t(120)) + std::string(40, '\xe0')),
              "PCL could not read");
  expectError(write("data.pcd", pcdHeader(10, "zip") + ten), "unknown DATA");
  expectError(tempPath("missing.pcd"), "cannot open");
}

TEST(CloudIo, PlyWithFacesLoadsAndMalformedPlyGetsItsErrors) {
  const std::string ascii =
      "ply\nformat ascii 1.0\ncomment a triangle\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 2.5\n3 0 1 2\n";
  const auto tri = mapping::loadCloud(write("tri.ply", ascii));
  ASSERT_EQ(tri.points.size(), 3u);
  EXPECT_EQ(tri.points[2], Eigen::Vector3f(0, 1, 2.5f));

  const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
  expectError(write("short.ply", head + "end_header\n" + floats(std::vector<float>(6, 1.f))), "truncated");
  expectError(write("noend.ply", head), "no end_header");
  expectError(write("noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float u\nend_header\n1\n"), "no x/y/z");
  expectError(write("novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n"), "no vertex");
  expectError(write("zero.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
              "empty cloud");
  expectError(write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"), "unknown PLY property type");
  expectError(write("format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
              "unknown PLY format");
  // A face list whose count claims more indices than the file holds.
  expectError(write("list.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                                    floats({1, 2, 3}) + std::string(1, '\xff') + std::string(8, '\0')),
              "truncated");
  expectError(write("notply.ply", "PLY?\n"), "not a PLY");
}

TEST(CloudIo, XyzAndCsvParseTheirColumns) {
  const auto xyz = mapping::loadCloud(write("a.xyz", "# comment\n1 2 3\n\n  4\t5   6 extra\n7,8,9\nnan 1 1\n"));
  ASSERT_EQ(xyz.points.size(), 3u);
  EXPECT_EQ(xyz.points[2], Eigen::Vector3f(7, 8, 9));
  EXPECT_EQ(xyz.dropped_non_finite, 1u);
  EXPECT_EQ(xyz.format, "xyz");
  const auto csv = mapping::loadCloud(write("a.csv", "intensity;\"X\";Y;Z\r\n0.5;1;2;3\r\n0.7;-4;5e1;+6\r\n"));
  ASSERT_EQ(csv.points.size(), 2u);
  EXPECT_EQ(csv.points[1], Eigen::Vector3f(-4, 50, 6));
  EXPECT_EQ(csv.format, "csv");
  const auto cc = mapping::loadCloud(write("cc.txt", "//X,Y,Z\n1,2,3\n"));
  EXPECT_EQ(cc.points[0], Eigen::Vector3f(1, 2, 3));

  expectError(write("bad.xyz", "1 2 3\n4 5 6\n7 eight 9\n"), "line 3: 'eight' is not a number");
  expectError(write("few.csv", "1,2,3\n4,5\n"), "line 2: 2 fields");
  expectError(write("header.csv", "a,b,c\n1,2,3\n"), "names no x, y and z");
  expectError(write("empty.xyz", ""), "empty cloud");
  expectError(write("nan.xyz", "nan nan nan\ninf 0 0\n"), "no finite point");
  expectError(write("binary.xyz", std::string("1 2 3\n\0\0\0", 9)), "binary data");
}

TEST(CloudIo, LasReadsVersionsAndFormatsWithScaleAndOffset) {
  const std::vector<Eigen::Vector3d> pts = {{101.5, -198.25, 12.125}, {99.0, -201.0, 9.5}};
  for (auto [minor, format] : {std::pair{2, 0}, {2, 3}, {3, 1}, {4, 6}, {4, 10}}) {
    const auto c = mapping::loadCloud(write("v.las", lasBytes(minor, format, pts)));
    SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
    ASSERT_EQ(c.points.size(), 2u);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(c.points[i].isApprox(pts[i].cast<float>(), 1e-6f)) << c.points[i].transpose();
    EXPECT_EQ(c.format, "las");
  }
}

TEST(CloudIo, MalformedLasFilesGetTheirErrors) {
  const std::vector<Eigen::Vector3d> pts = {{101.5, -198.25, 12.125}, {99.0, -201.0, 9.5}};
  const std::string good = lasBytes(2, 1, pts);
  expectError(write("trunc.las", good.substr(0, good.size() - 5)), "truncated");
  expectError(write("tiny.las", good.substr(0, 100)), "truncated");
  std::string s = good;
  s[0] = 'X';
  expectError(write("sig.las", s), "LASF");
  s = good;
  s[104] = char(0x81);  // LASzip's compression bit, but no LASzip VLR
  expectError(write("laz.las", s), "compressed (LAZ) point data without a LASzip VLR");
  expectError(write("cloud.laz", s), "without a LASzip VLR");
  s = good;
  s[105] = 10;
  s[106] = 0;
  expectError(write("reclen.las", s), "record length");
  s = good;
  s[25] = 9;
  expectError(write("ver.las", s), "version");
  expectError(write("empty.las", lasBytes(4, 6, {})), "empty cloud");
  s = good;
  std::memset(&s[131], 0, 8);
  expectError(write("scale.las", s), "scale");
}

// Random corruption of valid files of every format: an error or a cloud, never a crash or a
// hang (the sanitizer build runs this too).
TEST(CloudIo, CorruptedFilesNeverCrash) {
  const auto pts = somePoints(40);
  std::vector<std::pair<std::string, std::string>> seeds;
  for (const char* ext : {".pcd", ".ply", ".xyz"}) {
    const std::string path = tempPath(std::string("seed") + ext);
    mapping::saveCloud(path, pts);
    seeds.push_back({ext, readBytes(path)});
  }
  seeds.push_back({".pcd", pcdHeader(4, "ascii") + "1 2 3\n4 5 6\n7 8 9\n-1 -2 -3\n"});
  seeds.push_back({".ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "0 0 0\n1 0 0\n0 1 2.5\n3 0 1 2\n"});
  seeds.push_back({".csv", "i,x,y,z\n1,2,3,4\n5,6,7,8\n"});
  std::vector<Eigen::Vector3d> dpts;
  for (const auto& p : pts) dpts.push_back(p.cast<double>() + Eigen::Vector3d(100, -200, 10));
  seeds.push_back({".las", lasBytes(4, 6, dpts)});
  seeds.push_back({".las", lasBytes(2, 0, dpts)});
  std::mt19937 rng(42);
  int loaded = 0, rejected = 0;
  for (const auto& [ext, bytes] : seeds) {
    const char* env = std::getenv("NBV_FUZZ_ITERATIONS");  // more in a local run
    const int iterations = env ? std::atoi(env) : 60;
    for (int k = 0; k < iterations; ++k) {
      std::string b = bytes;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        switch (rng() % 3) {
          case 0: b[rng() % b.size()] = char(rng()); break;                    // flip a byte
          case 1: b.resize(rng() % b.size()); break;                             // truncate
          default: b[rng() % std::min<std::size_t>(b.size(), 400)] = char(rng()); // the header
        }
        if (b.empty()) break;
      }
      const std::string path = write("fuzz" + ext, b);
      try {
        mapping::loadCloud(path);
        ++loaded;
      } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
        ++rejected;
      }
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(loaded, 0);
}

TEST(CloudIo, BoxFilterAndUnknownFormats) {
  const std::string path = tempPath("box.xyz");
  mapping::saveCloud(path, {{0, 0, 0}, {5, 5, 5}, {20, 0, 0}});
  const auto in = mapping::loadCloud(path, Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(6, 6, 6)));
  EXPECT_EQ(in.points.size(), 2u);
  try {
    mapping::loadCloud(path, Eigen::AlignedBox3d(Eigen::Vector3d(50, 50, 50), Eigen::Vector3d(60, 60, 60)));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("none of its 3 points lies in the box"), std::string::npos) << e.what();
  }
  expectError(write("cloud.obj", "v 1 2 3\n"), "unknown cloud format");
}

// ---- georeferenced clouds (issue 33): double in, shifted, then float -------------------------

namespace {

/// An AHN-like tile excerpt: 200 points over 40 m x 30 m around RD New (121 900, 487 400),
/// heights near 11 m NAP, each on the millimetre grid a LAS file stores.
std::vector<Eigen::Vector3d> rdTile() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) pts.push_back({121880.0 + 2.001 * i, 487385.0 + 3.007 * j, 11.071 + 0.013 * i});
  return pts;
}

}  // namespace

TEST(CloudIo, FarCoordinatesAreShiftedBeforeFloatAndKeepTheirMillimetres) {
  const auto pts = rdTile();
  nbv_test::LasLayout layout;
  layout.offset = {0.0, 300000.0, 0.0};  // a writer's round offset, far from the points
  std::string text;
  for (const auto& p : pts) text += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  for (const std::string& path : {write("tile.las", nbv_test::lasFile(layout, pts)), write("tile.xyz", text)}) {
    SCOPED_TRACE(path);
    const mapping::LoadedCloud c = mapping::loadCloud(path);
    // The centre of the bounds, rounded; z lies near the file's origin and keeps its frame.
    EXPECT_EQ(c.shift, Eigen::Vector3d(std::round(121880.0 + 0.5 * 19 * 2.001), std::round(487385.0 + 0.5 * 9 * 3.007), 0.0));
    ASSERT_EQ(c.points.size(), pts.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < pts.size(); ++k) worst = std::max(worst, (c.points[k].cast<double>() + c.shift - pts[k]).norm());
    EXPECT_LT(worst, 1e-5) << "m: a float of the file coordinate itself is 3 cm off here";
    EXPECT_TRUE(c.file_box.min().isApprox(Eigen::Vector3d(121880.0, 487385.0, 11.071), 1e-12));
  }
}

TEST(CloudIo, CloudsNearTheOriginKeepTheirFrame) {
  const std::string path = tempPath("near.xyz");
  mapping::saveCloud(path, {{-4000, 0, 0}, {4000, 10, 3}});
  EXPECT_EQ(mapping::loadCloud(path).shift, Eigen::Vector3d::Zero());
  mapping::saveCloud(path, {{0, 0, 0}, {5000, 10, 3}});
  EXPECT_EQ(mapping::loadCloud(path).shift, Eigen::Vector3d(2500, 0, 0));
}

TEST(CloudIo, LasNamesItsCrsInGeoTiffKeysOrWkt) {
  const auto pts = rdTile();
  nbv_test::LasLayout ahn;  // LAS 1.2 as AHN writes it: projected CS and vertical CS keys
  ahn.vlrs = {{"LASF_Projection", 34735, nbv_test::geoKeyDirectory({{1024, 1}, {3072, 28992}, {3076, 9001}, {4096, 5709}, {4099, 9001}})}};
  mapping::LoadedCloud c = mapping::loadCloud(write("ahn.las", nbv_test::lasFile(ahn, pts)));
  EXPECT_EQ(c.crs.definition, "EPSG:28992+5709");
  EXPECT_EQ(c.crs.source, "LAS GeoTIFF keys");

  ahn.vlrs[0].payload = nbv_test::geoKeyDirectory({{1024, 1}, {3072, 2260}, {4099, 9003}});  // units only for z
  c = mapping::loadCloud(write("ft.las", nbv_test::lasFile(ahn, pts)));
  EXPECT_EQ(c.crs.definition, "EPSG:2260");
  EXPECT_DOUBLE_EQ(c.crs.vertical_unit_m, 1200.0 / 3937.0);

  const std::string wkt = "COMPD_CS[\"NAD83 / New York East (ftUS) + NAVD88 height (ftUS)\",AUTHORITY[\"EPSG\",\"0\"]]";
  nbv_test::LasLayout las14;
  las14.minor = 4;
  las14.format = 6;
  las14.vlrs = {{"LASF_Projection", 2112, wkt + std::string(1, '\0')}};
  c = mapping::loadCloud(write("wkt.las", nbv_test::lasFile(las14, pts)));
  EXPECT_EQ(c.crs.definition, wkt);
  EXPECT_EQ(c.crs.source, "LAS OGC WKT VLR");
  las14.evlrs = las14.vlrs;  // LAS 1.4 may keep it after the points
  las14.vlrs.clear();
  EXPECT_EQ(mapping::loadCloud(write("evlr.las", nbv_test::lasFile(las14, pts))).crs.definition, wkt);
  EXPECT_TRUE(mapping::loadCloud(write("none.las", nbv_test::lasFile({}, pts))).crs.empty());
}

TEST(CloudIo, MalformedCrsRecordsGetTheirErrors) {
  const auto pts = rdTile();
  nbv_test::LasLayout l;
  l.vlrs = {{"LASF_Projection", 34735, nbv_test::geoKeyDirectory({{3072, 32767}})}};
  expectError(write("user.las", nbv_test::lasFile(l, pts)), "ProjectedCSTypeGeoKey/GeographicTypeGeoKey is 32767");
  l.vlrs[0].payload = nbv_test::geoKeyDirectory({{3072, 28992}}).substr(0, 12);
  expectError(write("short.las", nbv_test::lasFile(l, pts)), "NumberOfKeys 1 needs 16 bytes, the record has 12");
  l.vlrs[0].payload = std::string("\x02\x00\x01\x00\x00\x00\x00\x00", 8);
  expectError(write("version.las", nbv_test::lasFile(l, pts)), "KeyDirectoryVersion 2");
  l.vlrs[0].payload = nbv_test::geoKeyDirectory({{3072, 28992}, {4099, 9100}});
  expectError(write("unit.las", nbv_test::lasFile(l, {pts[0], pts[1]})), "VerticalUnitsGeoKey 9100");
  l.vlrs = {{"LASF_Projection", 2112, std::string(3, '\0')}};
  expectError(write("wkt.las", nbv_test::lasFile(l, pts)), "OGC WKT CRS record (VLR 1 of 1) is empty");
  l.vlrs = {{"LASF_Projection", 34735, nbv_test::geoKeyDirectory({{3072, 28992}})}};
  std::string bytes = nbv_test::lasFile(l, pts);
  const std::uint16_t too_long = 60000;
  std::memcpy(&bytes[227 + 20], &too_long, 2);
  expectError(write("vlr.las", bytes), "VLR 1 of 1: record length 60000 runs past the end of the file");
}

TEST(CloudIo, GeoreferencedCloudsMoveToTheirCentreWhateverTheirSize) {
  // Degrees of longitude and latitude are small numbers, but a float holds 5.387° only to 5 cm.
  std::string text;
  for (int k = 0; k < 10; ++k) text += std::to_string(5.387 + 1e-5 * k) + " " + std::to_string(52.155 + 1e-5 * k) + " 3\n";
  const std::string path = write("degrees.xyz", text);
  EXPECT_EQ(mapping::loadCloud(path).shift, Eigen::Vector3d::Zero());
  const mapping::LoadedCloud c = mapping::loadCloud(path, mapping::FileFrame::Georeferenced);
  EXPECT_NEAR(c.shift.x(), 5.38705, 1e-3);
  EXPECT_EQ(c.shift.z(), 0.0);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(c.points[k].x() + c.shift.x(), 5.387 + 1e-5 * k, 1e-9);
}
