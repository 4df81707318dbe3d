#pragma once
// A cheap cycle counter for per-stage timing inside the ray loop. Reading steady_clock twice
// per chunk of samples would cost more than the samples; the TSC costs a few cycles and is
// converted to milliseconds once per render against steady_clock.
#include <chrono>
#include <cstdint>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace dasray {

// Building with -DDASRAY_NO_STAGE_TIMING turns the counter off, to measure what the stage
// timing itself costs (docs/ALGORITHM.md).
inline std::uint64_t stage_ticks() {
#if defined(DASRAY_NO_STAGE_TIMING)
  return 0;
#elif defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

// Measures how many ticks one millisecond holds over the span between construction and ms().
class TickCalibration {
 public:
  TickCalibration() : t0_(std::chrono::steady_clock::now()), ticks0_(stage_ticks()) {}
  double ticks_per_ms() const {
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
    const double ticks = static_cast<double>(stage_ticks() - ticks0_);
    return ms > 0 ? ticks / ms : 1.0;
  }

 private:
  std::chrono::steady_clock::time_point t0_;
  std::uint64_t ticks0_;
};

}  // namespace dasray
