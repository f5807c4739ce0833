#include "render/build_cache.hpp"

#include <algorithm>
#include <cstring>

#include "tsubu/core/random.hpp"

namespace tsubu::detail {

namespace {

// Four independent lanes keep the multiplier pipelines busy; each word is
// mixed before it is folded so that swapped words change the result.
std::uint64_t hash_chunk(const unsigned char* p, std::size_t n, std::uint64_t seed) {
  std::uint64_t h[4] = {seed, seed ^ 0x9e3779b97f4a7c15ULL, seed ^ 0xbf58476d1ce4e5b9ULL,
                        seed ^ 0x94d049bb133111ebULL};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    for (int l = 0; l < 4; ++l) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * l, 8);
      h[l] = mix64(h[l] ^ w) + 0x9e3779b97f4a7c15ULL;
    }
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, p + i, std::min<std::size_t>(8, n - i));  // zero-filled
  std::uint64_t out = hash_combine(h[0], h[1]);
  out = hash_combine(out, h[2]);
  out = hash_combine(out, h[3]);
  out = hash_combine(out, tail);
  // The bytes past the first 8 of the tail.
  for (std::size_t j = i + 8; j < n; j += 8) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + j, std::min<std::size_t>(8, n - j));
    out = hash_combine(out, w);
  }
  return hash_combine(out, n);
}

}  // namespace

std::uint64_t fingerprint(const void* data, std::size_t bytes, const Threading& threading) {
  if (bytes == 0 || !data) return mix64(0x51ed270b27ad4fcdULL);
  constexpr std::size_t chunk = std::size_t(1) << 18;  // 256 KiB
  const std::size_t chunks = (bytes + chunk - 1) / chunk;
  std::vector<std::uint64_t> parts(chunks);
  const auto* p = static_cast<const unsigned char*>(data);
  parallel_for(chunks, 1, threading, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      const std::size_t off = c * chunk;
      parts[c] = hash_chunk(p + off, std::min(chunk, bytes - off), c);
    }
  });
  std::uint64_t h = mix64(bytes);
  for (std::uint64_t x : parts) h = hash_combine(h, x);
  return h;
}

}  // namespace tsubu::detail
