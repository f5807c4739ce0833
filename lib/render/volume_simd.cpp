#include "render/volume_simd.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace tsubu::detail {

namespace {
std::atomic<bool> g_forced_off{false};
}  // namespace

bool volume_simd_available() {
  static const bool cpu = __builtin_cpu_supports("avx2");
  return cpu;
}

bool volume_simd_enabled() {
  static const bool env_off = [] {
    const char* e = std::getenv("TSUBU_VOLUME_SIMD");
    return e != nullptr && std::strcmp(e, "0") == 0;
  }();
  return volume_simd_available() && !env_off && !g_forced_off.load(std::memory_order_relaxed);
}

void set_volume_simd(bool on) {
  g_forced_off.store(!on, std::memory_order_relaxed);
}

int volume_simd_prefetch_steps() {
  static const int steps = [] {
    const char* e = std::getenv("TSUBU_VOLUME_PREFETCH");
    if (e == nullptr) return 8;
    const long v = std::strtol(e, nullptr, 10);
    return int(v < 0 ? 0 : v > 64 ? 64 : v);
  }();
  return steps;
}

}  // namespace tsubu::detail
