// Layered item decompressors (LASzip item versions 3 and 4) for point formats 6-10. Every
// field group is a layer of its own, and every scanner channel (0-3) a context of its own:
// models and last values per channel, started from the last point of the channel before.
#include <stdexcept>
#include <string>
#include <vector>

#include "laz_items.hpp"

namespace file_formats::laz {

namespace {

/// POINT14's fields. The record: x, y, z, intensity, a byte of return number (bits 0-3)
/// and number of returns (4-7), a byte of classification flags (0-3), scanner channel
/// (4-5), scan direction (6) and edge of flight line (7), then classification, user data,
/// scan angle, point source ID, GPS time.
struct Point14 {
  std::int32_t x = 0, y = 0, z = 0;
  std::uint16_t intensity = 0;
  unsigned return_number = 0, number_of_returns = 0;
  unsigned class_flags = 0, scanner_channel = 0, scan_direction = 0, edge = 0;
  std::uint8_t classification = 0, user_data = 0;
  std::int16_t scan_angle = 0;
  std::uint16_t point_source = 0;
  std::uint64_t gps_time = 0;    // the double's bits
  bool gps_time_change = false;  // of the point before: a context of the next

  Point14() = default;
  explicit Point14(const std::uint8_t* p)
      : x(loadLE<std::int32_t>(p)),
        y(loadLE<std::int32_t>(p + 4)),
        z(loadLE<std::int32_t>(p + 8)),
        intensity(loadLE<std::uint16_t>(p + 12)),
        return_number(p[14] & 15u),
        number_of_returns(p[14] >> 4),
        class_flags(p[15] & 15u),
        scanner_channel((p[15] >> 4) & 3u),
        scan_direction((p[15] >> 6) & 1u),
        edge(p[15] >> 7),
        classification(p[16]),
        user_data(p[17]),
        scan_angle(loadLE<std::int16_t>(p + 18)),
        point_source(loadLE<std::uint16_t>(p + 20)),
        gps_time(loadLE<std::uint64_t>(p + 22)) {}
  void store(std::uint8_t* p) const {
    storeLE(p, x);
    storeLE(p + 4, y);
    storeLE(p + 8, z);
    storeLE(p + 12, intensity);
    p[14] = std::uint8_t(return_number | number_of_returns << 4);
    p[15] = std::uint8_t(class_flags | scanner_channel << 4 | scan_direction << 6 | edge << 7);
    p[16] = classification;
    p[17] = user_data;
    storeLE(p + 18, scan_angle);
    storeLE(p + 20, point_source);
    storeLE(p + 22, gps_time);
  }
};

constexpr std::uint8_t kReturnMap6[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};

/// |n - r| capped at 7: the context of z and of the last z.
unsigned returnLevel8(unsigned n, unsigned r) { return n > r ? (n - r < 7 ? n - r : 7) : (r - n < 7 ? r - n : 7); }

/// A layer of a chunk: its bytes, and a decoder over them where they are read.
struct Layer {
  std::uint32_t bytes = 0;
  bool decoded = false;  // present and wanted: else its fields keep their last values
  ArithmeticDecoder dec;

  void take(ByteReader& in, bool wanted, const char* name) {
    const std::uint8_t* p = in.take(bytes, name);
    decoded = wanted && bytes > 0;
    if (decoded) dec = ArithmeticDecoder(ByteReader(p, p + bytes));
  }
};

/// The context switch of the items after POINT14. A channel new to the chunk starts from
/// the values current before the switch. Version 3 then decodes a switch to a channel seen
/// before against those values too (and stores the result there): LASzip 3's encoder does
/// the same, so a file decodes only this way; version 4 uses the channel's own values.
template <class Context, class Make>
typename Context::Last* switchContext(std::array<std::unique_ptr<Context>, 4>& contexts, unsigned& current,
                                      unsigned context, bool v4, Make&& make) {
  typename Context::Last* last = &contexts[current]->last;
  if (current != context) {
    current = context;
    if (!contexts[current]) {
      contexts[current] = make(*last);
      last = &contexts[current]->last;
    } else if (v4) {
      last = &contexts[current]->last;
    }
  }
  return last;
}

class Point14Item final : public LayeredItem {
 public:
  explicit Point14Item(bool v4) : v4_(v4) {}

  void readLayerSizes(ByteReader& in) override {
    for (Layer& l : layers_) l.bytes = in.u32("the layer sizes");
  }
  void initLayers(ByteReader& in, const std::uint8_t* item, unsigned& context, LazFields fields) override {
    static const char* const names[kLayers] = {"the x/y layer",       "the z layer",         "the classification layer",
                                               "the flags layer",     "the intensity layer", "the scan angle layer",
                                               "the user data layer", "the point source layer", "the GPS time layer"};
    for (int i = 0; i < kLayers; ++i)
      layers_[i].take(in, fields == LazFields::All || i <= kClassification, names[i]);
    const Point14 first(item);
    current_ = first.scanner_channel;
    context = current_;
    for (auto& c : contexts_) c.reset();
    contexts_[current_] = std::make_unique<Context>(first);
  }
  void decode(std::uint8_t* item, unsigned& context) override;

 private:
  enum { kXy, kZ, kClassification, kFlags, kIntensity, kScanAngle, kUserData, kPointSource, kGpsTime, kLayers };
  struct Context {
    explicit Context(const Point14& from) : last(from) {
      last.gps_time_change = false;
      last_intensity.fill(from.intensity);
      last_z.fill(from.z);
      gps.init(from.gps_time);
    }
    Point14 last;
    std::array<SymbolModel, 8> changed_values{SymbolModel(128), SymbolModel(128), SymbolModel(128), SymbolModel(128),
                                              SymbolModel(128), SymbolModel(128), SymbolModel(128), SymbolModel(128)};
    SymbolModel scanner_channel{3}, return_number_gps_same{13};
    std::array<LazySymbolModel, 16> number_of_returns, return_number;
    std::array<LazySymbolModel, 64> classification, flags, user_data;
    IntegerDecoder dx{32, 2}, dy{32, 22}, z{32, 20}, intensity{16, 4}, scan_angle{16, 2}, point_source{16};
    GpsTimeDecoder gps{false};
    std::array<StreamingMedian5, 12> x_diffs, y_diffs;
    std::array<std::uint16_t, 8> last_intensity{};
    std::array<std::int32_t, 8> last_z{};
  };
  void decodeReturns(Context& c, std::uint32_t changed, bool gps_time_change);

  bool v4_;
  std::array<Layer, kLayers> layers_;
  std::array<std::unique_ptr<Context>, 4> contexts_;
  unsigned current_ = 0;
};

void Point14Item::decodeReturns(Context& c, std::uint32_t changed, bool gps_time_change) {
  ArithmeticDecoder& dec = layers_[kXy].dec;
  Point14& last = c.last;
  const unsigned last_r = last.return_number;
  if (changed & 4) last.number_of_returns = dec.decodeSymbol(c.number_of_returns[last.number_of_returns].get(16));
  switch (changed & 3) {
    case 1:
      last.return_number = (last_r + 1) % 16;
      break;
    case 2:
      last.return_number = (last_r + 15) % 16;
      break;
    case 3:
      last.return_number = gps_time_change ? dec.decodeSymbol(c.return_number[last_r].get(16))
                                           : (last_r + dec.decodeSymbol(c.return_number_gps_same) + 2) % 16;
      break;
    default:
      break;
  }
}

void Point14Item::decode(std::uint8_t* item, unsigned& context) {
  if (!layers_[kXy].decoded) throw std::runtime_error("the x/y layer is empty but the chunk has more points");
  ArithmeticDecoder& xy = layers_[kXy].dec;
  std::uint32_t changed;
  {
    const Point14& last = contexts_[current_]->last;
    const unsigned lpr = (last.return_number == 1) | (last.return_number >= last.number_of_returns) << 1 |
                         unsigned(last.gps_time_change) << 2;
    changed = xy.decodeSymbol(contexts_[current_]->changed_values[lpr]);
  }
  if (changed & 64) {  // another scanner channel
    const unsigned channel = (current_ + xy.decodeSymbol(contexts_[current_]->scanner_channel) + 1) % 4;
    if (!contexts_[channel]) contexts_[channel] = std::make_unique<Context>(contexts_[current_]->last);
    current_ = channel;
    context = channel;
    contexts_[current_]->last.scanner_channel = channel;
  }
  if (v4_) context = current_;
  Context& c = *contexts_[current_];
  Point14& last = c.last;
  const bool point_source_change = changed & 32, gps_time_change = changed & 16, scan_angle_change = changed & 8;
  decodeReturns(c, changed, gps_time_change);
  const unsigned n = last.number_of_returns, r = last.return_number;
  const unsigned single = n == 1;
  const unsigned cpr = (r == 1 ? 2u : 0u) + (r >= n ? 1u : 0u);  // first? last?
  const unsigned m = (unsigned(kReturnMap6[n][r]) << 1) | unsigned(gps_time_change);

  const std::int32_t dx = c.dx.decode(xy, c.x_diffs[m].get(), single);
  last.x = std::int32_t(std::uint32_t(last.x) + std::uint32_t(dx));
  c.x_diffs[m].add(dx);
  const std::uint32_t kx = c.dx.k();
  const std::int32_t dy = c.dy.decode(xy, c.y_diffs[m].get(), single + (kx < 20 ? kx & ~1u : 20));
  last.y = std::int32_t(std::uint32_t(last.y) + std::uint32_t(dy));
  c.y_diffs[m].add(dy);
  if (layers_[kZ].decoded) {
    const std::uint32_t k = (c.dx.k() + c.dy.k()) / 2;
    const unsigned l = returnLevel8(n, r);
    last.z = c.z.decode(layers_[kZ].dec, c.last_z[l], single + (k < 18 ? k & ~1u : 18));
    c.last_z[l] = last.z;
  }
  if (layers_[kClassification].decoded) {
    const unsigned ccc = ((last.classification & 0x1Fu) << 1) + (cpr == 3 ? 1u : 0u);
    last.classification = std::uint8_t(layers_[kClassification].dec.decodeSymbol(c.classification[ccc].get(256)));
  }
  if (layers_[kFlags].decoded) {
    const unsigned last_flags = last.edge << 5 | last.scan_direction << 4 | last.class_flags;
    const std::uint32_t flags = layers_[kFlags].dec.decodeSymbol(c.flags[last_flags].get(64));
    last.edge = (flags >> 5) & 1u;
    last.scan_direction = (flags >> 4) & 1u;
    last.class_flags = flags & 15u;
  }
  if (layers_[kIntensity].decoded) {
    const unsigned i = cpr << 1 | unsigned(gps_time_change);
    last.intensity = std::uint16_t(c.intensity.decode(layers_[kIntensity].dec, c.last_intensity[i], cpr));
    c.last_intensity[i] = last.intensity;
  }
  if (layers_[kScanAngle].decoded && scan_angle_change)
    last.scan_angle = std::int16_t(std::uint16_t(c.scan_angle.decode(layers_[kScanAngle].dec, last.scan_angle,
                                                                      unsigned(gps_time_change))));
  if (layers_[kUserData].decoded)
    last.user_data = std::uint8_t(layers_[kUserData].dec.decodeSymbol(c.user_data[last.user_data / 4u].get(256)));
  if (layers_[kPointSource].decoded && point_source_change)
    last.point_source = std::uint16_t(c.point_source.decode(layers_[kPointSource].dec, last.point_source));
  if (layers_[kGpsTime].decoded && gps_time_change) last.gps_time = c.gps.decode(layers_[kGpsTime].dec);
  last.store(item);
  last.gps_time_change = gps_time_change;
}

/// RGB14 and RGBNIR14: the colour as RGB12 v2 codes it, per channel; NIR in a layer of its
/// own (which bytes changed, then each changed byte against the last).
class ColourItem final : public LayeredItem {
 public:
  ColourItem(bool nir, bool v4) : nir_(nir), v4_(v4) {}

  void readLayerSizes(ByteReader& in) override {
    rgb_.bytes = in.u32("the layer sizes");
    if (nir_) nir_layer_.bytes = in.u32("the layer sizes");
  }
  void initLayers(ByteReader& in, const std::uint8_t* item, unsigned& context, LazFields fields) override {
    rgb_.take(in, fields == LazFields::All, "the RGB layer");
    if (nir_) nir_layer_.take(in, fields == LazFields::All, "the NIR layer");
    Last first{};
    std::memcpy(first.data(), item, nir_ ? 8 : 6);
    current_ = context;
    for (auto& c : contexts_) c.reset();
    contexts_[current_] = std::make_unique<Context>(first);
  }
  void decode(std::uint8_t* item, unsigned& context) override {
    Last* last = switchContext(contexts_, current_, context, v4_,
                               [](const Last& from) { return std::make_unique<Context>(from); });
    Context& c = *contexts_[current_];
    if (rgb_.decoded) {
      std::uint16_t rgb[3];
      decodeRgb(rgb_.dec, c.rgb, last->data(), rgb);
      std::memcpy(last->data(), rgb, sizeof rgb);
    }
    if (nir_ && nir_layer_.decoded) {
      ArithmeticDecoder& dec = nir_layer_.dec;
      const std::uint16_t prev = (*last)[3];
      const std::uint32_t sym = dec.decodeSymbol(c.nir_used);
      const unsigned low = sym & 1u ? std::uint8_t(dec.decodeSymbol(c.nir_diff[0]) + (prev & 0xFFu)) : prev & 0xFFu;
      const unsigned high = sym & 2u ? std::uint8_t(dec.decodeSymbol(c.nir_diff[1]) + (prev >> 8)) : prev >> 8u;
      (*last)[3] = std::uint16_t(high << 8 | low);
    }
    std::memcpy(item, last->data(), nir_ ? 8 : 6);
  }

 private:
  struct Context {
    using Last = std::array<std::uint16_t, 4>;  // r, g, b, nir
    explicit Context(const Last& from) : last(from) {}
    Last last;
    RgbModels rgb;
    SymbolModel nir_used{4};
    std::array<SymbolModel, 2> nir_diff{SymbolModel(256), SymbolModel(256)};
  };
  using Last = Context::Last;

  bool nir_, v4_;
  Layer rgb_, nir_layer_;
  std::array<std::unique_ptr<Context>, 4> contexts_;
  unsigned current_ = 0;
};

/// BYTE14: each extra byte a layer of its own, its difference to the last coded per channel.
class Byte14Item final : public LayeredItem {
 public:
  Byte14Item(std::size_t n, bool v4) : layers_(n), v4_(v4) {}

  void readLayerSizes(ByteReader& in) override {
    for (Layer& l : layers_) l.bytes = in.u32("the layer sizes");
  }
  void initLayers(ByteReader& in, const std::uint8_t* item, unsigned& context, LazFields fields) override {
    for (Layer& l : layers_) l.take(in, fields == LazFields::All, "an extra byte layer");
    current_ = context;
    for (auto& c : contexts_) c.reset();
    contexts_[current_] = std::make_unique<Context>(Last(item, item + layers_.size()));
  }
  void decode(std::uint8_t* item, unsigned& context) override {
    Last* last = switchContext(contexts_, current_, context, v4_,
                               [](const Last& from) { return std::make_unique<Context>(from); });
    Context& c = *contexts_[current_];
    for (std::size_t i = 0; i < layers_.size(); ++i) {
      if (layers_[i].decoded) (*last)[i] = std::uint8_t((*last)[i] + layers_[i].dec.decodeSymbol(c.models[i]));
      item[i] = (*last)[i];
    }
  }

 private:
  struct Context {
    using Last = std::vector<std::uint8_t>;
    explicit Context(const Last& from) : last(from), models(from.size(), SymbolModel(256)) {}
    Last last;
    std::vector<SymbolModel> models;
  };
  using Last = Context::Last;

  std::vector<Layer> layers_;
  bool v4_;
  std::array<std::unique_ptr<Context>, 4> contexts_;
  unsigned current_ = 0;
};

}  // namespace

std::unique_ptr<LayeredItem> makeLayeredItem(const LazItem& item) {
  if (item.version == 3 || item.version == 4) {
    const bool v4 = item.version == 4;
    switch (item.type) {
      case kPoint14:
        return std::make_unique<Point14Item>(v4);
      case kRgb14:
        return std::make_unique<ColourItem>(false, v4);
      case kRgbNir14:
        return std::make_unique<ColourItem>(true, v4);
      case kByte14:
        return std::make_unique<Byte14Item>(item.size, v4);
      default:
        break;
    }
  }
  throw std::runtime_error(itemName(item.type) + " version " + std::to_string(item.version) +
                           " is not supported by the layered compressor (POINT14, RGB14, RGBNIR14 and BYTE14, "
                           "versions 3 and 4)");
}

}  // namespace file_formats::laz
