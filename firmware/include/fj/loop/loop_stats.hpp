#pragma once
// Counters of the loop, for telemetry and tests. All saturate rather than wrap (count(),
// count_up()): at 1 kHz a wrapping uint32 tick counter restarts from 0 after 49.7 days and would
// hide a persistent fault.
#include <cstdint>
#include <limits>

namespace fj {

template <class U>
constexpr void count(U& counter) {
  if (counter != std::numeric_limits<U>::max()) ++counter;
}

template <class U>
constexpr void count_up(U& counter, std::uint64_t n) {
  const std::uint64_t room = std::numeric_limits<U>::max() - counter;
  counter = n >= room ? std::numeric_limits<U>::max() : static_cast<U>(counter + n);
}

struct LoopStats {
  std::uint64_t ticks = 0;
  std::uint64_t run_ticks = 0;
  std::uint32_t missed_ticks = 0;       // periods skipped between ticks
  // Ticks after a jump of more than LoopOptions::max_missed_ticks periods (Run: fault 201).
  std::uint32_t overruns = 0;
  // Ticks whose `now` did not advance past the previous tick's (fault 307).
  std::uint32_t clock_not_advancing = 0;
  std::uint32_t frames_received = 0;
  std::uint32_t frames_accepted = 0;
  std::uint32_t frames_rejected = 0;
  std::uint32_t frames_sent = 0;
  std::uint32_t send_busy = 0;          // transmit queue full: frame not sent this tick
  std::uint32_t send_error = 0;
  std::uint32_t rx_drain_limit_hits = 0;  // more frames waiting than one tick may drain
  std::uint32_t link_frames_lost = 0;   // link encoder sequence gaps
  // Run ticks on which a joint's motor or link sample was older than one tick and reached the
  // controller extrapolated (one count per sample per tick), and the oldest sample so bridged.
  std::uint32_t bridged_samples = 0;
  std::uint32_t max_bridged_age_ticks = 0;
  std::uint32_t torque_saturated_ticks = 0;
  std::uint32_t torque_slew_limited_ticks = 0;
  std::uint32_t starts_refused = 0;     // run starts refused: reference far from the arm (204)
};

}  // namespace fj
