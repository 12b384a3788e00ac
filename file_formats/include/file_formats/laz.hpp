#pragma once
// LAZ: LAS point data compressed by LASzip. What surveys ship: point formats 0-3 (items
// POINT10, GPSTIME11, RGB12 and extra BYTEs, item versions 1 and 2, compressors 1
// "pointwise" and 2 "pointwise chunked") and 6-8 (POINT14, RGB14, RGBNIR14, BYTE14, item
// versions 3 and 4, compressor 3 "layered chunked"). Standard library only; the LAS header
// itself is read by the caller (mapping's LAS reader).
//
// A LAZ file is a LAS file whose point format byte has bit 7 set and whose VLRs hold the
// LASzip VLR (user "laszip encoded", record 22204: compressor, coder, chunk size, the
// items). At the point data offset an int64 gives the chunk table's offset; the chunks
// follow. The chunk table (version 0, chunk count, then each chunk's byte size, and its
// point count where chunks vary in size, arithmetic coded) locates every chunk, so that
// chunks decode independently: on several threads at once, or one alone.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace file_formats {

/// The LAS header's values a LAZ reader needs, as the caller read and checked them.
struct LasPointData {
  std::uint16_t header_size = 0;    ///< bytes of the public header block
  std::uint32_t vlr_count = 0;      ///< variable length records after the header
  std::uint32_t point_offset = 0;   ///< offset to point data
  std::uint8_t point_format = 0;    ///< 0-10, the compression bits (6, 7) cleared
  std::uint16_t record_length = 0;  ///< bytes of one point record
  std::uint64_t point_count = 0;    ///< points the header counts
};

/// One item of the LASzip VLR: LASzip's type number, its bytes in the record, its version.
struct LazItem {
  std::uint16_t type = 0;
  std::uint16_t size = 0;
  std::uint16_t version = 0;
};

/// What of a point to decode.
enum class LazFields {
  All,                ///< every byte of the record
  XyzClassification,  ///< x, y, z and classification (layered chunks skip the other layers)
};

/// A point's coordinates as stored (scaled integers) and its classification (formats 0-5:
/// the low 5 bits of the classification byte; 6-10: the whole byte).
struct LazPoint {
  std::int32_t x = 0, y = 0, z = 0;
  std::uint8_t classification = 0;
};

/// A LAZ file's point data: the LASzip VLR and the chunk table are read and checked on
/// construction; each chunk decodes on demand. The file's bytes must outlive the reader.
/// Every error is a std::runtime_error "PATH: what" (a chunk's: "PATH: chunk K of N: what"),
/// never a read outside `file`, and no allocation larger than the file can justify.
class LazReader {
 public:
  LazReader(std::string path, std::string_view file, const LasPointData& las);

  std::uint16_t compressor() const { return compressor_; }  ///< 1, 2 or 3
  std::uint32_t chunkSize() const { return chunk_size_; }   ///< 0xFFFFFFFF: variable
  const std::vector<LazItem>& items() const { return items_; }
  std::size_t chunkCount() const { return chunks_.size(); }
  std::uint64_t chunkFirstPoint(std::size_t chunk) const { return chunks_[chunk].first_point; }
  std::uint64_t chunkPoints(std::size_t chunk) const { return chunks_[chunk].points; }
  std::uint64_t chunkOffset(std::size_t chunk) const { return chunks_[chunk].offset; }  ///< in the file
  std::uint64_t chunkBytes(std::size_t chunk) const { return chunks_[chunk].bytes; }

  /// Decodes chunk `chunk` (< chunkCount()) into `records`: chunkPoints(chunk) whole LAS
  /// point records of record_length bytes. Safe to call for different chunks at once.
  void decodeRecords(std::size_t chunk, std::uint8_t* records) const;

  /// Decodes chunk `chunk`'s x, y, z and classification into `points` (chunkPoints(chunk)
  /// of them); layered chunks read only the layers those need.
  void decodePoints(std::size_t chunk, LazPoint* points) const;

 private:
  struct Chunk {
    std::uint64_t offset = 0;  ///< in the file
    std::uint64_t bytes = 0;
    std::uint64_t first_point = 0;
    std::uint64_t points = 0;
  };
  void readLaszipVlr(std::string_view file, const LasPointData& las);
  void checkItems(const LasPointData& las) const;
  void readChunkTable(std::string_view file, const LasPointData& las);
  void locateChunks(const std::vector<std::uint64_t>& sizes, const std::vector<std::uint64_t>& counts,
                    std::uint64_t first_offset, std::uint64_t end);
  template <class Sink>
  void decodeChunk(std::size_t chunk, LazFields fields, Sink&& sink) const;
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  std::string_view file_;
  std::uint8_t point_format_ = 0;
  std::uint16_t record_length_ = 0;
  std::uint64_t point_count_ = 0;
  std::uint16_t compressor_ = 0;
  std::uint32_t chunk_size_ = 0;
  std::vector<LazItem> items_;
  std::vector<Chunk> chunks_;
};

}  // namespace file_formats
