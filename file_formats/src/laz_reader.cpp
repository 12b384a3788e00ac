// The LAZ file around the items: the LASzip VLR, the chunk table, and the chunk loop
// (see laz.hpp). Every count and offset the file gives is checked against the file before
// anything is allocated or read by it.
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "file_formats/laz.hpp"
#include "laz_items.hpp"

namespace file_formats {

using laz::loadLE;

namespace {

constexpr std::uint16_t kLaszipRecordId = 22204;
constexpr std::uint32_t kVariableChunkSize = 0xFFFFFFFFu;
constexpr std::size_t kVlrHeaderBytes = 54;
constexpr std::size_t kLaszipVlrBytes = 34;  // before the items, 6 bytes each
// An arithmetic coder spends a small fraction of a bit on a field that keeps its value, but
// never nothing: LASzip codes a chunk of 50,000 identical points (every field constant, the
// most a file can compress) in about 310 bytes, 160 points a byte. A chunk that claims more
// than 1024 a byte lies (and would cost time and memory for points that are not there).
constexpr std::uint64_t kMaxPointsPerByte = 1024;

enum Compressor : std::uint16_t { kNone = 0, kPointwise = 1, kPointwiseChunked = 2, kLayeredChunked = 3 };

/// The items of point format f before any extra bytes, and their sizes.
std::vector<LazItem> standardItems(std::uint8_t f) {
  using namespace laz;
  switch (f) {
    case 0: return {{kPoint10, 20, 0}};
    case 1: return {{kPoint10, 20, 0}, {kGpsTime11, 8, 0}};
    case 2: return {{kPoint10, 20, 0}, {kRgb12, 6, 0}};
    case 3: return {{kPoint10, 20, 0}, {kGpsTime11, 8, 0}, {kRgb12, 6, 0}};
    case 4: return {{kPoint10, 20, 0}, {kGpsTime11, 8, 0}, {kWavePacket13, 29, 0}};
    case 5: return {{kPoint10, 20, 0}, {kGpsTime11, 8, 0}, {kRgb12, 6, 0}, {kWavePacket13, 29, 0}};
    case 6: return {{kPoint14, 30, 0}};
    case 7: return {{kPoint14, 30, 0}, {kRgb14, 6, 0}};
    case 8: return {{kPoint14, 30, 0}, {kRgbNir14, 8, 0}};
    case 9: return {{kPoint14, 30, 0}, {kWavePacket14, 29, 0}};
    default: return {{kPoint14, 30, 0}, {kRgbNir14, 8, 0}, {kWavePacket14, 29, 0}};
  }
}

std::string describe(const LazItem& i) {
  return laz::itemName(i.type) + " (" + std::to_string(i.size) + " bytes)";
}

}  // namespace

LazReader::LazReader(std::string path, std::string_view file, const LasPointData& las)
    : path_(std::move(path)),
      file_(file),
      point_format_(las.point_format),
      record_length_(las.record_length),
      point_count_(las.point_count) {
  readLaszipVlr(file, las);
  checkItems(las);
  if (compressor_ == kPointwise) {
    // One stream from the point data to the end, no chunk table.
    const std::uint64_t bytes = file.size() > las.point_offset ? file.size() - las.point_offset : 0;
    locateChunks({bytes}, {point_count_}, las.point_offset, file.size());
  } else {
    readChunkTable(file, las);
  }
}

void LazReader::fail(const std::string& what) const { throw std::runtime_error(path_ + ": " + what); }

void LazReader::readLaszipVlr(std::string_view file, const LasPointData& las) {
  // VLRs lie between the header and the point data (which may claim to start past the end).
  const std::size_t vlrs_end = std::min<std::size_t>(las.point_offset, file.size());
  std::size_t at = las.header_size;
  for (std::uint32_t v = 0; v < las.vlr_count; ++v) {
    if (at + kVlrHeaderBytes > vlrs_end)
      fail("VLR " + std::to_string(v + 1) + " of " + std::to_string(las.vlr_count) +
           " runs past the offset to point data or the end of the file");
    const std::string_view user_id = file.substr(at + 2, 16);
    const auto record_id = loadLE<std::uint16_t>(reinterpret_cast<const std::uint8_t*>(file.data() + at + 18));
    const auto length = loadLE<std::uint16_t>(reinterpret_cast<const std::uint8_t*>(file.data() + at + 20));
    const std::size_t body = at + kVlrHeaderBytes;
    if (body + length > vlrs_end)
      fail("VLR " + std::to_string(v + 1) + " (" + std::to_string(length) +
           " bytes) runs past the offset to point data or the end of the file");
    if (user_id.substr(0, user_id.find('\0')) == "laszip encoded" && record_id == kLaszipRecordId) {
      const auto* b = reinterpret_cast<const std::uint8_t*>(file.data() + body);
      if (length < kLaszipVlrBytes) fail("the LASzip VLR has " + std::to_string(length) + " bytes, fewer than 34");
      compressor_ = loadLE<std::uint16_t>(b);
      const auto coder = loadLE<std::uint16_t>(b + 2);
      chunk_size_ = loadLE<std::uint32_t>(b + 12);
      const auto n = loadLE<std::uint16_t>(b + 32);
      if (kLaszipVlrBytes + 6u * n > length)
        fail("the LASzip VLR lists " + std::to_string(n) + " items in " + std::to_string(length) + " bytes");
      if (compressor_ < kPointwise || compressor_ > kLayeredChunked)
        fail("unknown LASzip compressor " + std::to_string(compressor_) +
             " (1 pointwise, 2 pointwise chunked, 3 layered chunked)");
      if (coder != 0) fail("unknown LASzip coder " + std::to_string(coder) + " (0: arithmetic)");
      if (chunk_size_ == 0 && compressor_ != kPointwise) fail("the LASzip VLR's chunk size is 0");
      for (std::uint16_t i = 0; i < n; ++i) {
        const std::uint8_t* item = b + kLaszipVlrBytes + 6u * i;
        items_.push_back({loadLE<std::uint16_t>(item), loadLE<std::uint16_t>(item + 2), loadLE<std::uint16_t>(item + 4)});
      }
      return;
    }
    at = body + length;
  }
  fail("compressed (LAZ) point data without a LASzip VLR (user 'laszip encoded', record 22204)");
}

void LazReader::checkItems(const LasPointData& las) const {
  const std::vector<LazItem> standard = standardItems(point_format_);
  const bool layered = point_format_ >= 6;
  if (layered != (compressor_ == kLayeredChunked))
    fail("point format " + std::to_string(point_format_) + " with LASzip compressor " + std::to_string(compressor_) +
         (layered ? " (formats 6-10 need the layered compressor 3)" : " (formats 0-5 need compressor 1 or 2)"));
  std::size_t i = 0, total = 0;
  for (; i < items_.size(); ++i) {
    const LazItem& item = items_[i];
    const std::string where = "LASzip item " + std::to_string(i + 1) + " of " + std::to_string(items_.size()) + ": ";
    if (i < standard.size() && (item.type != standard[i].type || item.size != standard[i].size))
      fail(where + describe(item) + ": point format " + std::to_string(point_format_) + " needs " +
           describe(standard[i]));
    if (i >= standard.size() && item.type != (layered ? laz::kByte14 : laz::kByte))
      fail(where + describe(item) + ": only extra bytes (" + (layered ? "BYTE14" : "BYTE") + ") may follow " +
           laz::itemName(standard.back().type));
    total += item.size;
    try {  // a version or type the decompressors do not know
      if (compressor_ == kLayeredChunked) {
        laz::makeLayeredItem(item);
      } else {
        laz::makePointwiseItem(item);
      }
    } catch (const std::runtime_error& e) {
      fail(where + e.what());
    }
  }
  if (items_.size() < standard.size())
    fail("the LASzip VLR has " + std::to_string(items_.size()) + " items, point format " +
         std::to_string(point_format_) + " needs " + std::to_string(standard.size()));
  if (total != las.record_length)
    fail("the LASzip items hold " + std::to_string(total) + " bytes, the header's point record " +
         std::to_string(las.record_length));
}

void LazReader::readChunkTable(std::string_view file, const LasPointData& las) {
  const std::uint64_t chunks_start = std::uint64_t(las.point_offset) + 8;
  if (chunks_start > file.size()) fail("truncated: no chunk table offset after the offset to point data");
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(file.data());
  auto table = loadLE<std::int64_t>(bytes + las.point_offset);
  if (table == -1 && file.size() >= chunks_start + 8)  // written by a streaming compressor: at the end
    table = loadLE<std::int64_t>(bytes + file.size() - 8);
  if (table < std::int64_t(chunks_start) || std::uint64_t(table) + 8 > file.size())
    fail("the chunk table's offset " + std::to_string(table) + " lies outside the point data (" +
         std::to_string(chunks_start) + " to " + std::to_string(file.size()) + " bytes; truncated file?)");
  const auto version = loadLE<std::uint32_t>(bytes + table);
  const auto n = loadLE<std::uint32_t>(bytes + table + 4);
  if (version != 0) fail("unknown chunk table version " + std::to_string(version) + " (0)");
  // Every chunk holds at least one byte, so no more chunks than bytes before the table.
  if (n == 0 || n > std::uint64_t(table) - chunks_start)
    fail("the chunk table counts " + std::to_string(n) + " chunks in " + std::to_string(table - chunks_start) +
         " bytes of point data");
  std::vector<std::uint64_t> sizes(n), counts(n, chunk_size_);
  try {
    laz::ArithmeticDecoder dec(laz::ByteReader(bytes + table + 8, bytes + file.size()));
    laz::IntegerDecoder ic(32, 2);
    std::int32_t count = 0, size = 0;  // each predicted by the one before
    for (std::uint32_t i = 0; i < n; ++i) {
      if (chunk_size_ == kVariableChunkSize) counts[i] = std::uint32_t(count = ic.decode(dec, count, 0));
      sizes[i] = std::uint32_t(size = ic.decode(dec, size, 1));
    }
  } catch (const laz::Truncated&) {
    fail("truncated: the chunk table of " + std::to_string(n) + " chunks ends early");
  }
  if (chunk_size_ != kVariableChunkSize) {  // all full but the last
    const std::uint64_t full = std::uint64_t(n - 1) * chunk_size_;
    if (point_count_ <= full || point_count_ - full > chunk_size_)
      fail("the header counts " + std::to_string(point_count_) + " points, " + std::to_string(n) +
           " chunks of " + std::to_string(chunk_size_) + " hold " + std::to_string(full + 1) + " to " +
           std::to_string(full + chunk_size_));
    counts.back() = point_count_ - full;
  }
  locateChunks(sizes, counts, chunks_start, std::uint64_t(table));
}

void LazReader::locateChunks(const std::vector<std::uint64_t>& sizes, const std::vector<std::uint64_t>& counts,
                             std::uint64_t first_offset, std::uint64_t end) {
  const std::size_t n = sizes.size();
  std::uint64_t offset = first_offset, first_point = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string chunk = "chunk " + std::to_string(i + 1) + " of " + std::to_string(n) + ": ";
    if (counts[i] == 0) fail(chunk + "the chunk table counts 0 points");
    if (sizes[i] < record_length_)
      fail(chunk + std::to_string(sizes[i]) + " bytes, less than its first point's " + std::to_string(record_length_));
    if (counts[i] > sizes[i] * kMaxPointsPerByte)
      fail(chunk + std::to_string(counts[i]) + " points in " + std::to_string(sizes[i]) +
           " bytes: more than LASzip can code");
    if (offset + sizes[i] > end)  // the chunk table (or the file) ends the point data
      fail(chunk + "truncated (needs " + std::to_string(sizes[i]) + " bytes, " +
           std::to_string(offset < end ? end - offset : 0) + " left)");
    chunks_.push_back({offset, sizes[i], first_point, counts[i]});
    offset += sizes[i];
    first_point += counts[i];
  }
  if (first_point != point_count_)
    fail("the header counts " + std::to_string(point_count_) + " points, the chunk table " +
         std::to_string(first_point));
}

template <class Sink>
void LazReader::decodeChunk(std::size_t k, LazFields fields, Sink&& sink) const {
  const Chunk& chunk = chunks_.at(k);
  const auto* begin = reinterpret_cast<const std::uint8_t*>(file_.data()) + chunk.offset;
  std::vector<std::size_t> offsets;  // of each item in the record
  std::size_t at = 0;
  for (const LazItem& item : items_) {
    offsets.push_back(at);
    at += item.size;
  }
  try {
    laz::ByteReader in(begin, begin + chunk.bytes);
    const std::uint8_t* first = in.take(record_length_, "the first point");
    std::vector<std::uint8_t> record(first, first + record_length_);
    sink(0, record.data());
    if (compressor_ == kLayeredChunked) {
      const std::uint32_t count = in.u32("the point count");
      if (count != chunk.points)
        throw std::runtime_error("holds " + std::to_string(count) + " points, the chunk table says " +
                                 std::to_string(chunk.points));
      std::vector<std::unique_ptr<laz::LayeredItem>> items;
      for (const LazItem& item : items_) items.push_back(laz::makeLayeredItem(item));
      for (auto& item : items) item->readLayerSizes(in);
      unsigned context = 0;  // the scanner channel, as POINT14 hands it on
      for (std::size_t i = 0; i < items.size(); ++i) items[i]->initLayers(in, first + offsets[i], context, fields);
      for (std::uint64_t p = 1; p < chunk.points; ++p) {
        context = 0;
        for (std::size_t i = 0; i < items.size(); ++i) items[i]->decode(record.data() + offsets[i], context);
        sink(p, record.data());
      }
    } else {
      std::vector<std::unique_ptr<laz::PointwiseItem>> items;
      for (std::size_t i = 0; i < items_.size(); ++i) {
        items.push_back(laz::makePointwiseItem(items_[i]));
        items.back()->init(first + offsets[i]);
      }
      if (chunk.points < 2) return;
      laz::ArithmeticDecoder dec(in);
      for (std::uint64_t p = 1; p < chunk.points; ++p) {
        for (std::size_t i = 0; i < items.size(); ++i) items[i]->decode(dec, record.data() + offsets[i]);
        sink(p, record.data());
      }
    }
  } catch (const laz::Truncated& e) {
    fail("chunk " + std::to_string(k + 1) + " of " + std::to_string(chunks_.size()) + " (" +
         std::to_string(chunk.bytes) + " bytes at " + std::to_string(chunk.offset) + "): truncated: " + e.what());
  } catch (const std::runtime_error& e) {
    fail("chunk " + std::to_string(k + 1) + " of " + std::to_string(chunks_.size()) + ": " + e.what());
  }
}

void LazReader::decodeRecords(std::size_t chunk, std::uint8_t* records) const {
  decodeChunk(chunk, LazFields::All, [&](std::uint64_t p, const std::uint8_t* record) {
    std::memcpy(records + p * record_length_, record, record_length_);
  });
}

void LazReader::decodePoints(std::size_t chunk, LazPoint* points) const {
  const bool legacy = point_format_ < 6;
  decodeChunk(chunk, LazFields::XyzClassification, [&](std::uint64_t p, const std::uint8_t* record) {
    points[p] = {loadLE<std::int32_t>(record), loadLE<std::int32_t>(record + 4), loadLE<std::int32_t>(record + 8),
                 legacy ? std::uint8_t(record[15] & 0x1Fu) : record[16]};
  });
}

}  // namespace file_formats
