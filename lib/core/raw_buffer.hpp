// A fixed-size array whose elements start uninitialised. Per-frame scratch of
// tens of megabytes (projected points, bins) is overwritten in parallel right
// after it is made: std::vector would first zero it on one thread, which costs
// more than the parallel work that follows (and touches every page twice).
// Internal to the library; only for trivially copyable T.
#pragma once

#include <cstddef>
#include <memory>
#include <type_traits>

namespace tsubu::detail {

template <class T>
class RawBuffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  RawBuffer() = default;
  explicit RawBuffer(std::size_t n) { resize(n); }

  // Discards the contents; the new elements are uninitialised.
  void resize(std::size_t n) {
    if (n != n_) data_ = n ? std::make_unique_for_overwrite<T[]>(n) : nullptr;
    n_ = n;
  }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t n_ = 0;
};

}  // namespace tsubu::detail
