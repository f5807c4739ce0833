// A small thread-safe cache of per-object acceleration structures (Embree
// BVHs), so that an object's BVH is built once and reused by every pass, every
// frame and every scene that draws it with the same renderer.
//
// Keyed on the arrays' identity() and sizes, and on a fingerprint of their
// bytes: an array edited in place (same identity, new content) gets a new BVH,
// and a freed array whose address is reused by other data cannot hit a stale
// entry. Each entry watches its arrays (Array::watch()) and is released once
// any of them is gone; at most `capacity` entries are kept (least recently used
// dropped first). A BVH in use by a drawable stays alive through the drawable's
// own shared_ptr, whatever the cache does meanwhile.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {

// A 64-bit hash of `bytes` bytes (splitmix64 over 8-byte words in four lanes,
// chunks hashed in parallel and folded in chunk order: the same value for any
// thread count).
std::uint64_t fingerprint(const void* data, std::size_t bytes, const Threading& threading);

struct CacheKey {
  std::array<const void*, 4> identity{};
  std::array<std::size_t, 4> size{};
  std::uint64_t content = 0;  // fingerprint of the arrays' bytes and the build parameters
  bool operator==(const CacheKey&) const = default;
};

template <class Value>
class BuildCache {
 public:
  explicit BuildCache(std::size_t capacity = 8) : capacity_(capacity) {}

  // The value for `key`, built by `build` if no live entry has it. Concurrent
  // callers with the same key wait for one build.
  std::shared_ptr<const Value> get(const CacheKey& key,
                                   std::vector<std::weak_ptr<const void>> watched,
                                   const std::function<std::shared_ptr<const Value>()>& build) {
    std::shared_ptr<Slot> slot;
    {
      std::lock_guard lock(mutex_);
      std::erase_if(entries_, [](const Entry& e) {
        for (const auto& w : e.watched)
          if (w.expired()) return true;
        return false;
      });
      for (Entry& e : entries_)
        if (e.key == key) {
          e.last_use = ++clock_;
          slot = e.slot;
        }
      if (!slot) {
        if (entries_.size() >= capacity_) {
          auto oldest = std::min_element(
              entries_.begin(), entries_.end(),
              [](const Entry& a, const Entry& b) { return a.last_use < b.last_use; });
          entries_.erase(oldest);
        }
        slot = std::make_shared<Slot>();
        entries_.push_back(Entry{key, std::move(watched), slot, ++clock_});
      }
    }
    // Built outside the cache's lock: other objects' lookups do not wait. A
    // build that throws leaves the flag unset, so the next caller retries.
    std::call_once(slot->once, [&] { slot->value = build(); });
    return slot->value;
  }

  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
  }

 private:
  struct Slot {
    std::once_flag once;
    std::shared_ptr<const Value> value;
  };
  struct Entry {
    CacheKey key;
    std::vector<std::weak_ptr<const void>> watched;
    std::shared_ptr<Slot> slot;
    std::uint64_t last_use = 0;
  };
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  std::uint64_t clock_ = 0;
  std::size_t capacity_;
};

}  // namespace tsubu::detail
