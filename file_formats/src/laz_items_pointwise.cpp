// Point-wise item decompressors (LASzip item versions 1 and 2) for point formats 0-5, and
// the GPS time and RGB predictors that version 3 shares.
#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "laz_items.hpp"

namespace file_formats::laz {

std::string itemName(std::uint16_t type) {
  static const char* const names[] = {"BYTE",      "SHORT",    "INT",          "LONG",         "FLOAT",
                                      "DOUBLE",    "POINT10",  "GPSTIME11",    "RGB12",        "WAVEPACKET13",
                                      "POINT14",   "RGB14",    "RGBNIR14",     "WAVEPACKET14", "BYTE14"};
  return type < std::size(names) ? names[type] : "type " + std::to_string(type);
}

namespace {

std::uint8_t fold(std::int32_t v) { return std::uint8_t(v); }  // LASzip's U8_FOLD: modulo 256
std::int32_t clampByte(std::int32_t v) { return v <= 0 ? 0 : v >= 255 ? 255 : v; }
std::int32_t wrappingProduct(std::int32_t a, std::int32_t b) {  // LASzip's I32 products wrap
  return std::int32_t(std::uint32_t(a) * std::uint32_t(b));
}

/// POINT10's fields, as in the record: x, y, z, intensity, then one byte of return number
/// (bits 0-2), number of returns (3-5), scan direction (6), edge of flight line (7), then
/// classification, scan angle rank, user data, point source ID.
struct Point10 {
  std::int32_t x = 0, y = 0, z = 0;
  std::uint16_t intensity = 0;
  std::uint8_t returns_byte = 0, classification = 0, scan_angle_rank = 0, user_data = 0;
  std::uint16_t point_source = 0;

  Point10() = default;
  explicit Point10(const std::uint8_t* p)
      : x(loadLE<std::int32_t>(p)),
        y(loadLE<std::int32_t>(p + 4)),
        z(loadLE<std::int32_t>(p + 8)),
        intensity(loadLE<std::uint16_t>(p + 12)),
        returns_byte(p[14]),
        classification(p[15]),
        scan_angle_rank(p[16]),
        user_data(p[17]),
        point_source(loadLE<std::uint16_t>(p + 18)) {}
  void store(std::uint8_t* p) const {
    storeLE(p, x);
    storeLE(p + 4, y);
    storeLE(p + 8, z);
    storeLE(p + 12, intensity);
    p[14] = returns_byte;
    p[15] = classification;
    p[16] = scan_angle_rank;
    p[17] = user_data;
    storeLE(p + 18, point_source);
  }
  unsigned returnNumber() const { return returns_byte & 7u; }
  unsigned numberOfReturns() const { return (returns_byte >> 3) & 7u; }
  unsigned scanDirection() const { return (returns_byte >> 6) & 1u; }
};

// Contexts by return r of n returns. Files with r and n right need only the first few; the
// rest map the numberings some writers use (from 0, r and n swapped) to contexts of their own.
constexpr std::uint8_t kReturnMap[8][8] = {
    {15, 14, 13, 12, 11, 10, 9, 8},  {14, 0, 1, 3, 6, 10, 10, 9},     {13, 1, 2, 4, 7, 11, 11, 10},
    {12, 3, 4, 5, 8, 12, 12, 11},    {11, 6, 7, 8, 9, 13, 13, 12},    {10, 10, 11, 12, 13, 14, 14, 13},
    {9, 10, 11, 12, 13, 14, 15, 14}, {8, 9, 10, 11, 12, 13, 14, 15}};
constexpr std::uint8_t kReturnLevel[8][8] = {
    {0, 1, 2, 3, 4, 5, 6, 7}, {1, 0, 1, 2, 3, 4, 5, 6}, {2, 1, 0, 1, 2, 3, 4, 5}, {3, 2, 1, 0, 1, 2, 3, 4},
    {4, 3, 2, 1, 0, 1, 2, 3}, {5, 4, 3, 2, 1, 0, 1, 2}, {6, 5, 4, 3, 2, 1, 0, 1}, {7, 6, 5, 4, 3, 2, 1, 0}};

/// POINT10 v2: a symbol says which fields other than x, y, z changed; x and y differences
/// are predicted by the median of the last five in the same return context, z by the last z
/// of the same return level.
class Point10V2 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override {
    last_ = Point10(item);
    last_.intensity = 0;  // LASzip starts the chunk's intensity prediction at 0
  }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    const std::uint32_t changed = dec.decodeSymbol(changed_values_);
    unsigned m = 0, l = 0;
    if (changed != 0) {
      if (changed & 32) last_.returns_byte = std::uint8_t(dec.decodeSymbol(returns_byte_[last_.returns_byte].get(256)));
      m = kReturnMap[last_.numberOfReturns()][last_.returnNumber()];
      l = kReturnLevel[last_.numberOfReturns()][last_.returnNumber()];
      if (changed & 16) {
        last_.intensity = std::uint16_t(intensity_.decode(dec, last_intensity_[m], m < 3 ? m : 3));
        last_intensity_[m] = last_.intensity;
      } else {
        last_.intensity = last_intensity_[m];
      }
      if (changed & 8)
        last_.classification = std::uint8_t(dec.decodeSymbol(classification_[last_.classification].get(256)));
      if (changed & 4)
        last_.scan_angle_rank =
            fold(std::int32_t(dec.decodeSymbol(scan_angle_rank_[last_.scanDirection()])) + last_.scan_angle_rank);
      if (changed & 2) last_.user_data = std::uint8_t(dec.decodeSymbol(user_data_[last_.user_data].get(256)));
      if (changed & 1) last_.point_source = std::uint16_t(point_source_.decode(dec, last_.point_source));
    } else {
      m = kReturnMap[last_.numberOfReturns()][last_.returnNumber()];
      l = kReturnLevel[last_.numberOfReturns()][last_.returnNumber()];
    }
    const unsigned single = last_.numberOfReturns() == 1;
    const std::int32_t dx = dx_.decode(dec, x_diffs_[m].get(), single);
    last_.x = std::int32_t(std::uint32_t(last_.x) + std::uint32_t(dx));
    x_diffs_[m].add(dx);
    const std::uint32_t kx = dx_.k();
    const std::int32_t dy = dy_.decode(dec, y_diffs_[m].get(), single + (kx < 20 ? kx & ~1u : 20));
    last_.y = std::int32_t(std::uint32_t(last_.y) + std::uint32_t(dy));
    y_diffs_[m].add(dy);
    const std::uint32_t kxy = (dx_.k() + dy_.k()) / 2;
    last_.z = z_.decode(dec, last_height_[l], single + (kxy < 18 ? kxy & ~1u : 18));
    last_height_[l] = last_.z;
    last_.store(item);
  }

 private:
  Point10 last_;
  std::array<std::uint16_t, 16> last_intensity_{};
  std::array<StreamingMedian5, 16> x_diffs_, y_diffs_;
  std::array<std::int32_t, 8> last_height_{};
  SymbolModel changed_values_{64};
  std::array<SymbolModel, 2> scan_angle_rank_{SymbolModel(256), SymbolModel(256)};
  std::array<LazySymbolModel, 256> returns_byte_, classification_, user_data_;
  IntegerDecoder intensity_{16, 4}, point_source_{16}, dx_{32, 2}, dy_{32, 22}, z_{32, 20};
};

/// POINT10 v1: x and y differences predicted by the median of the last three, the change
/// symbol after the coordinates.
class Point10V1 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override { last_ = Point10(item); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    const std::int32_t dx = dx_.decode(dec, median3(x_diffs_));
    last_.x = std::int32_t(std::uint32_t(last_.x) + std::uint32_t(dx));
    std::uint32_t k = dx_.k();
    const std::int32_t dy = dy_.decode(dec, median3(y_diffs_), k < 19 ? k : 19);
    last_.y = std::int32_t(std::uint32_t(last_.y) + std::uint32_t(dy));
    k = (k + dy_.k()) / 2;
    last_.z = z_.decode(dec, last_.z, k < 19 ? k : 19);
    const std::uint32_t changed = dec.decodeSymbol(changed_values_);
    if (changed & 32) last_.intensity = std::uint16_t(intensity_.decode(dec, last_.intensity));
    if (changed & 16) last_.returns_byte = std::uint8_t(dec.decodeSymbol(returns_byte_[last_.returns_byte].get(256)));
    if (changed & 8)
      last_.classification = std::uint8_t(dec.decodeSymbol(classification_[last_.classification].get(256)));
    if (changed & 4) last_.scan_angle_rank = std::uint8_t(scan_angle_rank_.decode(dec, last_.scan_angle_rank, k < 3));
    if (changed & 2) last_.user_data = std::uint8_t(dec.decodeSymbol(user_data_[last_.user_data].get(256)));
    if (changed & 1) last_.point_source = std::uint16_t(point_source_.decode(dec, last_.point_source));
    x_diffs_[next_] = dx;
    y_diffs_[next_] = dy;
    next_ = (next_ + 1) % 3;
    last_.store(item);
  }

 private:
  static std::int32_t median3(const std::array<std::int32_t, 3>& d) {
    return std::max(std::min(d[0], d[1]), std::min(std::max(d[0], d[1]), d[2]));
  }
  Point10 last_;
  std::array<std::int32_t, 3> x_diffs_{}, y_diffs_{};
  unsigned next_ = 0;
  SymbolModel changed_values_{64};
  std::array<LazySymbolModel, 256> returns_byte_, classification_, user_data_;
  IntegerDecoder dx_{32}, dy_{32, 20}, z_{32, 20}, intensity_{16}, scan_angle_rank_{8, 2}, point_source_{16};
};

class GpsTime11V2 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override { gps_.init(loadLE<std::uint64_t>(item)); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override { storeLE(item, gps_.decode(dec)); }

 private:
  GpsTimeDecoder gps_{true};
};

/// GPSTIME11 v1: one sequence; the difference predicted from the last one.
class GpsTime11V1 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override { time_ = loadLE<std::uint64_t>(item); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    constexpr std::int32_t kMultiMax = 512;
    if (diff_ == 0) {
      const std::uint32_t multi = dec.decodeSymbol(zero_diff_model_);
      if (multi == 1) {
        diff_ = ic_.decode(dec, 0, 0);
        time_ += std::uint64_t(std::int64_t(diff_));
      } else if (multi == 2) {
        readFullTime(dec);
      }
    } else {
      const std::int32_t multi = std::int32_t(dec.decodeSymbol(multi_model_));
      if (multi < kMultiMax - 2) {
        std::int32_t d;
        if (multi == 1) {
          d = ic_.decode(dec, diff_, 1);
          diff_ = d;
          extreme_ = 0;
        } else if (multi == 0) {
          d = ic_.decode(dec, diff_ / 4, 2);
          if (++extreme_ > 3) {
            diff_ = d;
            extreme_ = 0;
          }
        } else {
          d = ic_.decode(dec, wrappingProduct(multi, diff_), multi < 10 ? 3 : multi < 50 ? 4 : 5);
          if (multi == kMultiMax - 3 && ++extreme_ > 3) {
            diff_ = d;
            extreme_ = 0;
          }
        }
        time_ += std::uint64_t(std::int64_t(d));
      } else if (multi < kMultiMax - 1) {
        readFullTime(dec);
      }
    }
    storeLE(item, time_);
  }

 private:
  void readFullTime(ArithmeticDecoder& dec) {
    const std::uint64_t low = dec.readInt();
    time_ = (std::uint64_t(dec.readInt()) << 32) | low;
  }
  std::uint64_t time_ = 0;
  std::int32_t diff_ = 0, extreme_ = 0;
  SymbolModel multi_model_{512}, zero_diff_model_{3};
  IntegerDecoder ic_{32, 6};
};

class Rgb12V2 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override { std::memcpy(last_.data(), item, 6); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    std::array<std::uint16_t, 3> rgb;
    decodeRgb(dec, models_, last_.data(), rgb.data());
    last_ = rgb;
    std::memcpy(item, rgb.data(), 6);
  }

 private:
  std::array<std::uint16_t, 3> last_{};
  RgbModels models_;
};

/// RGB12 v1: each changed byte coded against the last colour's byte.
class Rgb12V1 final : public PointwiseItem {
 public:
  void init(const std::uint8_t* item) override { std::memcpy(last_.data(), item, 6); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    const std::uint32_t sym = dec.decodeSymbol(byte_used_);
    for (unsigned c = 0; c < 3; ++c) {
      const unsigned low = last_[c] & 0xFFu, high = last_[c] >> 8;
      const unsigned new_low = sym & (1u << (2 * c)) ? unsigned(ic_.decode(dec, std::int32_t(low), 2 * c)) : low;
      const unsigned new_high =
          sym & (1u << (2 * c + 1)) ? unsigned(ic_.decode(dec, std::int32_t(high), 2 * c + 1)) : high;
      last_[c] = std::uint16_t((new_high & 0xFFu) << 8 | (new_low & 0xFFu));
    }
    std::memcpy(item, last_.data(), 6);
  }

 private:
  std::array<std::uint16_t, 3> last_{};
  SymbolModel byte_used_{64};
  IntegerDecoder ic_{8, 6};
};

/// BYTE v2: each extra byte's difference to the last, one model per byte.
class ByteV2 final : public PointwiseItem {
 public:
  explicit ByteV2(std::size_t n) : last_(n), models_(n, SymbolModel(256)) {}
  void init(const std::uint8_t* item) override { std::copy(item, item + last_.size(), last_.begin()); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    for (std::size_t i = 0; i < last_.size(); ++i)
      item[i] = last_[i] = fold(std::int32_t(last_[i]) + std::int32_t(dec.decodeSymbol(models_[i])));
  }

 private:
  std::vector<std::uint8_t> last_;
  std::vector<SymbolModel> models_;
};

/// BYTE v1: each extra byte by an integer decompressor, one context per byte.
class ByteV1 final : public PointwiseItem {
 public:
  explicit ByteV1(std::size_t n) : last_(n), ic_(8, std::uint32_t(n)) {}
  void init(const std::uint8_t* item) override { std::copy(item, item + last_.size(), last_.begin()); }
  void decode(ArithmeticDecoder& dec, std::uint8_t* item) override {
    for (std::size_t i = 0; i < last_.size(); ++i)
      item[i] = last_[i] = std::uint8_t(ic_.decode(dec, last_[i], std::uint32_t(i)));
  }

 private:
  std::vector<std::uint8_t> last_;
  IntegerDecoder ic_;
};

}  // namespace

std::unique_ptr<PointwiseItem> makePointwiseItem(const LazItem& item) {
  const bool v1 = item.version == 1, v2 = item.version == 2;
  if (v1 || v2) {
    switch (item.type) {
      case kPoint10:
        if (v2) return std::make_unique<Point10V2>();
        return std::make_unique<Point10V1>();
      case kGpsTime11:
        if (v2) return std::make_unique<GpsTime11V2>();
        return std::make_unique<GpsTime11V1>();
      case kRgb12:
        if (v2) return std::make_unique<Rgb12V2>();
        return std::make_unique<Rgb12V1>();
      case kByte:
        if (v2) return std::make_unique<ByteV2>(item.size);
        return std::make_unique<ByteV1>(item.size);
      default:
        break;
    }
  }
  throw std::runtime_error(itemName(item.type) + " version " + std::to_string(item.version) +
                           " is not supported by the point-wise compressor (POINT10, GPSTIME11, RGB12 and BYTE, "
                           "versions 1 and 2)");
}

GpsTimeDecoder::GpsTimeDecoder(bool v2)
    : v2_(v2), multi_model_(v2 ? 516 : 515), zero_diff_model_(v2 ? 6 : 5), ic_(32, 9) {}

void GpsTimeDecoder::init(std::uint64_t first_time_bits) { time_[0] = first_time_bits; }

std::uint64_t GpsTimeDecoder::decode(ArithmeticDecoder& dec) {
  // v3 codes: after a zero difference 0 = a 32-bit difference, 1 = a full time, 2-4 =
  // switch sequence; else 0-510 a multiple of the last difference, 511 a full time, 512-514
  // switch. v2 has one more code in each (0 and 511: the time is unchanged).
  constexpr std::int32_t kCodeFull = 511;
  const std::int32_t code_full = v2_ ? kCodeFull + 1 : kCodeFull;
  for (int switches = 0; switches < 4; ++switches) {  // an encoder switches at most once
    if (diff_[last_] == 0) {
      std::int32_t multi = std::int32_t(dec.decodeSymbol(zero_diff_model_));
      if (v2_) {
        if (multi == 0) return time_[last_];
        --multi;
      }
      if (multi == 0) {
        diff_[last_] = ic_.decode(dec, 0, 0);
        time_[last_] += std::uint64_t(std::int64_t(diff_[last_]));
        extreme_[last_] = 0;
      } else if (multi == 1) {
        readFullTime(dec);
      } else {
        last_ = (last_ + unsigned(multi) - 1) & 3u;
        continue;
      }
      return time_[last_];
    }
    const std::int32_t multi = std::int32_t(dec.decodeSymbol(multi_model_));
    if (multi < kCodeFull) {
      decodeDifference(dec, multi);
    } else if (v2_ && multi == kCodeFull) {
      // unchanged
    } else if (multi == code_full) {
      readFullTime(dec);
    } else {
      last_ = (last_ + unsigned(multi - code_full)) & 3u;
      continue;
    }
    return time_[last_];
  }
  throw std::runtime_error("corrupt GPS time (a sequence switch after a switch)");
}

void GpsTimeDecoder::decodeDifference(ArithmeticDecoder& dec, std::int32_t multi) {
  constexpr std::int32_t kMulti = 500, kMultiMinus = -10;
  std::int32_t& last_diff = diff_[last_];
  bool extreme = false;  // an outlier multiple: four in a row become the new difference
  std::int32_t d;
  if (multi == 1) {
    d = ic_.decode(dec, last_diff, 1);
    extreme_[last_] = 0;
  } else if (multi == 0) {
    d = ic_.decode(dec, 0, 7);
    extreme = true;
  } else if (multi < kMulti) {
    d = ic_.decode(dec, wrappingProduct(multi, last_diff), multi < 10 ? 2 : 3);
  } else if (multi == kMulti) {
    d = ic_.decode(dec, wrappingProduct(kMulti, last_diff), 4);
    extreme = true;
  } else if (kMulti - multi > kMultiMinus) {
    d = ic_.decode(dec, wrappingProduct(kMulti - multi, last_diff), 5);
  } else {
    d = ic_.decode(dec, wrappingProduct(kMultiMinus, last_diff), 6);
    extreme = true;
  }
  if (extreme && ++extreme_[last_] > 3) {
    last_diff = d;
    extreme_[last_] = 0;
  }
  time_[last_] += std::uint64_t(std::int64_t(d));
}

void GpsTimeDecoder::readFullTime(ArithmeticDecoder& dec) {
  next_ = (next_ + 1) & 3u;
  const std::int32_t high = ic_.decode(dec, std::int32_t(std::uint32_t(time_[last_] >> 32)), 8);
  time_[next_] = (std::uint64_t(std::uint32_t(high)) << 32) | dec.readInt();
  last_ = next_;
  diff_[last_] = 0;
  extreme_[last_] = 0;
}

void decodeRgb(ArithmeticDecoder& dec, RgbModels& m, const std::uint16_t* last, std::uint16_t* rgb) {
  const auto lo = [](std::uint16_t v) { return std::int32_t(v & 0xFFu); };
  const auto hi = [](std::uint16_t v) { return std::int32_t(v >> 8); };
  const auto corr = [&](int k) { return std::int32_t(dec.decodeSymbol(m.diff[std::size_t(k)])); };
  const std::uint32_t sym = dec.decodeSymbol(m.byte_used);
  std::uint16_t r = sym & 1u ? fold(corr(0) + lo(last[0])) : std::uint16_t(lo(last[0]));
  r |= sym & 2u ? std::uint16_t(fold(corr(1) + hi(last[0])) << 8) : std::uint16_t(last[0] & 0xFF00u);
  if ((sym & 64u) == 0) {  // grey: g and b equal r
    rgb[0] = rgb[1] = rgb[2] = r;
    return;
  }
  std::int32_t diff = lo(r) - lo(last[0]);
  std::uint16_t g = sym & 4u ? fold(corr(2) + clampByte(diff + lo(last[1]))) : std::uint16_t(lo(last[1]));
  std::uint16_t b = std::uint16_t(lo(last[2]));
  if (sym & 16u) {
    const std::int32_t c = corr(4);
    diff = (diff + lo(g) - lo(last[1])) / 2;
    b = fold(c + clampByte(diff + lo(last[2])));
  }
  diff = hi(r) - hi(last[0]);
  if (sym & 8u) {
    g |= std::uint16_t(fold(corr(3) + clampByte(diff + hi(last[1]))) << 8);
  } else {
    g |= std::uint16_t(last[1] & 0xFF00u);
  }
  if (sym & 32u) {
    const std::int32_t c = corr(5);
    diff = (diff + hi(g) - hi(last[1])) / 2;
    b |= std::uint16_t(fold(c + clampByte(diff + hi(last[2]))) << 8);
  } else {
    b |= std::uint16_t(last[2] & 0xFF00u);
  }
  rgb[0] = r;
  rgb[1] = g;
  rgb[2] = b;
}

}  // namespace file_formats::laz
