#pragma once
// The monotonic clock every timestamp in the firmware is taken from.
// Call contexts are defined in fj/hal/call_contexts.hpp.
#include <cstdint>

#include "fj/hal/tick.hpp"

namespace fj::hal {

class Clock {
 public:
  /// Context: any. Ticks since an arbitrary origin fixed at start-up; never decreases, never
  /// blocks. Two reads in the same context are ordered (the second is >= the first).
  virtual Tick now_ticks() const = 0;

  /// Context: any. The clock's rate; constant for the lifetime of the object, > 0.
  virtual std::uint32_t ticks_per_second() const = 0;

 protected:
  Clock() = default;
  Clock(const Clock&) = default;
  Clock& operator=(const Clock&) = default;
  ~Clock() = default;
};

// Seconds between two ticks of a clock running at `ticks_per_second` (pure; for logs and tests).
template <class T>
constexpr T ticks_to_seconds(Tick ticks, std::uint32_t ticks_per_second) {
  return static_cast<T>(ticks) / static_cast<T>(ticks_per_second);
}

}  // namespace fj::hal
