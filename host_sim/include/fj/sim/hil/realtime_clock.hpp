#pragma once
// Fixed-rate pacing on Linux for the HIL tools (fj-controller, fj-plant): CLOCK_MONOTONIC in
// nanoseconds, absolute sleeps, and the real-time setup (SCHED_FIFO, mlockall) where permitted.
#include <cstdint>
#include <string>

namespace fj::sim::hil {

/// CLOCK_MONOTONIC [ns].
std::int64_t monotonic_ns();

/// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until `deadline_ns`. Returns false when a
/// signal interrupted the sleep (the caller checks its stop flag and sleeps again).
bool sleep_until_ns(std::int64_t deadline_ns);

struct RealtimeSetup {
  bool fifo = false;    // SCHED_FIFO at the requested priority is in effect
  bool locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string notice;   // one line for stderr when something was not permitted; empty if all ok
};

/// Asks for SCHED_FIFO at `priority` (1..99) and locks memory. Never fails: what was not
/// permitted (no CAP_SYS_NICE / RLIMIT_RTPRIO, RLIMIT_MEMLOCK) is reported in `notice`.
RealtimeSetup enter_realtime(const char* tool, int priority);

}  // namespace fj::sim::hil
