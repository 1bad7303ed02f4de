// Bus state from error frames, and an interface that goes down. vcan never produces error
// frames itself, so a raw socket injects them (the kernel loops an error-flagged frame back to
// sockets whose CAN_RAW_ERR_FILTER matches, exactly as a driver's report would arrive).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vcan_fixture.hpp"

namespace {

using fj::hal::BusState;
using fj::hal::CanFrame;
using fj::hal::IoResult;
using fj::hal::SocketCanBus;
using fj::hal::SocketCanOptions;
using fj::test::data_frame;

// A raw socket that writes error frames as a CAN driver would report them.
class ErrorInjector {
 public:
  explicit ErrorInjector(const std::string& iface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) return;
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(iface.c_str()));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~ErrorInjector() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  bool inject(std::uint32_t classes, std::uint8_t ctrl = 0, std::uint8_t tec = 0,
              std::uint8_t rec = 0) {
    can_frame k{};
    k.can_id = CAN_ERR_FLAG | classes;
    k.len = CAN_ERR_DLC;
    k.data[1] = ctrl;
    k.data[6] = tec;
    k.data[7] = rec;
    return ::write(fd_, &k, sizeof k) == static_cast<ssize_t>(sizeof k);
  }

 private:
  int fd_ = -1;
};

// Reads until the queue is empty (error frames are consumed inside receive()).
void drain(SocketCanBus& bus) {
  CanFrame f;
  while (bus.receive(f) == IoResult::kOk) {
  }
}

TEST(SocketCanBusState, ErrorFramesDriveBusStateCountersAndSend) {
  SocketCanBus bus, tx;
  FJ_OPEN_OR_SKIP(bus, SocketCanOptions{});
  FJ_OPEN_OR_SKIP(tx, SocketCanOptions{});
  ErrorInjector inj(fj::test::can_iface());
  ASSERT_TRUE(inj.ok()) << std::strerror(errno);

  ASSERT_TRUE(inj.inject(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 136, 3));
  drain(bus);
  // vcan loops an error-flagged frame back to every socket whose CAN_RAW_ERR_FILTER matches: none
  // seen means SocketCanBus did not subscribe to error frames (or did not count them).
  ASSERT_GT(bus.error_state().error_frames, 0u)
      << "an injected error frame did not reach SocketCanBus (CAN_RAW_ERR_FILTER not set?)";
  EXPECT_EQ(bus.bus_state(), BusState::kErrorPassive);
  EXPECT_EQ(bus.tx_error_count(), 136);
  EXPECT_EQ(bus.rx_error_count(), 3);
  EXPECT_EQ(bus.send(data_frame(0x00E, 4)), IoResult::kOk) << "error-passive still sends";

  ASSERT_TRUE(inj.inject(CAN_ERR_BUSOFF));
  drain(bus);
  EXPECT_EQ(bus.bus_state(), BusState::kBusOff);
  EXPECT_EQ(bus.send(data_frame(0x00E, 4)), IoResult::kError) << "no sending while bus-off";
  EXPECT_EQ(bus.request_bus_off_recovery(), IoResult::kError) << "restart-ms does this on Linux";

  ASSERT_TRUE(inj.inject(CAN_ERR_RESTARTED));
  drain(bus);
  EXPECT_EQ(bus.bus_state(), BusState::kErrorActive);
  EXPECT_EQ(bus.tx_error_count(), 0);
  EXPECT_EQ(bus.send(data_frame(0x00E, 4)), IoResult::kOk);
  EXPECT_EQ(bus.error_state().error_frames, 3u);

  // A data frame queued behind error frames still comes out of one receive() call.
  ASSERT_TRUE(inj.inject(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));
  ASSERT_EQ(tx.send(data_frame(0x009, 8)), IoResult::kOk);
  CanFrame got;
  ASSERT_EQ(bus.receive(got), IoResult::kOk);
  EXPECT_EQ(got.id, 0x009u);
  EXPECT_EQ(bus.rx_overrun_count(), 1u) << "a controller RX overflow counts as an overrun";
}

TEST(SocketCanBusState, ErrorFramesCanBePassedThroughOrIgnored) {
  SocketCanOptions pass;
  pass.pass_error_frames = true;
  SocketCanOptions ignore;
  ignore.error_frames = false;
  SocketCanBus passing, ignoring;
  FJ_OPEN_OR_SKIP(passing, pass);
  FJ_OPEN_OR_SKIP(ignoring, ignore);
  ErrorInjector inj(fj::test::can_iface());
  ASSERT_TRUE(inj.ok());
  ASSERT_TRUE(inj.inject(CAN_ERR_BUSOFF));

  CanFrame got;
  ASSERT_EQ(fj::test::receive_within(passing, got), IoResult::kOk);
  EXPECT_TRUE(got.is_error());
  EXPECT_EQ(got.id, CAN_ERR_BUSOFF);
  EXPECT_EQ(passing.bus_state(), BusState::kBusOff);

  EXPECT_EQ(ignoring.receive(got), IoResult::kBusy);
  EXPECT_EQ(ignoring.bus_state(), BusState::kErrorActive);
}

// Needs root and iproute2 (both present in the guest; elsewhere without them it skips). Creates
// its own interface so the others are not disturbed.
class SocketCanInterfaceDown : public ::testing::Test {
 protected:
  static constexpr const char* kIface = "vcan8";
  void SetUp() override {
    SocketCanBus probe;
    FJ_OPEN_OR_SKIP(probe, SocketCanOptions{});
    FJ_CREATE_VCAN_OR_SKIP("ip link add dev vcan8 type vcan 2>/dev/null && ip link set up vcan8");
    created_ = true;
  }
  void TearDown() override {
    if (created_) (void)std::system("ip link del dev vcan8");
  }
  bool created_ = false;
};

TEST_F(SocketCanInterfaceDown, SendAndReceiveReportErrorOnceTheInterfaceIsDown) {
  SocketCanBus bus;
  const auto st = bus.open(kIface);
  ASSERT_TRUE(st.ok()) << st.what();
  ASSERT_EQ(bus.send(data_frame(0x00E, 4)), IoResult::kOk);
  ASSERT_EQ(std::system("ip link set down vcan8"), 0);

  CanFrame got;
  EXPECT_EQ(bus.receive(got), IoResult::kError) << "the socket reports the interface going down";
  EXPECT_EQ(bus.stats().last_errno, ENETDOWN);
  EXPECT_EQ(bus.send(data_frame(0x00E, 4)), IoResult::kError);
  EXPECT_EQ(bus.stats().last_errno, ENETDOWN);

  SocketCanBus late;
  const auto down = late.open(kIface);
  EXPECT_EQ(down.error_number, ENETDOWN);
  EXPECT_EQ(std::string(down.what()), "CAN interface 'vcan8' is down (ip link set up vcan8)");
}

}  // namespace
