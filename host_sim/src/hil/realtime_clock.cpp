#include "fj/sim/hil/realtime_clock.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace fj::sim::hil {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool sleep_until_ns(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  return clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == 0;
}

RealtimeSetup enter_realtime(const char* tool, int priority) {
  RealtimeSetup r;
  sched_param p{};
  p.sched_priority = priority;
  std::string missing;
  if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
    r.fifo = true;
  } else {
    missing = std::string("SCHED_FIFO ") + std::to_string(priority) + " (" + std::strerror(errno) + ")";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.locked = true;
  } else {
    if (!missing.empty()) missing += ", ";
    missing += std::string("mlockall (") + std::strerror(errno) + ")";
  }
  if (!missing.empty())
    r.notice = std::string(tool) + ": notice: running without " + missing +
               "; timing is best effort (grant CAP_SYS_NICE and CAP_IPC_LOCK, or run as root)";
  return r;
}

}  // namespace fj::sim::hil
