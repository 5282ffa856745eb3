// Directed edge (a << 32 | b) -> index, for the base traversal's lookups: open addressing
// with linear probing in two flat arrays, growing by doubling at half load. std::unordered_map
// allocated a node per edge and made decoding a large base (the input as its own base) about
// 10x slower than Draco's.
#pragma once
#include <cstdint>
#include <vector>

namespace nmsh::coding {

class EdgeMap {
 public:
  static constexpr uint32_t kAbsent = UINT32_MAX;

  // Room for n entries without growing.
  void reserve(size_t n) {
    size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    if (cap > keys_.size()) rehash(cap);
  }
  uint32_t find(uint64_t key) const {
    if (keys_.empty()) return kAbsent;
    for (size_t i = slot(key);; i = (i + 1) & mask_) {
      if (keys_[i] == key) return values_[i];
      if (keys_[i] == kEmpty) return kAbsent;
    }
  }
  bool contains(uint64_t key) const { return find(key) != kAbsent; }
  // False (and nothing changes) if the key is present.
  bool insert(uint64_t key, uint32_t value) {
    if (2 * (size_ + 1) > keys_.size()) rehash(keys_.empty() ? 16 : 2 * keys_.size());
    size_t i = slot(key);
    for (; keys_[i] != kEmpty; i = (i + 1) & mask_)
      if (keys_[i] == key) return false;
    keys_[i] = key;
    values_[i] = value;
    ++size_;
    return true;
  }

 private:
  // Edge keys have both halves below 2^31, so this is never a key.
  static constexpr uint64_t kEmpty = UINT64_MAX;
  size_t slot(uint64_t key) const { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_; }
  void rehash(size_t cap) {  // cap: a power of two
    std::vector<uint64_t> keys(cap, kEmpty);
    std::vector<uint32_t> values(cap);
    keys.swap(keys_);
    values.swap(values_);
    mask_ = cap - 1;
    shift_ = 64;
    for (size_t c = cap; c > 1; c >>= 1) --shift_;
    size_ = 0;
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) insert(keys[i], values[i]);
  }

  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t size_ = 0, mask_ = 0;
  int shift_ = 64;
};

}  // namespace nmsh::coding
