// A fixed-size array whose elements start uninitialised. Per-frame scratch of
// tens of megabytes (projected points, bins) is overwritten in parallel right
// after it is made: std::vector would first zero it on one thread, which costs
// more than the parallel work that follows (and touches every page twice).
// Large buffers come from allocate_large (huge pages, few page faults).
// Internal to the library; only for trivially copyable T.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#include "tsubu/core/large_allocation.hpp"

namespace tsubu::detail {

template <class T>
class RawBuffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  RawBuffer() = default;
  explicit RawBuffer(std::size_t n) { resize(n); }
  RawBuffer(RawBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  RawBuffer& operator=(RawBuffer&& o) noexcept {
    if (this != &o) {
      release();
      data_ = std::exchange(o.data_, nullptr);
      n_ = std::exchange(o.n_, 0);
    }
    return *this;
  }
  RawBuffer(const RawBuffer&) = delete;
  RawBuffer& operator=(const RawBuffer&) = delete;
  ~RawBuffer() { release(); }

  // Discards the contents; the new elements are uninitialised.
  void resize(std::size_t n) {
    if (n == n_) return;
    release();
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (n) data_ = static_cast<T*>(allocate_large(n * sizeof(T), alignof(T)));
    n_ = n;
  }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void release() noexcept {
    deallocate_large(data_, n_ * sizeof(T), alignof(T));
    data_ = nullptr;
    n_ = 0;
  }

  T* data_ = nullptr;
  std::size_t n_ = 0;
};

}  // namespace tsubu::detail
