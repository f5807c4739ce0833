// The main() of every benchmark executable that needs nothing special: Google
// Benchmark with the CPU model added to the report's context.
#include "support/bench_util.hpp"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  tsubu::bench::add_context();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
