#pragma once
// Shared set-up of the tests that need a real CAN interface (vcan0, or FJ_TEST_CAN_IFACE):
// two SocketCanBus objects on it, or GTEST_SKIP() with the reason when this kernel has no CAN
// or no such interface (run them through toolchain/with-vcan, which boots a guest if needed).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <time.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "fj/hal/socketcan/socket_can_bus.hpp"

namespace fj::test {

inline std::string can_iface() {
  const char* env = std::getenv("FJ_TEST_CAN_IFACE");
  return env != nullptr && env[0] != '\0' ? env : "vcan0";
}

// Opens `bus` on the test interface; false (with `why` set) when the test cannot run here.
inline bool open_or_explain(hal::SocketCanBus& bus, const hal::SocketCanOptions& options,
                            std::string& why) {
  const hal::SocketCanStatus st = bus.open(can_iface().c_str(), options);
  if (st.ok()) return true;
  why = std::string("cannot open ") + can_iface() + ": " + st.what();
  return false;
}

#define FJ_OPEN_OR_SKIP(bus, options)                            \
  do {                                                           \
    std::string why_;                                            \
    if (!::fj::test::open_or_explain((bus), (options), why_))    \
      GTEST_SKIP() << why_ << " -- run via toolchain/with-vcan"; \
  } while (0)

inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Polls receive() until a frame arrives or `timeout` passes. vcan delivers synchronously
// inside send(), so the first call normally succeeds; the timeout only bounds a failing test.
inline hal::IoResult receive_within(
    hal::CanBus& bus, hal::CanFrame& f,
    std::chrono::milliseconds timeout = std::chrono::milliseconds(1000)) {
  const std::int64_t deadline = monotonic_ns() + timeout.count() * 1'000'000;
  hal::IoResult r = bus.receive(f);
  while (r == hal::IoResult::kBusy && monotonic_ns() < deadline) {
    timespec pause{0, 100'000};
    nanosleep(&pause, nullptr);
    r = bus.receive(f);
  }
  return r;
}

inline hal::CanFrame data_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t fill = 0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

}  // namespace fj::test
