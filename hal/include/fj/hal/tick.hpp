#pragma once
// Time on the target is a count of ticks of one monotonic clock (see clock.hpp). 64 bits so it
// never wraps in practice: at 1 MHz it wraps after ~584 000 years; uint32 would wrap after 71 min.
#include <cstdint>
#include <limits>

namespace fj {

using Tick = std::uint64_t;

// The age reported for something that was never produced: older than any finite age.
inline constexpr Tick kNeverTick = std::numeric_limits<Tick>::max();

// Ticks elapsed from `then` to `now`, saturating at 0 when `then` is in the future (a timestamp
// taken by another core or a skewed backend must not produce a huge unsigned age).
constexpr Tick ticks_since(Tick now, Tick then) {
  return now >= then ? now - then : Tick{0};
}

}  // namespace fj
