// CAN FD over a live interface (vcan0 with MTU 72; toolchain/with-vcan and the guest set it):
// FD frames of every length class cross between two FD sockets with their BRS flag, a classic
// socket on the same interface sees only the classic frames, an FD frame is not sendable on a
// classic socket, and an interface without FD support is refused at open() with the command
// that fixes it. vcan delivers inside send(), so "not received" is one non-blocking receive.
#include <gtest/gtest.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "vcan_fixture.hpp"

namespace {

using fj::hal::CanFrame;
using fj::hal::IoResult;
using fj::hal::SocketCanBus;
using fj::hal::SocketCanOptions;
using fj::test::can_iface;
using fj::test::receive_within;

// The interface's MTU, or -1 when it cannot be read (no such interface, no CAN).
int iface_mtu(const std::string& iface) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return -1;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  const int r = ::ioctl(fd, SIOCGIFMTU, &ifr);
  ::close(fd);
  return r == 0 ? ifr.ifr_mtu : -1;
}

// The test interface must carry CAN FD (MTU 72, as the guest and with-vcan set it up). Skips
// where the interface cannot exist here, or where a host's own interface is classic; fails where
// the project set it up (the guest) or its MTU cannot be read although CAN is here.
#define FJ_FD_OR_SKIP()                                                                       \
  do {                                                                                        \
    const int mtu_ = iface_mtu(can_iface());                                                  \
    if (mtu_ != static_cast<int>(CANFD_MTU)) {                                                \
      const std::string why_ = ::fj::test::can_unavailable(can_iface());                      \
      if (!why_.empty()) GTEST_SKIP() << why_ << " -- run via toolchain/with-vcan";           \
      if (mtu_ < 0 || ::fj::test::in_project_guest())                                         \
        FAIL() << can_iface() << " has MTU " << mtu_ << ", want " << CANFD_MTU                \
               << " (toolchain/guest-init and with-vcan create it so)";                       \
      GTEST_SKIP() << can_iface() << " on this host does not carry CAN FD (MTU " << mtu_      \
                   << "; ip link set " << can_iface() << " mtu 72, as toolchain/with-vcan does)"; \
    }                                                                                         \
  } while (0)

CanFrame fd_frame(std::uint32_t id, std::uint8_t len, bool brs) {
  CanFrame f;
  f.id = id;
  f.flags = static_cast<std::uint8_t>(fj::hal::kCanFlagFd | (brs ? fj::hal::kCanFlagBrs : 0));
  f.dlc = len;
  for (std::size_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0u ^ (i * 7u));
  return f;
}

TEST(SocketCanFd, FdFramesOfEveryLengthCrossWithTheirFlagsAndClassicSocketsSeeOnlyClassic) {
  FJ_FD_OR_SKIP();
  SocketCanOptions fd_options;
  fd_options.fd_frames = true;
  SocketCanBus tx, rx, classic;
  FJ_OPEN_OR_SKIP(tx, fd_options);
  FJ_OPEN_OR_SKIP(rx, fd_options);
  FJ_OPEN_OR_SKIP(classic, SocketCanOptions{});

  std::vector<CanFrame> sent;
  for (const int len : {0, 1, 8, 12, 16, 20, 24, 32, 48, 64})
    sent.push_back(fd_frame(0x421u + static_cast<std::uint32_t>(len), static_cast<std::uint8_t>(len),
                            /*brs=*/len % 16 == 0));
  for (const CanFrame& f : sent) ASSERT_EQ(tx.send(f), IoResult::kOk) << int{f.dlc};
  for (const CanFrame& f : sent) {
    CanFrame got;
    ASSERT_EQ(receive_within(rx, got), IoResult::kOk);
    EXPECT_TRUE(fj::hal::same_on_wire(got, f)) << "length " << int{f.dlc};
  }
  CanFrame got;
  EXPECT_EQ(classic.receive(got), IoResult::kBusy) << "a classic socket received an FD frame";

  // A classic frame sent from the FD socket reaches both kinds of socket, as classic.
  CanFrame c = fj::test::data_frame(0x009, 8, 0x5A);
  ASSERT_EQ(tx.send(c), IoResult::kOk);
  ASSERT_EQ(receive_within(rx, got), IoResult::kOk);
  EXPECT_TRUE(fj::hal::same_on_wire(got, c));
  EXPECT_FALSE(got.is_fd());
  ASSERT_EQ(receive_within(classic, got), IoResult::kOk);
  EXPECT_TRUE(fj::hal::same_on_wire(got, c));

  // The same batch path as the lockstep HIL uses: FD and classic frames mixed.
  const std::vector<CanFrame> batch = {fd_frame(0x100, 64, true), c, fd_frame(0x101, 12, false)};
  ASSERT_EQ(tx.send_batch(batch), batch.size());
  for (const CanFrame& f : batch) {
    ASSERT_EQ(receive_within(rx, got), IoResult::kOk);
    EXPECT_TRUE(fj::hal::same_on_wire(got, f));
  }
}

TEST(SocketCanFd, AnFdFrameIsNotSendableOnAClassicSocket) {
  SocketCanBus classic, rx;
  FJ_OPEN_OR_SKIP(classic, SocketCanOptions{});
  FJ_OPEN_OR_SKIP(rx, SocketCanOptions{});
  EXPECT_EQ(classic.send(fd_frame(0x421, 8, true)), IoResult::kError);
  EXPECT_EQ(classic.stats().send_errors, 1u);
  CanFrame got;
  EXPECT_EQ(rx.receive(got), IoResult::kBusy);
}

// open() refuses CAN FD on an interface whose MTU is classic, naming the command that fixes it.
// Needs a second interface left at the classic MTU: created here (root, as in the guest); skipped
// only where this machine cannot create one.
TEST(SocketCanFd, OpenRefusesFdOnAClassicInterfaceAndSaysHowToFixIt) {
  const char* iface = "vcanfj9";
  FJ_CREATE_VCAN_OR_SKIP("ip link add dev vcanfj9 type vcan 2>/dev/null && ip link set vcanfj9 mtu 16 &&"
                         " ip link set up vcanfj9");
  SocketCanOptions o;
  o.fd_frames = true;
  SocketCanBus bus;
  const fj::hal::SocketCanStatus st = bus.open(iface, o);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.what()).find("ip link set vcanfj9 mtu 72"), std::string::npos) << st.what();
  EXPECT_TRUE(bus.open(iface, SocketCanOptions{}).ok()) << "classic frames still open";
  bus.close();
  (void)std::system("ip link del dev vcanfj9");
}

}  // namespace
