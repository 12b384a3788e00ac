// LAZ decoding against independent implementations. The fixtures (tests/file_formats/laz/data)
// were written by LASzip 3.5.1 itself: survey-like points (clusters of ground, roofs and
// trees; up to 15 returns; scan angle, intensity, GPS time with flight-line jumps, RGB, NIR,
// extra bytes; one or four scanner channels) in point formats 0-3 and 6-8, chunks of 400
// with a partial last one, variable chunks, item versions 1-4, compressors 1-3; and two files
// of 200,000 identical points (the most a file compresses: 160 points a byte). The LAS they
// are compared with is the same file decoded by laz-perf (the CTest fixture
// laz.reference.lazperf runs it) or, where laz-perf has no decoder (item versions 1 and 4,
// compressor 1), the LAS that LASzip wrote from the same points, committed beside the LAZ.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "file_formats/laz.hpp"
#include "mapping/cloud_io.hpp"

namespace {

namespace fs = std::filesystem;
using file_formats::LasPointData;
using file_formats::LazPoint;
using file_formats::LazReader;

const fs::path kData = NBV_LAZ_DATA_DIR;
const fs::path kReference = NBV_LAZ_REFERENCE_DIR;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return {std::istreambuf_iterator<char>(in), {}};
}

template <class T>
T at(const std::string& b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof v);
  return v;
}
template <class T>
void put(std::string& b, std::size_t offset, T v) {
  std::memcpy(&b[offset], &v, sizeof v);
}

/// The LAS header fields a LazReader takes (LAS 1.0-1.4 layout).
LasPointData pointData(const std::string& b) {
  LasPointData d;
  d.header_size = at<std::uint16_t>(b, 94);
  d.point_offset = at<std::uint32_t>(b, 96);
  d.vlr_count = at<std::uint32_t>(b, 100);
  d.point_format = std::uint8_t(b[104]) & 0x3F;
  d.record_length = at<std::uint16_t>(b, 105);
  d.point_count = at<std::uint32_t>(b, 107);
  if (b[25] >= 4 && (d.point_count == 0 || d.point_format >= 6)) d.point_count = at<std::uint64_t>(b, 247);
  return d;
}

/// The fixture's uncompressed twin: LASzip's own LAS where committed, else laz-perf's decoding.
fs::path referenceOf(const std::string& stem) {
  const fs::path committed = kData / (stem + ".las");
  return fs::exists(committed) ? committed : kReference / (stem + ".las");
}

std::vector<std::uint8_t> decodeAllRecords(const LazReader& laz, const LasPointData& d) {
  std::vector<std::uint8_t> records(std::size_t(d.point_count) * d.record_length);
  for (std::size_t k = 0; k < laz.chunkCount(); ++k)
    laz.decodeRecords(k, records.data() + laz.chunkFirstPoint(k) * d.record_length);
  return records;
}

const std::vector<std::string> kFixtures = {
    "f0",           "f1",      "f1_extra3",           "f1_pointwise",  "f1_v1_extra2",          "f2",
    "f3",           "f3_v1",   "f3_variable",         "f6",            "f6_4channels",          "f7",
    "f7_4channels_extra2",     "f7_variable_4channels", "f8",          "f8_4channels_v4",
    "f1_constant",  "f6_constant"};  // 200,000 identical points: the most a file compresses

class LazFixture : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    path_ = (kData / (GetParam() + ".laz")).string();
    laz_bytes_ = readFile(path_);
    las_bytes_ = readFile(referenceOf(GetParam()));
    d_ = pointData(laz_bytes_);
    ASSERT_EQ(pointData(las_bytes_).point_count, d_.point_count);
    ASSERT_EQ(pointData(las_bytes_).record_length, d_.record_length);
  }
  const std::uint8_t* lasRecord(std::uint64_t p) const {
    return reinterpret_cast<const std::uint8_t*>(las_bytes_.data()) + pointData(las_bytes_).point_offset +
           p * d_.record_length;
  }
  std::string path_, laz_bytes_, las_bytes_;
  LasPointData d_;
};

TEST_P(LazFixture, EveryRecordEqualsTheSameFileWrittenAsLas) {
  const LazReader laz(path_, laz_bytes_, d_);
  const std::vector<std::uint8_t> records = decodeAllRecords(laz, d_);
  std::size_t differing = 0;
  for (std::uint64_t p = 0; p < d_.point_count; ++p)
    if (std::memcmp(records.data() + p * d_.record_length, lasRecord(p), d_.record_length) != 0 && differing++ < 3)
      ADD_FAILURE() << GetParam() << ": point " << p << " differs";
  EXPECT_EQ(differing, 0u);
}

TEST_P(LazFixture, XyzAndClassificationAloneEqualTheLasFile) {
  const LazReader laz(path_, laz_bytes_, d_);
  std::vector<LazPoint> points(d_.point_count);
  for (std::size_t k = 0; k < laz.chunkCount(); ++k) laz.decodePoints(k, points.data() + laz.chunkFirstPoint(k));
  std::set<unsigned> classes;
  for (std::uint64_t p = 0; p < d_.point_count; ++p) {
    const std::uint8_t* r = lasRecord(p);
    const unsigned cls = d_.point_format < 6 ? r[15] & 0x1Fu : r[16];
    classes.insert(cls);
    ASSERT_EQ(std::memcmp(&points[p].x, r, 4), 0) << "point " << p;
    ASSERT_EQ(std::memcmp(&points[p].y, r + 4, 4), 0) << "point " << p;
    ASSERT_EQ(std::memcmp(&points[p].z, r + 8, 4), 0) << "point " << p;
    ASSERT_EQ(points[p].classification, cls) << "point " << p;
  }
  if (GetParam().find("constant") == std::string::npos) {
    EXPECT_GE(classes.size(), 4u) << "the fixture should hold several classes";
  }
}

TEST_P(LazFixture, ChunksDecodeAloneInAnyOrder) {
  const LazReader laz(path_, laz_bytes_, d_);
  const std::vector<std::uint8_t> in_order = decodeAllRecords(laz, d_);
  std::vector<std::uint8_t> backwards(in_order.size());
  for (std::size_t k = laz.chunkCount(); k-- > 0;) {
    const LazReader alone(path_, laz_bytes_, d_);  // a fresh reader: no state carried between chunks
    alone.decodeRecords(k, backwards.data() + alone.chunkFirstPoint(k) * d_.record_length);
  }
  EXPECT_EQ(backwards, in_order);
}

TEST_P(LazFixture, LoadCloudReadsTheLazAsTheLasFile) {
  const fs::path las_copy = fs::temp_directory_path() / ("nbv_laz_" + GetParam() + ".las");
  fs::copy_file(referenceOf(GetParam()), las_copy, fs::copy_options::overwrite_existing);
  const mapping::LoadedCloud from_laz = mapping::loadCloud(path_);
  const mapping::LoadedCloud from_las = mapping::loadCloud(las_copy.string());
  fs::remove(las_copy);
  EXPECT_EQ(from_laz.format, "laz");
  EXPECT_EQ(from_las.format, "las");
  ASSERT_EQ(from_laz.points.size(), d_.point_count);
  EXPECT_EQ(from_laz.points, from_las.points);
}

INSTANTIATE_TEST_SUITE_P(LasZipWritten, LazFixture, ::testing::ValuesIn(kFixtures),
                         [](const auto& info) { return info.param; });

// What the fixtures cover, so that a regenerated set cannot quietly lose a case.
TEST(LazFixtures, CoverFormatsCompressorsItemVersionsAndChunkings) {
  std::set<unsigned> formats, compressors, versions, channels;
  bool partial_last = false, variable = false, extra_bytes = false, pointwise_and_chunked = false;
  for (const std::string& stem : kFixtures) {
    const std::string path = (kData / (stem + ".laz")).string();
    const std::string b = readFile(path);
    const LasPointData d = pointData(b);
    const LazReader laz(path, b, d);
    formats.insert(d.point_format);
    compressors.insert(laz.compressor());
    for (const auto& item : laz.items()) versions.insert(item.version);
    for (const auto& item : laz.items()) extra_bytes |= item.type == 0 || item.type == 14;
    variable |= laz.chunkSize() == 0xFFFFFFFFu && laz.chunkCount() >= 3;
    if (laz.compressor() != 1 && laz.chunkSize() != 0xFFFFFFFFu && laz.chunkCount() >= 3) {
      pointwise_and_chunked = true;
      partial_last |= laz.chunkPoints(laz.chunkCount() - 1) < laz.chunkSize();
    }
    if (d.point_format >= 6) {
      const std::string las = readFile(referenceOf(stem));
      for (std::uint64_t p = 0; p < d.point_count; ++p)
        channels.insert((std::uint8_t(las[pointData(las).point_offset + p * d.record_length + 15]) >> 4) & 3u);
    }
  }
  EXPECT_EQ(formats, (std::set<unsigned>{0, 1, 2, 3, 6, 7, 8}));
  EXPECT_EQ(compressors, (std::set<unsigned>{1, 2, 3}));
  EXPECT_EQ(versions, (std::set<unsigned>{1, 2, 3, 4}));
  EXPECT_EQ(channels, (std::set<unsigned>{0, 1, 2, 3}));
  EXPECT_TRUE(partial_last && variable && extra_bytes && pointwise_and_chunked);
}

// --- bad LAZ: a clear error naming the file (and the chunk), never a crash -------------------

/// Offset of the LASzip VLR's payload (compressor, coder, ..., items).
std::size_t laszipVlr(const std::string& b) {
  const std::size_t user_id = b.find("laszip encoded");
  if (user_id == std::string::npos) throw std::runtime_error("no LASzip VLR");
  return user_id - 2 + 54;
}

/// The error a LazReader gives on `bytes` (opening it and decoding every chunk), or "".
std::string errorOf(const std::string& path, const std::string& bytes) {
  try {
    const LasPointData d = pointData(bytes);
    const LazReader laz(path, bytes, d);
    decodeAllRecords(laz, d);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void expectError(const std::string& bytes, const std::vector<std::string>& fragments, const char* name = "bad.laz") {
  const std::string message = errorOf(name, bytes);
  ASSERT_FALSE(message.empty()) << "no error";
  EXPECT_EQ(message.rfind(std::string(name) + ": ", 0), 0u) << message;
  for (const std::string& f : fragments) EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' not in: " << message;
}

class BadLaz : public ::testing::Test {
 protected:
  std::string f1 = readFile(kData / "f1.laz");  // format 1, compressor 2, 4 chunks of 400
  std::string f7 = readFile(kData / "f7.laz");  // format 7, compressor 3, 4 chunks of 400
  std::uint32_t pointOffset(const std::string& b) const { return at<std::uint32_t>(b, 96); }
  std::uint64_t tableOffset(const std::string& b) const { return at<std::uint64_t>(b, pointOffset(b)); }
};

TEST_F(BadLaz, TheFixturesThemselvesDecode) {
  EXPECT_EQ(errorOf("f1.laz", f1), "");
  EXPECT_EQ(errorOf("f7.laz", f7), "");
}

TEST_F(BadLaz, AFileCutShortLosesItsChunkTable) {
  expectError(f1.substr(0, f1.size() * 2 / 3), {"chunk table's offset", "truncated file?"});
}

TEST_F(BadLaz, AChunkCutShortIsNamed) {
  // Chunk 3's second half is gone; the chunk table moved up behind it.
  const std::uint64_t table = tableOffset(f1);
  const std::size_t cut = std::size_t(pointOffset(f1) + 8 + (table - pointOffset(f1) - 8) * 5 / 8);
  std::string b = f1.substr(0, cut) + f1.substr(std::size_t(table));
  put<std::uint64_t>(b, pointOffset(b), cut);
  expectError(b, {"chunk 3 of 4: truncated (needs", "bytes,", "left)"});
}

TEST_F(BadLaz, AChunkTableOffsetThatLies) {
  std::string b = f1;
  put<std::uint64_t>(b, pointOffset(b), b.size() + 100);
  expectError(b, {"chunk table's offset " + std::to_string(b.size() + 100), "lies outside"});
  put<std::uint64_t>(b, pointOffset(b), 12);
  expectError(b, {"chunk table's offset 12 lies outside"});
  put<std::uint64_t>(b, pointOffset(b), pointOffset(b) + 8 + 100);  // inside the first chunk
  const std::string message = errorOf("bad.laz", b);
  EXPECT_NE(message.find("bad.laz: "), std::string::npos) << message;
  EXPECT_TRUE(message.find("chunk table") != std::string::npos || message.find("chunk ") != std::string::npos)
      << message;
}

TEST_F(BadLaz, UnknownCompressorCoderItemOrVersion) {
  const std::size_t vlr = laszipVlr(f1);
  std::string b = f1;
  put<std::uint16_t>(b, vlr, 7);
  expectError(b, {"unknown LASzip compressor 7"});
  b = f1;
  put<std::uint16_t>(b, vlr + 2, 1);
  expectError(b, {"unknown LASzip coder 1"});
  b = f1;
  put<std::uint16_t>(b, vlr + 34 + 4, 9);  // item 1's version
  expectError(b, {"LASzip item 1 of 2", "POINT10", "version 9 is not supported"});
  b = f1;
  put<std::uint16_t>(b, vlr + 34 + 6, 99);  // item 2's type
  expectError(b, {"LASzip item 2 of 2", "type 99", "needs GPSTIME11"});
  b = f7;
  put<std::uint16_t>(b, laszipVlr(b), 2);  // format 7 with the point-wise compressor
  expectError(b, {"formats 6-10 need the layered compressor 3"});
  b = f1;
  b[b.find("laszip encoded")] = 'L';
  expectError(b, {"without a LASzip VLR"});
}

TEST_F(BadLaz, AHeaderPointCountThatLies) {
  std::string b = f1;
  put<std::uint32_t>(b, 107, 1300 + 1000);
  expectError(b, {"the header counts 2300 points, 4 chunks of 400 hold 1201 to 1600"});
  put<std::uint32_t>(b, 107, 1300 - 500);
  expectError(b, {"the header counts 800 points"});
  b = f7;  // LAS 1.4: the 64-bit count; every layered chunk also says how many points it holds
  put<std::uint64_t>(b, 247, 1300 - 1);
  expectError(b, {"chunk 4 of 4: holds 100 points, the chunk table says 99"});
}

TEST_F(BadLaz, AChunkTableCountThatDisagrees) {
  std::string b = f1;
  put<std::uint32_t>(b, std::size_t(tableOffset(b)) + 4, 3);
  expectError(b, {"the header counts 1300 points, 3 chunks of 400 hold 801 to 1200"});
  put<std::uint32_t>(b, std::size_t(tableOffset(b)) + 4, 5);
  expectError(b, {"chunk"});
  put<std::uint32_t>(b, std::size_t(tableOffset(b)) + 4, 4000000000u);
  expectError(b, {"the chunk table counts 4000000000 chunks"});
  put<std::uint32_t>(b, std::size_t(tableOffset(b)), 1);
  expectError(b, {"unknown chunk table version 1"});
}

TEST_F(BadLaz, ALayerSizeThatLies) {
  std::string b = f7;
  // Chunk 1: the first point raw (36 bytes), the point count, then 9 + 1 layer sizes.
  const std::size_t sizes = pointOffset(b) + 8 + 36 + 4;
  put<std::uint32_t>(b, sizes + 4, 1000000);  // the z layer
  expectError(b, {"chunk 1 of 4", "truncated", "the z layer needs 1000000 bytes"});
}

TEST_F(BadLaz, LoadCloudNamesTheFirstBadChunkWhateverThreadDecodedIt) {
  const LasPointData d = pointData(f7);
  const LazReader good("f7.laz", f7, d);
  std::string b = f7;
  for (std::size_t k : {3u, 1u})  // the point counts of chunks 2 and 4 lie
    put<std::uint32_t>(b, std::size_t(good.chunkOffset(k)) + d.record_length, 7);
  const fs::path path = fs::temp_directory_path() / "nbv_laz_two_bad_chunks.laz";
  std::ofstream(path, std::ios::binary) << b;
  try {
    mapping::loadCloud(path.string());
    ADD_FAILURE() << "loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": chunk 2 of 4: holds 7 points, the chunk table says 400"),
              std::string::npos)
        << e.what();
  }
  fs::remove(path);
}

// Random damage inside the chunks: an error or points, never a crash or a hang (ASan runs this).
TEST_F(BadLaz, RandomDamageInsideChunksNeverCrashes) {
  std::uint32_t state = 12345;
  const auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (const std::string* good : {&f1, &f7}) {
    const std::size_t begin = pointOffset(*good) + 8, end = std::size_t(tableOffset(*good));
    int errors = 0;
    for (int trial = 0; trial < 60; ++trial) {
      std::string b = *good;
      for (int k = 0; k < 1 + trial % 8; ++k) b[begin + next() % (end - begin)] = char(next());
      const std::string message = errorOf("damaged.laz", b);
      if (!message.empty()) {
        ++errors;
        EXPECT_EQ(message.rfind("damaged.laz: ", 0), 0u) << message;
      }
    }
    EXPECT_GT(errors, 0) << "damage should be noticed at least sometimes";
  }
}

}  // namespace
