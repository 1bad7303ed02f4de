#pragma once
// A value together with the tick it was produced in, so every consumer can compute its age and
// refuse stale data (staleness is data, not a guess).
#include "fj/hal/tick.hpp"

namespace fj {

template <class T>
struct Sample {
  T value{};
  Tick tick = 0;       // the tick `value` was produced (measured, received) in
  bool valid = false;  // false until the first value arrives; then age() is meaningful

  static constexpr Sample at(const T& v, Tick produced) { return Sample{v, produced, true}; }

  // Ticks since production; kNeverTick when nothing was ever produced; 0 if `tick` is ahead.
  constexpr Tick age(Tick now) const { return valid ? ticks_since(now, tick) : kNeverTick; }

  // Produced, and no older than `max_age` ticks at `now`.
  constexpr bool fresh(Tick now, Tick max_age) const { return valid && age(now) <= max_age; }
};

}  // namespace fj
