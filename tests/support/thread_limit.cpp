// oneTBB caps worker threads at the core count by default, so on a 2-core
// machine a private arena of 3 or 8 threads would quietly run on 2. The
// determinism tests must really run those thread counts: lift the cap for the
// test binary (only here; the library never sets global TBB state).
#include <tbb/global_control.h>

namespace {
const tbb::global_control kAllowManyThreads(tbb::global_control::max_allowed_parallelism, 16);
}  // namespace
