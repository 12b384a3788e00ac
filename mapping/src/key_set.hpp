#pragma once
// Internal: 64-bit cell codes and a flat hash set of them (std::unordered_set of OcTreeKey,
// as OctoMap uses, costs a node allocation per cell).
// OcTreeKey.h uses these without including them.
#include <cstddef>
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>
#include <octomap/OcTreeKey.h>

#include <cstdint>
#include <vector>

namespace mapping::detail {

/// Spreads the low 16 bits of v to every third bit.
inline std::uint64_t spread3(std::uint64_t v) {
  v &= 0xffff;
  v = (v | (v << 16)) & 0x0000ff0000ffULL;
  v = (v | (v << 8)) & 0x00f00f00f00fULL;
  v = (v | (v << 4)) & 0x0c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x249249249249ULL;
  return v;
}

inline std::uint64_t compact3(std::uint64_t v) {
  v &= 0x249249249249ULL;
  v = (v | (v >> 2)) & 0x0c30c30c30c3ULL;
  v = (v | (v >> 4)) & 0x00f00f00f00fULL;
  v = (v | (v >> 8)) & 0x0000ff0000ffULL;
  v = (v | (v >> 16)) & 0xffff;
  return v;
}

/// Morton code: bit 3b+i is bit b of key[i], so (code >> 3*(15-depth)) & 7 is OctoMap's child
/// index at that depth and ascending codes are a depth-first order of the tree.
inline std::uint64_t mortonOf(const octomap::OcTreeKey& k) {
  return spread3(k[0]) | (spread3(k[1]) << 1) | (spread3(k[2]) << 2);
}

/// Key packed as x | y << 16 | z << 32: cheaper than Morton for hashing.
inline std::uint64_t packKey(const octomap::OcTreeKey& k) {
  return std::uint64_t(k[0]) | (std::uint64_t(k[1]) << 16) | (std::uint64_t(k[2]) << 32);
}

inline std::uint64_t mortonOfPacked(std::uint64_t p) {
  return spread3(p) | (spread3(p >> 16) << 1) | (spread3(p >> 32) << 2);
}

inline octomap::OcTreeKey keyOfMorton(std::uint64_t m) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compact3(m)),
                            static_cast<octomap::key_type>(compact3(m >> 1)),
                            static_cast<octomap::key_type>(compact3(m >> 2)));
}

/// Open-addressing set of 64-bit codes (linear probing, grows at half load). ~0 is the
/// empty marker: no Morton code of 48 bits and no packed voxel code uses it.
class FlatCodeSet {
 public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);

  explicit FlatCodeSet(std::size_t expected = 1024) { rehash(capacityFor(expected)); }

  /// True when the code was not yet in the set.
  bool insert(std::uint64_t code) {
    if (2 * (size_ + 1) > slots_.size()) rehash(2 * slots_.size());
    std::size_t i = slot(code);
    while (slots_[i] != kEmpty) {
      if (slots_[i] == code) return false;
      i = (i + 1) & mask_;
    }
    slots_[i] = code;
    ++size_;
    return true;
  }

  bool contains(std::uint64_t code) const {
    std::size_t i = slot(code);
    while (slots_[i] != kEmpty) {
      if (slots_[i] == code) return true;
      i = (i + 1) & mask_;
    }
    return false;
  }

  std::size_t size() const { return size_; }

  /// Empties the set, keeping its memory for the next scan.
  void clear() {
    if (size_ == 0) return;
    std::fill(slots_.begin(), slots_.end(), kEmpty);
    size_ = 0;
  }

  /// The codes, in no particular order.
  template <class F>
  void forEach(F&& f) const {
    for (std::uint64_t c : slots_)
      if (c != kEmpty) f(c);
  }

 private:
  static std::size_t capacityFor(std::size_t n) {
    std::size_t c = 16;
    while (c < 2 * n) c *= 2;
    return c;
  }
  std::size_t slot(std::uint64_t code) const {
    // Fibonacci hashing: Morton codes of neighbouring cells differ in the low bits only.
    return static_cast<std::size_t>((code * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> old;
    old.swap(slots_);
    slots_.assign(capacity, kEmpty);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    size_ = 0;
    for (std::uint64_t c : old)
      if (c != kEmpty) insert(c);
  }

  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
  int shift_ = 64;
  std::size_t size_ = 0;
};

/// Sorts by the 48-bit member `morton` (LSD radix, 8-bit digits; a digit on which all items
/// agree, as the high bits of one scan's cells do, costs one counting pass and no move).
template <class T>
void radixSortByMorton(std::vector<T>& v, std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (int shift = 0; shift < 48; shift += 8) {
    std::array<std::size_t, 256> count{};
    for (const T& x : v) ++count[(x.morton >> shift) & 0xff];
    if (std::find(count.begin(), count.end(), v.size()) != count.end()) continue;
    std::size_t sum = 0;
    for (std::size_t& c : count) {
      const std::size_t n = c;
      c = sum;
      sum += n;
    }
    for (const T& x : v) tmp[count[(x.morton >> shift) & 0xff]++] = x;
    v.swap(tmp);
  }
}

}  // namespace mapping::detail
