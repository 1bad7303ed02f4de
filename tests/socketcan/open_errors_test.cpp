// open() failures that need no CAN bus: bad options (checked before any system call) and a
// kernel without SocketCAN (this project's machines; skipped where the kernel has CAN).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <string>

#include "fj/hal/socketcan/socket_can_bus.hpp"

namespace {

using fj::hal::CanIdFilter;
using fj::hal::SocketCanBus;
using fj::hal::SocketCanOptions;

bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) ::close(fd);
  return fd >= 0 || errno != EAFNOSUPPORT;
}

TEST(SocketCanOpen, KernelWithoutCanSaysSoAndPointsAtTheGuest) {
  if (kernel_has_can()) GTEST_SKIP() << "this kernel has SocketCAN; the message cannot be provoked";
  SocketCanBus bus;
  const auto st = bus.open("vcan0");
  EXPECT_FALSE(st.ok());
  EXPECT_EQ(st.error_number, EAFNOSUPPORT);
  EXPECT_EQ(std::string(st.what()),
            "this kernel has no SocketCAN support (CONFIG_CAN); run inside toolchain/uml-run "
            "(or toolchain/with-vcan)");
  EXPECT_FALSE(bus.is_open());
}

TEST(SocketCanOpen, BadOptionsAreRefusedBeforeTouchingTheKernel) {
  SocketCanBus bus;
  SocketCanOptions zero_tick;
  zero_tick.tick_period_ns = 0;
  auto st = bus.open("vcan0", zero_tick);
  EXPECT_EQ(st.error_number, EINVAL);
  EXPECT_NE(std::string(st.what()).find("tick_period_ns"), std::string::npos) << st.what();

  st = bus.open("a_name_longer_than_ifnamsiz");
  EXPECT_EQ(st.error_number, EINVAL);
  EXPECT_NE(std::string(st.what()).find("longer than 15"), std::string::npos) << st.what();

  const std::array<CanIdFilter, 1> wide{CanIdFilter{0x800, 0x7FF, false}};
  SocketCanOptions bad_filter;
  bad_filter.filters = wide;
  st = bus.open("vcan0", bad_filter);
  EXPECT_EQ(st.error_number, EINVAL);
  EXPECT_NE(std::string(st.what()).find("11-bit"), std::string::npos) << st.what();

  std::array<CanIdFilter, fj::hal::kMaxSocketCanFilters + 1> many{};
  SocketCanOptions too_many;
  too_many.filters = many;
  st = bus.open("vcan0", too_many);
  EXPECT_EQ(st.error_number, EINVAL);
  EXPECT_FALSE(bus.is_open());
}

TEST(SocketCanOpen, ClosedBusRefusesIo) {
  SocketCanBus bus;
  fj::hal::CanFrame f;
  EXPECT_EQ(bus.send(f), fj::hal::IoResult::kError);
  EXPECT_EQ(bus.receive(f), fj::hal::IoResult::kError);
  EXPECT_EQ(bus.request_bus_off_recovery(), fj::hal::IoResult::kError);
}

}  // namespace
