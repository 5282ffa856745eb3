// The decoder's own growing arrays: std::vector value-initializes every element it adds
// (a zeroing pass over each level's new arrays, about a tenth of the WASM decode time),
// while every decoder array is written in full before it is read. A FlatArray grows
// without initializing, and without copying unless asked to keep a prefix.
// T must be trivially copyable and destructible. Move-only.
#pragma once
#include <cstddef>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

namespace nmsh {

template <class T>
class FlatArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  FlatArray() = default;
  FlatArray(const FlatArray&) = delete;
  FlatArray& operator=(const FlatArray&) = delete;
  FlatArray(FlatArray&& o) noexcept { swap(o); }
  FlatArray& operator=(FlatArray&& o) noexcept {
    swap(o);
    return *this;
  }
  ~FlatArray() { ::operator delete(data_); }

  void swap(FlatArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

  // n elements with unspecified contents (the old ones are dropped when it has to grow).
  // Throws std::bad_alloc like std::vector.
  T* resize_for_overwrite(size_t n) { return resize_keeping(0, n); }
  // n elements of which the first min(keep, size()) keep their values.
  T* resize_keeping(size_t keep, size_t n) {
    if (n > capacity_) {
      T* fresh = static_cast<T*>(::operator new(n * sizeof(T)));
      if (keep > size_) keep = size_;
      if (keep && data_) std::memcpy(static_cast<void*>(fresh), data_, keep * sizeof(T));
      ::operator delete(data_);
      data_ = fresh;
      capacity_ = n;
    }
    size_ = n;
    return data_;
  }
  void clear() { size_ = 0; }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

}  // namespace nmsh
