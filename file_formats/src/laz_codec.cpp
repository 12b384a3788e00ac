// LASzip's arithmetic decoder, models and integer decompressor (see laz_codec.hpp).
#include "laz_codec.hpp"

#include <string>

namespace file_formats::laz {

namespace {
constexpr std::uint32_t kMinLength = 0x01000000u;  // renormalise below this interval length
constexpr std::uint32_t kBitLengthShift = 13;      // bit models: length bits dropped before a product
constexpr std::uint32_t kBitMaxCount = 1u << kBitLengthShift;
constexpr std::uint32_t kLengthShift = 15;  // symbol models
constexpr std::uint32_t kMaxCount = 1u << kLengthShift;
}  // namespace

const std::uint8_t* ByteReader::take(std::size_t n, const char* what) {
  if (left() < n)
    throw Truncated(std::string(what) + " needs " + std::to_string(n) + " bytes, " + std::to_string(left()) +
                    " left");
  const std::uint8_t* at = p_;
  p_ += n;
  return at;
}

std::uint32_t ByteReader::u32(const char* what) {
  const std::uint8_t* b = take(4, what);
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
}

SymbolModel::SymbolModel(std::uint32_t symbols) : symbols_(symbols), last_symbol_(symbols - 1) {
  if (symbols < 2 || symbols > (1u << 11)) throw std::logic_error("SymbolModel: bad symbol count");
  if (symbols > 16) {
    std::uint32_t table_bits = 3;
    while (symbols > (1u << (table_bits + 2))) ++table_bits;
    table_size_ = 1u << table_bits;
    table_shift_ = kLengthShift - table_bits;
    decoder_table_.resize(table_size_ + 2);
  }
  distribution_.resize(symbols);
  symbol_count_.assign(symbols, 1);
  update_cycle_ = symbols;
  update();
  symbols_until_update_ = update_cycle_ = (symbols + 6) >> 1;
}

void SymbolModel::update() {
  if ((total_count_ += update_cycle_) > kMaxCount) {  // halve the counts past the limit
    total_count_ = 0;
    for (std::uint32_t& c : symbol_count_) total_count_ += (c = (c + 1) >> 1);
  }
  const std::uint32_t scale = 0x80000000u / total_count_;
  std::uint32_t sum = 0, s = 0;
  for (std::uint32_t k = 0; k < symbols_; ++k) {
    distribution_[k] = (scale * sum) >> (31 - kLengthShift);
    sum += symbol_count_[k];
    if (table_size_ != 0) {
      const std::uint32_t w = distribution_[k] >> table_shift_;
      while (s < w) decoder_table_[++s] = k - 1;
    }
  }
  if (table_size_ != 0) {
    decoder_table_[0] = 0;
    while (s <= table_size_) decoder_table_[++s] = symbols_ - 1;
  }
  update_cycle_ = (5 * update_cycle_) >> 2;
  const std::uint32_t max_cycle = (symbols_ + 6) << 3;
  if (update_cycle_ > max_cycle) update_cycle_ = max_cycle;
  symbols_until_update_ = update_cycle_;
}

void BitModel::update() {
  if ((bit_count_ += update_cycle_) > kBitMaxCount) {
    bit_count_ = (bit_count_ + 1) >> 1;
    bit_0_count_ = (bit_0_count_ + 1) >> 1;
    if (bit_0_count_ == bit_count_) ++bit_count_;
  }
  const std::uint32_t scale = 0x80000000u / bit_count_;
  bit_0_prob_ = (bit_0_count_ * scale) >> (31 - kBitLengthShift);
  update_cycle_ = (5 * update_cycle_) >> 2;
  if (update_cycle_ > 64) update_cycle_ = 64;
  bits_until_update_ = update_cycle_;
}

ArithmeticDecoder::ArithmeticDecoder(ByteReader in) : in_(in) {
  for (int i = 0; i < 4; ++i) value_ = (value_ << 8) | in_.byte();
}

void ArithmeticDecoder::renormalize() {
  do {
    value_ = (value_ << 8) | in_.byte();
  } while ((length_ <<= 8) < kMinLength);
}

std::uint32_t ArithmeticDecoder::decodeBit(BitModel& m) {
  const std::uint32_t x = m.bit_0_prob_ * (length_ >> kBitLengthShift);
  const std::uint32_t sym = value_ >= x;
  if (sym == 0) {
    length_ = x;
    ++m.bit_0_count_;
  } else {
    value_ -= x;
    length_ -= x;
  }
  if (length_ < kMinLength) renormalize();
  if (--m.bits_until_update_ == 0) m.update();
  return sym;
}

std::uint32_t ArithmeticDecoder::decodeSymbol(SymbolModel& m) {
  std::uint32_t sym, x, y = length_;
  if (m.table_size_ != 0) {
    const std::uint32_t dv = value_ / (length_ >>= kLengthShift);
    // A valid stream keeps t <= table_size; a corrupt one must not index past the table.
    std::uint32_t t = dv >> m.table_shift_;
    if (t > m.table_size_) t = m.table_size_;
    sym = m.decoder_table_[t];
    std::uint32_t n = m.decoder_table_[t + 1] + 1;
    while (n > sym + 1) {  // bisection between the table's bounds
      const std::uint32_t k = (sym + n) >> 1;
      if (m.distribution_[k] > dv) {
        n = k;
      } else {
        sym = k;
      }
    }
    x = m.distribution_[sym] * length_;
    if (sym != m.last_symbol_) y = m.distribution_[sym + 1] * length_;
  } else {
    x = sym = 0;
    length_ >>= kLengthShift;
    std::uint32_t n = m.symbols_, k = n >> 1;
    do {
      const std::uint32_t z = length_ * m.distribution_[k];
      if (z > value_) {
        n = k;
        y = z;
      } else {
        sym = k;
        x = z;
      }
    } while ((k = (sym + n) >> 1) != sym);
  }
  value_ -= x;
  length_ = y - x;
  if (length_ < kMinLength) renormalize();
  ++m.symbol_count_[sym];
  if (--m.symbols_until_update_ == 0) m.update();
  return sym;
}

std::uint32_t ArithmeticDecoder::readBits(std::uint32_t bits) {
  if (bits > 19) {
    const std::uint32_t low = readBits(16);
    return (readBits(bits - 16) << 16) | low;
  }
  const std::uint32_t sym = value_ / (length_ >>= bits);
  value_ -= length_ * sym;
  if (length_ < kMinLength) renormalize();
  return sym;
}

IntegerDecoder::IntegerDecoder(std::uint32_t bits, std::uint32_t contexts, std::uint32_t bits_high)
    : bits_high_(bits_high) {
  if (bits > 0 && bits < 32) {
    corr_bits_ = bits;
    corr_range_ = std::int64_t(1) << bits;
    corr_min_ = -(corr_range_ / 2);
  } else {
    corr_bits_ = 32;
    corr_range_ = 0;  // no folding: values wrap as int32
    corr_min_ = INT32_MIN;
  }
  k_models_.reserve(contexts);
  for (std::uint32_t i = 0; i < contexts; ++i) k_models_.emplace_back(corr_bits_ + 1);
  correctors_.reserve(corr_bits_);
  for (std::uint32_t i = 1; i <= corr_bits_; ++i) correctors_.emplace_back(1u << (i <= bits_high_ ? i : bits_high_));
}

std::int32_t IntegerDecoder::decode(ArithmeticDecoder& dec, std::int32_t pred, std::uint32_t context) {
  std::int64_t real = std::int64_t(pred) + readCorrector(dec, k_models_[context]);
  if (corr_range_ != 0) {
    if (real < 0) {
      real += corr_range_;
    } else if (real >= corr_range_) {
      real -= corr_range_;
    }
  }
  return std::int32_t(std::uint32_t(real));  // 32-bit values wrap, as LASzip's int32 sums do
}

std::int32_t IntegerDecoder::readCorrector(ArithmeticDecoder& dec, SymbolModel& k_model) {
  k_ = dec.decodeSymbol(k_model);
  if (k_ == 0) return std::int32_t(dec.decodeBit(corrector0_));  // 0 or 1
  if (k_ >= 32) return std::int32_t(corr_min_);
  std::int64_t c = dec.decodeSymbol(correctors_[k_ - 1]);
  if (k_ > bits_high_) {  // the high bits from the model, the low k - bits_high raw
    const std::uint32_t low_bits = k_ - bits_high_;
    c = (c << low_bits) | dec.readBits(low_bits);
  }
  // c in [0, 2^k) stands for [-(2^k - 1), -2^(k-1)] and [2^(k-1) + 1, 2^k].
  if (c >= (std::int64_t(1) << (k_ - 1))) {
    c += 1;
  } else {
    c -= (std::int64_t(1) << k_) - 1;
  }
  return std::int32_t(std::uint32_t(c));
}

void StreamingMedian5::add(std::int32_t v) {
  std::int32_t* s = values_;
  if (high_) {
    if (v < s[2]) {
      s[4] = s[3];
      s[3] = s[2];
      if (v < s[0]) {
        s[2] = s[1];
        s[1] = s[0];
        s[0] = v;
      } else if (v < s[1]) {
        s[2] = s[1];
        s[1] = v;
      } else {
        s[2] = v;
      }
    } else {
      if (v < s[3]) {
        s[4] = s[3];
        s[3] = v;
      } else {
        s[4] = v;
      }
      high_ = false;
    }
  } else {
    if (s[2] < v) {
      s[0] = s[1];
      s[1] = s[2];
      if (s[4] < v) {
        s[2] = s[3];
        s[3] = s[4];
        s[4] = v;
      } else if (s[3] < v) {
        s[2] = s[3];
        s[3] = v;
      } else {
        s[2] = v;
      }
    } else {
      if (s[1] < v) {
        s[0] = s[1];
        s[1] = v;
      } else {
        s[0] = v;
      }
      high_ = true;
    }
  }
}

}  // namespace file_formats::laz
