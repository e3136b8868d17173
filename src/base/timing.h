// base/timing.h: wall time of a stage, the one clock every report uses
// (BakeStages, compare's variants, the refinement passes). Internal.
#pragma once

#include <chrono>

namespace litbake::detail {

using Clock = std::chrono::steady_clock;

// Seconds from t0 to now.
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace litbake::detail
