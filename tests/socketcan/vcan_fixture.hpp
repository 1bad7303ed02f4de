#pragma once
// Shared set-up of the tests that need a real CAN interface (vcan0, or FJ_TEST_CAN_IFACE): two
// SocketCanBus objects on it. A test skips only where this machine cannot have the interface
// (can_unavailable: no SocketCAN in the kernel, or no such interface and no vcan module; run it
// through toolchain/with-vcan, which boots a guest), cannot create one of its own
// (cannot_create_vcan), or lacks a tool (FJ_NEED_TOOL; a failure under CI=true). Every other
// failure of open() is a test failure, with open()'s message.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fj/hal/socketcan/socket_can_bus.hpp"

namespace fj::test {

inline std::string can_iface() {
  const char* env = std::getenv("FJ_TEST_CAN_IFACE");
  return env != nullptr && env[0] != '\0' ? env : "vcan0";
}

inline bool env_is(const char* name, const char* value) {
  const char* env = std::getenv(name);
  return env != nullptr && std::strcmp(env, value) == 0;
}

// Inside the project's guest (toolchain/vm-run or uml-run; guest-init sets FJ_IN_UML=1), which
// has loaded the CAN modules and created every requested interface with MTU 72 as root: nothing
// CAN-related is missing there for a reason outside the project.
inline bool in_project_guest() { return env_is("FJ_IN_UML", "1"); }

// CI=true: toolchain/setup.sh has installed every package, so none may be missing.
inline bool in_ci() { return env_is("CI", "true"); }

// Why this kernel cannot do SocketCAN, or "": socket(PF_CAN, SOCK_RAW, CAN_RAW) fails with
// EAFNOSUPPORT (no CAN) or EPROTONOSUPPORT (no CAN_RAW).
inline std::string kernel_lacks_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (fd < 0 && (err == EAFNOSUPPORT || err == EPROTONOSUPPORT))
    return std::string("this kernel has no SocketCAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): ") +
           std::strerror(err) + ")";
  return "";
}

// Why `iface` cannot exist on this machine, or "" when it can (then a failure to open it is the
// code's): the kernel has no SocketCAN, or the interface is absent and the vcan module is not
// loaded. Never a reason inside the project's guest.
inline std::string can_unavailable(const std::string& iface) {
  if (in_project_guest()) return "";
  std::string why = kernel_lacks_can();
  if (why.empty() && if_nametoindex(iface.c_str()) == 0 && ::access("/sys/module/vcan", F_OK) != 0)
    why = "no interface " + iface + " and no vcan module loaded on this machine";
  return why;
}

// Why a test cannot create its own vcan interface here, or "" when it can (then a failed
// `ip link add` is a failure): that needs root, SocketCAN and the vcan module, which `ip link
// add` loads on demand (so it is asked after a failed attempt). Never a reason inside the
// project's guest.
inline std::string cannot_create_vcan() {
  if (in_project_guest()) return "";
  if (::geteuid() != 0) return "creating a vcan interface needs root";
  std::string why = kernel_lacks_can();
  if (why.empty() && ::access("/sys/module/vcan", F_OK) != 0)
    why = "the vcan module cannot be loaded on this machine";
  return why;
}

// Why `tool` (from Debian package `package`) cannot be run here, or "" when it is on PATH.
inline std::string missing_tool(const std::string& tool, const std::string& package) {
  const std::string probe = "command -v " + tool + " >/dev/null 2>&1";
  if (std::system(probe.c_str()) == 0) return "";
  return tool + " not found (package " + package + ": bash toolchain/setup.sh)";
}

}  // namespace fj::test

// Opens `bus` on `iface`: skips where the interface cannot exist on this machine, else fails
// the test with open()'s error.
#define FJ_OPEN_IFACE_OR_SKIP(bus, iface, options)                                            \
  do {                                                                                        \
    const std::string iface_ = (iface);                                                       \
    const ::fj::hal::SocketCanStatus st_ = (bus).open(iface_.c_str(), (options));             \
    if (!st_.ok()) {                                                                          \
      const std::string why_ = ::fj::test::can_unavailable(iface_);                           \
      if (!why_.empty()) GTEST_SKIP() << why_ << " -- run via toolchain/with-vcan";           \
      FAIL() << "SocketCanBus::open(\"" << iface_ << "\") failed where CAN is available: "     \
             << st_.what() << " (errno " << st_.error_number << ")";                          \
    }                                                                                         \
  } while (0)

#define FJ_OPEN_OR_SKIP(bus, options) FJ_OPEN_IFACE_OR_SKIP(bus, ::fj::test::can_iface(), options)

// Skips when `tool` is not installed; under CI=true that is a failure.
#define FJ_NEED_TOOL(tool, package)                                                \
  do {                                                                             \
    const std::string why_ = ::fj::test::missing_tool((tool), (package));          \
    if (!why_.empty()) {                                                           \
      if (::fj::test::in_ci()) FAIL() << why_ << " (CI=true: nothing may be missing)"; \
      GTEST_SKIP() << why_;                                                        \
    }                                                                              \
  } while (0)

// Runs `command`, a shell command creating a test's own vcan interface with iproute2; when it
// fails, skips where this machine cannot create one (cannot_create_vcan), else fails the test.
#define FJ_CREATE_VCAN_OR_SKIP(command)                                                  \
  do {                                                                                   \
    FJ_NEED_TOOL("ip", "iproute2");                                                      \
    if (std::system(command) != 0) {                                                     \
      const std::string why_ = ::fj::test::cannot_create_vcan();                         \
      if (!why_.empty()) GTEST_SKIP() << why_;                                           \
      FAIL() << "could not create a vcan interface (root, SocketCAN and vcan are here): " \
             << (command);                                                               \
    }                                                                                    \
  } while (0)

namespace fj::test {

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
