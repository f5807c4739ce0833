// Counter-based randomness: a random number is a hash of who asks for it.
//
// tsubu never keeps a random generator's state. A number is a pure function of
// its identity (scene seed, pass, pixel, object, primitive or sample, dimension),
// so an image does not depend on thread count, tile order or traversal order.
// The mixing function is the splitmix64 finaliser (Steele, Lea & Flood,
// "Fast splittable pseudorandom number generators", OOPSLA 2014), applied once
// per key field so that every field avalanches into every output bit.
#pragma once

#include <cstdint>

namespace tsubu {

inline constexpr std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

// Folds one more key field into a running hash. The odd constant keeps a zero
// field from being a no-op.
inline constexpr std::uint64_t hash_combine(std::uint64_t h, std::uint64_t field) {
  return mix64(h ^ (field + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2)));
}

// The top 24 bits as a float in [0, 1): every value is exactly representable,
// and 1.0 is never returned.
inline constexpr float to_unit_float(std::uint64_t h) {
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}
// The top 53 bits as a double in [0, 1).
inline constexpr double to_unit_double(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// The full identity of one random number.
struct RandomKey {
  std::uint64_t seed = 0;
  std::uint32_t pass = 0;
  std::uint32_t pixel = 0;      // y * width + x, or 0 where no pixel applies
  std::uint32_t object = 0;     // the node's object id in the scene
  std::uint64_t primitive = 0;  // point, triangle, cell or sample index
  std::uint32_t dimension = 0;  // which of several numbers drawn for one identity

  constexpr std::uint64_t hash() const {
    std::uint64_t h = mix64(seed ^ 0x243f6a8885a308d3ULL);
    h = hash_combine(h, (std::uint64_t{pass} << 32) | object);
    h = hash_combine(h, pixel);
    h = hash_combine(h, primitive);
    return hash_combine(h, dimension);
  }
  constexpr float uniform() const { return to_unit_float(hash()); }
};

// A prefix of a key fixed for a loop (seed, pass, pixel, object), so that the
// inner loop pays one or two mixes per number. Gives the same numbers as the
// equivalent RandomKey.
class RandomStream {
 public:
  constexpr RandomStream(std::uint64_t seed, std::uint32_t pass, std::uint32_t pixel,
                         std::uint32_t object)
      : prefix_(hash_combine(
            hash_combine(mix64(seed ^ 0x243f6a8885a308d3ULL), (std::uint64_t{pass} << 32) | object),
            pixel)) {}

  constexpr std::uint64_t hash(std::uint64_t primitive, std::uint32_t dimension = 0) const {
    return hash_combine(hash_combine(prefix_, primitive), dimension);
  }
  constexpr float uniform(std::uint64_t primitive, std::uint32_t dimension = 0) const {
    return to_unit_float(hash(primitive, dimension));
  }

 private:
  std::uint64_t prefix_;
};

}  // namespace tsubu
