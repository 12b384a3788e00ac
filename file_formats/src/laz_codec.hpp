#pragma once
// Internal to the LAZ decoder: LASzip's entropy coding. An adaptive arithmetic decoder
// (32-bit, after Amir Said's FastAC, as LASzip uses it), its symbol and bit models, and
// LASzip's integer decompressor (a corrector's bit count k coded by a model per context,
// then the corrector within [2^(k-1), 2^k) by a model per k). The constants and update
// rules are LASzip's: a file decodes only if every one of them is the encoder's.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace file_formats::laz {

/// Thrown when a stream ends before its decoder is done; the chunk reader adds where.
struct Truncated : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bytes of one stream (a chunk, or one layer of a chunk), read front to back.
class ByteReader {
 public:
  ByteReader() = default;
  ByteReader(const std::uint8_t* begin, const std::uint8_t* end) : p_(begin), end_(end) {}
  std::uint8_t byte() {
    if (p_ == end_) throw Truncated("the compressed data ends inside a point");
    return *p_++;
  }
  /// The next n bytes (raw point records, layer sizes); throws Truncated naming `what`.
  const std::uint8_t* take(std::size_t n, const char* what);
  std::uint32_t u32(const char* what);
  std::size_t left() const { return std::size_t(end_ - p_); }

 private:
  const std::uint8_t* p_ = nullptr;
  const std::uint8_t* end_ = nullptr;
};

/// An adaptive model of one of `symbols` values (2..2048), with a lookup table above 16.
class SymbolModel {
 public:
  explicit SymbolModel(std::uint32_t symbols);

 private:
  friend class ArithmeticDecoder;
  void update();

  std::uint32_t symbols_, last_symbol_;
  std::uint32_t table_size_ = 0, table_shift_ = 0;
  std::vector<std::uint32_t> distribution_, symbol_count_, decoder_table_;
  std::uint32_t total_count_ = 0, update_cycle_ = 0, symbols_until_update_ = 0;
};

/// An adaptive model of one bit.
class BitModel {
 private:
  friend class ArithmeticDecoder;
  void update();

  std::uint32_t update_cycle_ = 4, bits_until_update_ = 4;
  std::uint32_t bit_0_prob_ = 1u << 12, bit_0_count_ = 1, bit_count_ = 2;
};

class ArithmeticDecoder {
 public:
  ArithmeticDecoder() = default;
  /// Starts decoding `in` (reads its first four bytes).
  explicit ArithmeticDecoder(ByteReader in);

  std::uint32_t decodeBit(BitModel& m);
  std::uint32_t decodeSymbol(SymbolModel& m);
  /// `bits` raw bits, 1..32.
  std::uint32_t readBits(std::uint32_t bits);
  std::uint32_t readInt() { return readBits(32); }

 private:
  void renormalize();

  ByteReader in_;
  std::uint32_t value_ = 0, length_ = 0xFFFFFFFFu;
};

/// LASzip's IntegerCompressor, decoding side: a value predicted by `pred`, its corrector in
/// one of `contexts` contexts. `bits` is the value's width (32: any int32).
class IntegerDecoder {
 public:
  explicit IntegerDecoder(std::uint32_t bits = 16, std::uint32_t contexts = 1, std::uint32_t bits_high = 8);
  std::int32_t decode(ArithmeticDecoder& dec, std::int32_t pred, std::uint32_t context = 0);
  /// k of the last corrector: how many bits it had (a context for the next values).
  std::uint32_t k() const { return k_; }

 private:
  std::int32_t readCorrector(ArithmeticDecoder& dec, SymbolModel& k_model);

  std::uint32_t bits_high_, corr_bits_;
  std::int64_t corr_range_, corr_min_;
  std::uint32_t k_ = 0;
  std::vector<SymbolModel> k_models_;        // one per context
  BitModel corrector0_;                      // k = 0: the corrector is 0 or 1
  std::vector<SymbolModel> correctors_;      // k = 1..corr_bits
};

/// LASzip's StreamingMedian5: the median of the last five values, kept sorted.
class StreamingMedian5 {
 public:
  void add(std::int32_t v);
  std::int32_t get() const { return values_[2]; }

 private:
  std::int32_t values_[5] = {0, 0, 0, 0, 0};
  bool high_ = true;
};

/// A model created on first use (LASzip creates the many per-value models lazily, which
/// keeps a chunk's start cheap).
class LazySymbolModel {
 public:
  SymbolModel& get(std::uint32_t symbols) {
    if (!model_) model_ = std::make_unique<SymbolModel>(symbols);
    return *model_;
  }

 private:
  std::unique_ptr<SymbolModel> model_;
};

}  // namespace file_formats::laz
