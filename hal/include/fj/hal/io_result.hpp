#pragma once
// Result of every non-blocking HAL I/O call. Stable numbers (they appear in logs).
#include <cstdint>

namespace fj::hal {

enum class IoResult : std::uint8_t {
  kOk = 0,     // the operation completed (a frame was queued / read, a value was sampled)
  kBusy = 1,   // nothing to do right now: receive queue empty, transmit queue full; retry later
  kError = 2,  // the operation failed and will not succeed by retrying at once (bus-off,
               // device absent, sensor CRC error); the caller raises the matching fault
};

constexpr const char* describe(IoResult r) {
  switch (r) {
    case IoResult::kOk:
      return "ok";
    case IoResult::kBusy:
      return "busy";
    case IoResult::kError:
      return "error";
  }
  return "unknown io result";
}

}  // namespace fj::hal
