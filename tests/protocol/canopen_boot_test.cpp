// The boot of CiA 402 drives by SDO through Cia402DriveBus: NMT reset communication, boot-up,
// identity, every default-table entry written and read back, NMT start; several drives at
// once; and the faults (wrong identity, a read-only object, an SDO timeout, no boot-up, a
// drive that reboots after its start), each named.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "canopen_scripted_server.hpp"
#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"

namespace fj::protocol::cia402 {
namespace {

using canopen::BootFaultKind;
using canopen::DriveIdentity;
using canopen::testing::ScriptedSdoServer;

constexpr DriveIdentity kBootTestIdentity{0x464A5349, 0x402, 0x10000};
constexpr canopen::BootTimeouts kBootTestTimeouts{30, 50, 0};  // no retries: faults at once

// A drive as the bus sees it during boot: NMT slave (reset communication -> boot-up message,
// start -> operational), SDO server over a dictionary with every object of the default table
// (factory values 0) and 0x1018.
struct ScriptedNode {
  std::uint8_t node;
  ScriptedSdoServer sdo;
  bool operational = false;
  bool answers_nmt = true;
  std::uint32_t nmt_starts = 0;
  std::uint32_t nmt_resets = 0;
  std::uint32_t rpdos_before_start = 0;

  explicit ScriptedNode(std::uint8_t n) : node(n), sdo(n) { factory_reset(); }

  void factory_reset() {
    const canopen::DefaultBootTable t = canopen::default_boot_table(node, kBootTestIdentity, {500, 100, 10});
    for (std::size_t i = 0; i < t.n_writes; ++i) sdo.set_u32(t.writes[i].index, t.writes[i].subindex, 0, t.writes[i].size_bytes);
    sdo.set_u32(0x1018, 1, kBootTestIdentity.vendor_id, 4, false);
    sdo.set_u32(0x1018, 2, kBootTestIdentity.product_code, 4, false);
    sdo.set_u32(0x1018, 3, kBootTestIdentity.revision, 4, false);
    operational = false;
  }

  void handle(const hal::CanFrame& f, std::vector<hal::CanFrame>& replies) {
    if (f.id == kCobIdNmt && (f.data[1] == node || f.data[1] == 0)) {
      if (f.data[0] == 0x82 && answers_nmt) {
        ++nmt_resets;
        operational = false;
        replies.push_back(encode_heartbeat(node, NmtState::kBootUp));
      }
      if (f.data[0] == 0x01) {
        ++nmt_starts;
        operational = true;
      }
      return;
    }
    if (f.id == cob_id_rpdo1(node) && !operational) ++rpdos_before_start;
    if (const auto r = sdo.handle(f)) replies.push_back(*r);
  }
};

template <std::size_t N>
struct BootRig {
  std::array<std::uint8_t, N> nodes{};
  std::vector<ScriptedNode> drives;
  Cia402DriveBus<N> bus;
  std::vector<hal::CanFrame> sent;
  std::vector<hal::CanFrame> pending;  // replies, received at the next tick
  Tick now = 0;

  static std::array<BusBootTable, N> tables(const std::array<std::uint8_t, N>& nodes) {
    std::array<BusBootTable, N> t{};
    for (std::size_t j = 0; j < N; ++j)
      t[j] = to_bus_boot_table(canopen::default_boot_table(nodes[j], kBootTestIdentity, {500, 100, 10}));
    return t;
  }
  explicit BootRig(const std::array<std::uint8_t, N>& n, const canopen::BootTimeouts& t = kBootTestTimeouts)
      : nodes(n), bus(n, std::array<DriveScaling, N>{}, tables(n), t) {
    for (const std::uint8_t id : n) drives.emplace_back(id);
  }

  void tick(hal::DriveCommand<N> cmd = {}) {
    for (const hal::CanFrame& f : pending) (void)bus.receive(f, now);
    pending.clear();
    hal::FrameBatch<Cia402DriveBus<N>::kMaxFramesPerTick> out;
    (void)bus.transmit(cmd, now, out);
    EXPECT_EQ(out.overflowed, 0u);
    for (std::size_t i = 0; i < out.count; ++i) {
      sent.push_back(out.frames[i]);
      for (ScriptedNode& d : drives) d.handle(out.frames[i], pending);
    }
    ++now;
  }
  bool run_until_settled(Tick max_ticks = 1000) {
    for (Tick k = 0; k < max_ticks; ++k) {
      tick();
      bool settled = true;
      for (std::size_t j = 0; j < N; ++j)
        if (!bus.boot(j).done() && !bus.boot(j).faulted()) settled = false;
      if (settled) return true;
    }
    return false;
  }
  std::size_t count_sent(std::uint32_t id) const {
    std::size_t n = 0;
    for (const hal::CanFrame& f : sent) n += f.id == id ? 1 : 0;
    return n;
  }
  std::string fault_text(std::size_t j) const { return canopen::format_boot_fault(bus.boot(j).fault()).data(); }
};

TEST(CanopenBoot, TwoDrivesBootConcurrentlyAndHoldTheDefaultTable) {
  BootRig<2> rig({1, 2});
  ASSERT_TRUE(rig.bus.config_status().ok());
  ASSERT_TRUE(rig.run_until_settled());
  const canopen::DefaultBootTable want = canopen::default_boot_table(2, kBootTestIdentity, {500, 100, 10});
  for (std::size_t j = 0; j < 2; ++j) {
    const auto& b = rig.bus.boot(j);
    ASSERT_TRUE(b.done()) << rig.fault_text(j);
    EXPECT_EQ(rig.drives[j].nmt_resets, 1u);
    EXPECT_EQ(rig.drives[j].nmt_starts, 1u);
    EXPECT_EQ(rig.drives[j].rpdos_before_start, 0u);  // no PDO to an unconfigured drive
    // One SDO round trip per tick, 3 identity reads and two transfers per entry, after the
    // tick of the reset and the one of the boot-up message.
    const std::size_t sdo_requests = rig.count_sent(canopen::cob_id_sdo_rx(rig.nodes[j]));
    EXPECT_EQ(sdo_requests, 3 + 2 * want.n_writes);
    EXPECT_EQ(b.boot_ticks(), sdo_requests + 1);
  }
  EXPECT_EQ(rig.bus.boot(0).boot_ticks(), rig.bus.boot(1).boot_ticks());  // concurrent, not serial
  // What the drives hold is the table (node 2's COB-IDs carry its node id).
  for (std::size_t i = 0; i < want.n_writes; ++i) {
    // Entries written twice (COB-IDs, mapping counts) hold their last value.
    std::uint32_t last = want.writes[i].value;
    for (std::size_t k = i + 1; k < want.n_writes; ++k)
      if (want.writes[k].index == want.writes[i].index && want.writes[k].subindex == want.writes[i].subindex)
        last = want.writes[k].value;
    EXPECT_EQ(rig.drives[1].sdo.get_u32(want.writes[i].index, want.writes[i].subindex), last)
        << std::hex << want.writes[i].index << ":" << int(want.writes[i].subindex);
  }
  // After the boot the bus sends RPDO1 to each drive.
  rig.tick();
  EXPECT_GT(rig.count_sent(cob_id_rpdo1(1)), 0u);
  EXPECT_FALSE(rig.bus.status(0).value.error);
}

TEST(CanopenBoot, WrongIdentityFaultsNamingTheNodeAndTheObject) {
  BootRig<2> rig({1, 2});
  rig.drives[1].sdo.set_u32(0x1018, 2, 0x403, 4, false);
  ASSERT_TRUE(rig.run_until_settled());
  EXPECT_TRUE(rig.bus.boot(0).done());
  ASSERT_TRUE(rig.bus.boot(1).faulted());
  const canopen::BootFault& f = rig.bus.boot(1).fault();
  EXPECT_EQ(f.kind, BootFaultKind::kIdentityMismatch);
  EXPECT_EQ(f.node, 2);
  EXPECT_EQ(f.index, 0x1018);
  EXPECT_EQ(f.subindex, 2);
  EXPECT_EQ(rig.fault_text(1), "node 2, 0x1018:02: identity mismatch (expected 0x00000402, read 0x00000403)");
  EXPECT_EQ(rig.drives[1].nmt_starts, 0u);
  rig.tick();
  EXPECT_EQ(rig.count_sent(cob_id_rpdo1(2)), 0u);
  // The drive's status carries the error once it is heard.
  std::vector<hal::CanFrame> hb{encode_heartbeat(2, NmtState::kPreOperational)};
  (void)rig.bus.receive(hb[0], rig.now);
  EXPECT_TRUE(rig.bus.status(1).value.error);
  // Latched: more ticks do not clear it; a fault reset restarts the boot, which now succeeds.
  for (int k = 0; k < 100; ++k) rig.tick();
  EXPECT_TRUE(rig.bus.boot(1).faulted());
  rig.drives[1].sdo.set_u32(0x1018, 2, 0x402, 4, false);
  hal::DriveCommand<2> reset;
  reset.clear_faults = true;
  rig.tick(reset);
  ASSERT_TRUE(rig.run_until_settled());
  EXPECT_TRUE(rig.bus.boot(1).done());
  EXPECT_EQ(rig.drives[1].nmt_resets, 2u);
}

TEST(CanopenBoot, ReadOnlyObjectFaultsWithTheAbortCodeName) {
  BootRig<1> rig({3});
  rig.drives[0].sdo.set_u32(0x6076, 0, 1000, 4, false);
  ASSERT_TRUE(rig.run_until_settled());
  ASSERT_TRUE(rig.bus.boot(0).faulted());
  EXPECT_EQ(rig.bus.boot(0).fault().kind, BootFaultKind::kAbort);
  EXPECT_EQ(rig.bus.boot(0).fault().abort_code, 0x06010002u);
  EXPECT_EQ(rig.fault_text(0), "node 3, 0x6076:00: attempt to write a read only object (abort 0x06010002)");
  EXPECT_EQ(rig.drives[0].nmt_starts, 0u);
}

TEST(CanopenBoot, SdoTimeoutFaultsAfterItsTicksAndAbortsTheTransfer) {
  BootRig<2> rig({1, 2});
  rig.drives[0].sdo.silent = true;
  ASSERT_TRUE(rig.run_until_settled());
  ASSERT_TRUE(rig.bus.boot(0).faulted());
  const canopen::BootFault& f = rig.bus.boot(0).fault();
  EXPECT_EQ(f.kind, BootFaultKind::kTimeout);
  EXPECT_EQ(rig.fault_text(0), "node 1, 0x1018:01: timeout");
  // Reset at tick 0, boot-up and the first request at tick 1, the fault 30 ticks later.
  EXPECT_EQ(f.at, 1 + kBootTestTimeouts.sdo_timeout_ticks);
  rig.tick();
  EXPECT_EQ(rig.drives[0].sdo.requests, 2u);  // the upload, then the abort 0x05040000
  EXPECT_EQ(rig.count_sent(canopen::cob_id_sdo_rx(1)), 2u);
  const hal::CanFrame* last_sdo = nullptr;
  for (const hal::CanFrame& s : rig.sent)
    if (s.id == 0x601u) last_sdo = &s;
  ASSERT_NE(last_sdo, nullptr);
  EXPECT_EQ(canopen::sdo_command_specifier(last_sdo->data[0]), canopen::sdo_cs::kAbort);
  EXPECT_EQ(canopen::sdo_data_u32(*last_sdo), 0x05040000u);
  // The other drive booted regardless.
  EXPECT_TRUE(rig.bus.boot(1).done());
}

TEST(CanopenBoot, ALostAnswerIsRetriedAfterItsTimeoutAndTheBootCompletes) {
  BootRig<1> rig({1}, canopen::BootTimeouts{30, 50, 2});
  rig.drives[0].sdo.drop_responses = 1;  // the first identity read's answer is lost
  ASSERT_TRUE(rig.run_until_settled());
  ASSERT_TRUE(rig.bus.boot(0).done()) << rig.fault_text(0);
  EXPECT_EQ(rig.bus.boot(0).retries(), 1u);
  EXPECT_EQ(rig.drives[0].sdo.aborts_received, 1u);
  EXPECT_EQ(rig.drives[0].sdo.last_abort_code, 0x05040000u);
  // The timeout (30 ticks) and the abort's tick on top of the undisturbed boot.
  EXPECT_EQ(rig.bus.boot(0).boot_ticks(), 1 + 3 + 2 * canopen::kDefaultBootWrites + 30 + 1);
  // Three losses in a row exhaust two retries: the fault names the timeout.
  BootRig<1> lossy({1}, canopen::BootTimeouts{30, 50, 2});
  lossy.drives[0].sdo.drop_responses = 3;
  ASSERT_TRUE(lossy.run_until_settled());
  ASSERT_TRUE(lossy.bus.boot(0).faulted());
  EXPECT_EQ(lossy.fault_text(0), "node 1, 0x1018:01: timeout");
  EXPECT_EQ(lossy.bus.boot(0).retries(), 2u);
}

TEST(CanopenBoot, ADriveReportingOperationEnabledBeforeItsBootIsDoneIsNotEnabled) {
  BootRig<1> rig({3});
  rig.drives[0].answers_nmt = false;  // the reset is lost: the drive stays as it was, running
  rig.tick();
  ASSERT_FALSE(rig.bus.boot(0).done());
  (void)rig.bus.receive(encode_heartbeat(3, NmtState::kOperational), rig.now);
  (void)rig.bus.receive(encode_tpdo1(3, {statusword_of(State::kOperationEnabled), 0}), rig.now);
  EXPECT_EQ(rig.bus.state(0), State::kOperationEnabled);  // what the drive says
  EXPECT_EQ(rig.bus.status(0).value.state, hal::DriveState::kUnknown);  // not configured by this master
  rig.tick();
  EXPECT_EQ(rig.count_sent(cob_id_rpdo1(3)), 0u);
}

TEST(CanopenBoot, NoBootUpMessageIsATimeout) {
  BootRig<1> rig({5});
  rig.drives[0].answers_nmt = false;
  ASSERT_TRUE(rig.run_until_settled());
  ASSERT_TRUE(rig.bus.boot(0).faulted());
  EXPECT_EQ(rig.bus.boot(0).fault().kind, BootFaultKind::kBootUpTimeout);
  EXPECT_EQ(rig.bus.boot(0).fault().at, kBootTestTimeouts.bootup_timeout_ticks);
  EXPECT_EQ(rig.fault_text(0), "node 5: timeout (no boot-up message)");
}

TEST(CanopenBoot, ADriveThatRebootsAfterItsStartIsConfiguredAgainBeforeItsNextStart) {
  BootRig<2> rig({1, 2});
  ASSERT_TRUE(rig.run_until_settled());
  for (int k = 0; k < 10; ++k) rig.tick();
  // Drive 2 reboots: factory values, boot-up message.
  rig.drives[1].factory_reset();
  rig.pending.push_back(encode_heartbeat(2, NmtState::kBootUp));
  const std::size_t sent_before = rig.count_sent(canopen::cob_id_sdo_rx(2));
  rig.tick();
  EXPECT_FALSE(rig.bus.boot(1).done());
  EXPECT_EQ(rig.bus.boot(1).restarts(), 1u);
  EXPECT_TRUE(rig.bus.boot(0).done());  // the other drive is untouched
  ASSERT_TRUE(rig.run_until_settled());
  ASSERT_TRUE(rig.bus.boot(1).done()) << rig.fault_text(1);
  EXPECT_EQ(rig.drives[1].nmt_starts, 2u);
  EXPECT_EQ(rig.drives[1].rpdos_before_start, 0u);  // nothing until it was configured again
  EXPECT_EQ(rig.count_sent(canopen::cob_id_sdo_rx(2)) - sent_before, 3 + 2 * canopen::kDefaultBootWrites);
  EXPECT_EQ(rig.drives[1].sdo.get_u32(0x6060, 0), 10u);
  EXPECT_EQ(rig.drives[1].sdo.get_u32(0x6076, 0), 500u);
}

}  // namespace
}  // namespace fj::protocol::cia402
