// The master's boot by SDO (Cia402DriveBus with boot tables) against the simulated CiA 402
// drive's object dictionary and SDO server, booted with factory defaults: the default tables
// configure it, and its injected faults (wrong identity, a read-only object, silence to SDO,
// a reboot after the start) end as the named boot faults or a reconfiguration.
#include <gtest/gtest.h>

#include <array>
#include <deque>
#include <string>
#include <vector>

#include "fj/hal/can_bus.hpp"
#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/sim/sim_cia402_drive.hpp"
#include "fj/sim/sim_cia402_od.hpp"

namespace fj::sim {
namespace {

namespace c4 = protocol::cia402;
namespace co = protocol::canopen;

constexpr std::uint64_t kBootPeriod_us = 1000;

class BootFakeEndpoint final : public hal::CanBus {
 public:
  hal::IoResult send(const hal::CanFrame& frame) override {
    sent.push_back(frame);
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame& frame) override {
    if (rx.empty()) return hal::IoResult::kBusy;
    frame = rx.front();
    rx.pop_front();
    return hal::IoResult::kOk;
  }
  hal::BusState bus_state() const override { return hal::BusState::kErrorActive; }
  std::uint16_t tx_error_count() const override { return 0; }
  std::uint16_t rx_error_count() const override { return 0; }
  std::uint32_t rx_overrun_count() const override { return 0; }
  hal::IoResult request_bus_off_recovery() override { return hal::IoResult::kOk; }
  std::vector<hal::CanFrame> sent;
  std::deque<hal::CanFrame> rx;
};

// Two simulated drives (nodes 1, 2) and the master, one tick per millisecond: the master's
// frames reach the drives within the tick, the drives' answers the master at the next tick.
struct SimBootRig {
  static constexpr std::size_t N = 2;
  std::array<BootFakeEndpoint, N> ep;
  std::vector<SimCia402Drive> drives;
  c4::Cia402DriveBus<N> bus;
  Tick k = 0;
  std::array<std::uint32_t, N> rpdos_sent{};

  static SimCia402DriveOptions options(const SimCia402DriveFaults& f) {
    SimCia402DriveOptions o;
    o.factory_defaults = true;
    o.torque_scale = c4::TorqueScale{500};
    o.boot_time_us = 20'000;
    o.faults = f;
    return o;
  }
  static std::array<c4::BusBootTable, N> tables() {
    std::array<c4::BusBootTable, N> t{};
    for (std::size_t j = 0; j < N; ++j)
      t[j] = c4::to_bus_boot_table(co::default_boot_table(
          static_cast<std::uint8_t>(j + 1), {canopen::kSimVendorId, canopen::kSimProductCode, canopen::kSimRevision},
          {500, 100, 10}));
    return t;
  }
  explicit SimBootRig(const std::array<SimCia402DriveFaults, N>& faults = {})
      : bus({1, 2}, std::array<c4::DriveScaling, N>{c4::DriveScaling{{500}, {1u << 17}}, c4::DriveScaling{{500}, {1u << 17}}},
            tables(), co::BootTimeouts{50, 100}) {
    drives.reserve(N);
    for (std::size_t j = 0; j < N; ++j) drives.emplace_back(ep[j], static_cast<std::uint8_t>(j + 1), options(faults[j]));
  }

  void tick(const hal::DriveCommand<N>& cmd = {}) {
    const std::uint64_t t_us = k * kBootPeriod_us;
    for (std::size_t j = 0; j < N; ++j) {
      drives[j].publish_due(t_us, 0.0, 0.0);
      for (const hal::CanFrame& f : ep[j].sent) (void)bus.receive(f, k);
      ep[j].sent.clear();
    }
    hal::FrameBatch<c4::Cia402DriveBus<N>::kMaxFramesPerTick> out;
    (void)bus.transmit(cmd, k, out);
    for (std::size_t i = 0; i < out.count; ++i) {
      hal::CanFrame f = out.frames[i];
      f.timestamp_ticks = t_us + 100;
      for (std::size_t j = 0; j < N; ++j) {
        if (f.id == c4::cob_id_rpdo1(static_cast<std::uint8_t>(j + 1))) ++rpdos_sent[j];
        ep[j].rx.push_back(f);
      }
    }
    for (std::size_t j = 0; j < N; ++j) drives[j].process_rx(t_us + 200);
    ++k;
  }
  void run(Tick ticks, const hal::DriveCommand<N>& cmd = {}) {
    for (Tick i = 0; i < ticks; ++i) tick(cmd);
  }
  std::string fault_text(std::size_t j) const { return co::format_boot_fault(bus.boot(j).fault()).data(); }
};

TEST(Cia402SdoBoot, FactoryDefaultDrivesAreConfiguredStartedAndEnabled) {
  SimBootRig rig;
  rig.run(200);
  for (std::size_t j = 0; j < SimBootRig::N; ++j) {
    ASSERT_TRUE(rig.bus.boot(j).done()) << rig.fault_text(j);
    EXPECT_EQ(rig.drives[j].nmt_state(), c4::NmtState::kOperational);
    // 3 identity reads + every entry written and read back, one SDO round trip per tick.
    EXPECT_EQ(rig.bus.boot(j).sdo().frames_sent(), 3 + 2 * co::kDefaultBootWrites);
    EXPECT_EQ(rig.bus.boot(j).boot_ticks(), rig.bus.boot(j).sdo().frames_sent() + 1);
  }
  // The PDOs flow: feedback, and the state machine walks to operation enabled.
  hal::DriveCommand<SimBootRig::N> enable;
  enable.enable = true;
  rig.tick(enable);
  rig.run(20);
  for (std::size_t j = 0; j < SimBootRig::N; ++j) {
    EXPECT_EQ(rig.drives[j].state(), c4::State::kOperationEnabled);
    EXPECT_TRUE(rig.bus.status(j).value.enabled());
    EXPECT_TRUE(rig.bus.feedback(j).fresh(rig.k, 2));
  }
}

TEST(Cia402SdoBoot, WrongIdentityFaultsAndTheDriveIsNeverStarted) {
  SimCia402DriveFaults f;
  f.wrong_identity = true;
  SimBootRig rig({SimCia402DriveFaults{}, f});
  rig.run(200);
  EXPECT_TRUE(rig.bus.boot(0).done());
  ASSERT_TRUE(rig.bus.boot(1).faulted());
  EXPECT_EQ(rig.fault_text(1), "node 2, 0x1018:02: identity mismatch (expected 0x00000402, read 0x00000403)");
  EXPECT_NE(rig.drives[1].nmt_state(), c4::NmtState::kOperational);
  EXPECT_EQ(rig.rpdos_sent[1], 0u);
}

TEST(Cia402SdoBoot, ReadOnlyObjectFaultsWithAbort06010002) {
  SimCia402DriveFaults f;
  f.read_only_index = 0x6076;
  f.read_only_subindex = 0;
  SimBootRig rig({f, SimCia402DriveFaults{}});
  rig.run(200);
  ASSERT_TRUE(rig.bus.boot(0).faulted());
  EXPECT_EQ(rig.fault_text(0), "node 1, 0x6076:00: attempt to write a read only object (abort 0x06010002)");
  EXPECT_TRUE(rig.bus.boot(1).done());
}

TEST(Cia402SdoBoot, SilentDriveIsAnSdoTimeout) {
  SimCia402DriveFaults f;
  f.sdo_silent = true;
  SimBootRig rig({f, SimCia402DriveFaults{}});
  rig.run(200);
  ASSERT_TRUE(rig.bus.boot(0).faulted());
  EXPECT_EQ(rig.bus.boot(0).fault().kind, co::BootFaultKind::kTimeout);
  EXPECT_EQ(rig.fault_text(0), "node 1, 0x1018:01: timeout");
  EXPECT_TRUE(rig.bus.boot(1).done());
}

TEST(Cia402SdoBoot, ADriveRebootedInRunIsConfiguredAgainBeforeItsStart) {
  SimBootRig rig;
  hal::DriveCommand<SimBootRig::N> enable;
  enable.enable = true;
  rig.run(150);
  rig.tick(enable);
  rig.run(20);
  ASSERT_EQ(rig.drives[1].state(), c4::State::kOperationEnabled);
  rig.drives[1].reboot();
  rig.run(5);
  const std::uint32_t rpdos_at_reboot = rig.rpdos_sent[1];
  // Booting (20 ms), then its boot-up message: the master configures it again.
  bool seen_reconfiguring = false;
  for (int i = 0; i < 200 && !(seen_reconfiguring && rig.bus.boot(1).done()); ++i) {
    const std::uint32_t rpdos_before = rig.rpdos_sent[1];
    rig.tick();
    if (!rig.bus.boot(1).done()) {
      seen_reconfiguring = true;
      EXPECT_NE(rig.drives[1].nmt_state(), c4::NmtState::kOperational);
      EXPECT_EQ(rig.rpdos_sent[1], rpdos_before);  // no PDO until configured again
    }
  }
  ASSERT_TRUE(seen_reconfiguring);
  ASSERT_TRUE(rig.bus.boot(1).done()) << rig.fault_text(1);
  EXPECT_EQ(rig.bus.boot(1).restarts(), 1u);
  EXPECT_EQ(rig.drives[1].nmt_state(), c4::NmtState::kOperational);
  EXPECT_GT(rig.rpdos_sent[1], rpdos_at_reboot);  // sent before its boot-up was heard
  EXPECT_EQ(rig.bus.boot(0).restarts(), 0u);
  // Enabled again on request.
  rig.tick(enable);
  rig.run(20);
  EXPECT_EQ(rig.drives[1].state(), c4::State::kOperationEnabled);
}

}  // namespace
}  // namespace fj::sim
