// What every benchmark reports besides its timings: the CPU it ran on and the
// peak memory of the process.
#pragma once

#include <fstream>
#include <string>

#include <sys/resource.h>

#include <benchmark/benchmark.h>

namespace tsubu::bench {

inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// Peak resident set size of this process so far, in MiB.
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

inline void add_context() {
  benchmark::AddCustomContext("cpu", cpu_model());
}

}  // namespace tsubu::bench
