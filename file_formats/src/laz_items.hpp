#pragma once
// Internal to the LAZ decoder: the item decompressors. A LAZ point is a sequence of items
// (POINT10, GPSTIME11, RGB12, BYTE for point formats 0-5; POINT14, RGB14, RGBNIR14, BYTE14
// for 6-10), each decoded into its bytes of the LAS point record. The first point of a
// chunk is stored raw; every later one is predicted from the one before.
#include <array>
#include <cstdint>
#include <cstring>
#include <memory>

#include "file_formats/laz.hpp"
#include "laz_codec.hpp"

namespace file_formats::laz {

/// LASzip's item type numbers (LASzip VLR, item records).
enum ItemType : std::uint16_t {
  kByte = 0,
  kPoint10 = 6,
  kGpsTime11 = 7,
  kRgb12 = 8,
  kWavePacket13 = 9,
  kPoint14 = 10,
  kRgb14 = 11,
  kRgbNir14 = 12,
  kWavePacket14 = 13,
  kByte14 = 14,
};

/// The item's name as LASzip spells it ("POINT10", ...), or "type N".
std::string itemName(std::uint16_t type);

template <class T>
T loadLE(const std::uint8_t* p) {  // LAS is little-endian, as are the hosts we build for
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
void storeLE(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

/// One item of a point-wise chunk (compressors 1 and 2): every item of every point comes
/// from the chunk's one arithmetic stream, in item order.
class PointwiseItem {
 public:
  virtual ~PointwiseItem() = default;
  /// Starts the chunk from its first point's item (stored raw).
  virtual void init(const std::uint8_t* item) = 0;
  /// Decodes the next point's item into `item`.
  virtual void decode(ArithmeticDecoder& dec, std::uint8_t* item) = 0;
};

/// A fresh decompressor of `item` (v1 or v2 POINT10, GPSTIME11, RGB12, BYTE); throws
/// std::runtime_error naming the item for another type or version.
std::unique_ptr<PointwiseItem> makePointwiseItem(const LazItem& item);

/// One item of a layered chunk (compressor 3): after the chunk's first point and its point
/// count, every item gives the byte counts of its layers, then the layers follow, each an
/// arithmetic stream of its own, so that a reader can skip the fields it does not need.
class LayeredItem {
 public:
  virtual ~LayeredItem() = default;
  virtual void readLayerSizes(ByteReader& in) = 0;
  /// Takes this item's layers from `in` (skipping the unwanted ones: their fields keep the
  /// first point's values) and starts from the first point's item. `context` is the scanner
  /// channel: POINT14 sets it, the items after it follow.
  virtual void initLayers(ByteReader& in, const std::uint8_t* item, unsigned& context, LazFields fields) = 0;
  virtual void decode(std::uint8_t* item, unsigned& context) = 0;
};

/// A fresh decompressor of `item` (v3 or v4 POINT14, RGB14, RGBNIR14, BYTE14); throws
/// std::runtime_error naming the item for another type or version.
std::unique_ptr<LayeredItem> makeLayeredItem(const LazItem& item);

/// GPS times (GPSTIME11 v2, POINT14 v3): four sequences of times, each predicted from its
/// last difference times a multiplier; a jump starts a new sequence or returns to one.
class GpsTimeDecoder {
 public:
  /// `v2`: GPSTIME11 v2 codes (which have a code for an unchanged time) rather than v3's.
  explicit GpsTimeDecoder(bool v2);
  void init(std::uint64_t first_time_bits);
  /// The next time's bits (the double's bit pattern, as LASzip predicts it).
  std::uint64_t decode(ArithmeticDecoder& dec);

 private:
  void readFullTime(ArithmeticDecoder& dec);
  void decodeDifference(ArithmeticDecoder& dec, std::int32_t multi);

  bool v2_;
  SymbolModel multi_model_, zero_diff_model_;
  IntegerDecoder ic_;
  unsigned last_ = 0, next_ = 0;
  std::array<std::uint64_t, 4> time_{};
  std::array<std::int32_t, 4> diff_{};
  std::array<std::int32_t, 4> extreme_{};
};

/// RGB12 v2 and RGB14 v3: which bytes changed, then each changed byte against the last
/// colour, green and blue predicted from red's change.
struct RgbModels {
  SymbolModel byte_used{128};
  std::array<SymbolModel, 6> diff{SymbolModel(256), SymbolModel(256), SymbolModel(256),
                                  SymbolModel(256), SymbolModel(256), SymbolModel(256)};
};
/// Decodes the colour after `last` (r, g, b) into `rgb`.
void decodeRgb(ArithmeticDecoder& dec, RgbModels& m, const std::uint16_t* last, std::uint16_t* rgb);

}  // namespace file_formats::laz
