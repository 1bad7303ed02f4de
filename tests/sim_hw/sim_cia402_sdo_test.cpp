// SimCia402Drive's object dictionary and SDO server (CiA 301): expedited and segmented
// transfers, the abort codes of each refusal, the PDO mapping procedure, factory defaults that
// a boot must configure, and the injected faults (wrong identity, a read-only object, silence).
#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "fj/hal/can_bus.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/sim/sim_cia402_drive.hpp"
#include "fj/sim/sim_cia402_od.hpp"

namespace fj::sim {
namespace {

namespace c4 = protocol::cia402;
using canopen::SdoAbort;

constexpr std::uint8_t kSdoNode = 3;

class SdoFakeBus final : public hal::CanBus {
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

// An SDO client written from CiA 301 for the test: one request, the drive's answers.
struct SdoBench {
  explicit SdoBench(const SimCia402DriveOptions& o = {}) : drive(bus, kSdoNode, o) {}

  std::vector<hal::CanFrame> exchange(const std::uint8_t (&d)[8], std::uint8_t dlc = 8) {
    hal::CanFrame f;
    f.id = 0x600u + kSdoNode;
    f.dlc = dlc;
    for (int b = 0; b < 8; ++b) f.data[b] = d[b];
    return deliver(f);
  }
  std::vector<hal::CanFrame> deliver(hal::CanFrame f) {
    t_us += 1000;
    f.timestamp_ticks = t_us;
    bus.rx.push_back(f);
    bus.sent.clear();
    drive.process_rx(t_us);
    return bus.sent;
  }
  // The single answer to a request, expected on 0x580 + node.
  hal::CanFrame answer(const std::uint8_t (&d)[8]) {
    const auto out = exchange(d);
    EXPECT_EQ(out.size(), 1u);
    if (out.empty()) return {};
    EXPECT_EQ(out[0].id, 0x580u + kSdoNode);
    EXPECT_EQ(out[0].dlc, 8);
    return out[0];
  }
  // Expedited download of `size` bytes; 0 when confirmed, else the abort code.
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    const std::uint8_t d[8] = {static_cast<std::uint8_t>(0x23 | ((4 - size) << 2)),
                               static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub,
                               static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                               static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
    const hal::CanFrame a = answer(d);
    if (a.data[0] == 0x60) return 0;
    EXPECT_EQ(a.data[0], 0x80);
    return abort_of(a);
  }
  // Expedited upload: the value, or the abort code in `abort`.
  std::uint32_t read(std::uint16_t index, std::uint8_t sub, std::uint32_t* abort = nullptr) {
    const std::uint8_t d[8] = {0x40, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub,
                               0, 0, 0, 0};
    const hal::CanFrame a = answer(d);
    if (abort != nullptr) *abort = a.data[0] == 0x80 ? abort_of(a) : 0;
    return a.data[0] == 0x80 ? 0 : abort_of(a);
  }
  static std::uint32_t abort_of(const hal::CanFrame& a) {
    return static_cast<std::uint32_t>(a.data[4]) | static_cast<std::uint32_t>(a.data[5]) << 8 |
           static_cast<std::uint32_t>(a.data[6]) << 16 | static_cast<std::uint32_t>(a.data[7]) << 24;
  }
  void nmt(c4::NmtCommand c) { deliver(c4::encode_nmt(c, kSdoNode)); }
  std::vector<hal::CanFrame> sync() { return deliver(*c4::encode_sync()); }

  SdoFakeBus bus;
  SimCia402Drive drive;
  std::uint64_t t_us = 0;
};

constexpr std::uint32_t sdo_code(SdoAbort a) { return static_cast<std::uint32_t>(a); }

TEST(SimCia402Sdo, ExpeditedUploadsReadIdentityAndLiveValues) {
  SdoBench b;
  EXPECT_EQ(b.read(0x1018, 1), canopen::kSimVendorId);
  EXPECT_EQ(b.read(0x1018, 2), canopen::kSimProductCode);
  EXPECT_EQ(b.read(0x1018, 3), canopen::kSimRevision);
  EXPECT_EQ(b.read(0x6041, 0), b.drive.statusword());
  EXPECT_EQ(b.read(0x6041, 0), 0x0250u);  // switch on disabled, voltage enabled, remote
  EXPECT_EQ(b.read(0x6061, 0), 10u);      // the stored configuration: mode 10
  EXPECT_EQ(b.read(0x1017, 0), 100u);     // heartbeat_period_us = 100 ms
  const std::uint8_t req[8] = {0x40, 0x60, 0x60, 0, 0, 0, 0, 0};
  EXPECT_EQ(b.answer(req).data[0], 0x4F);  // expedited, size indicated, 1 byte
}

TEST(SimCia402Sdo, EveryRefusedWriteHasItsAbortCode) {
  SdoBench b;
  EXPECT_EQ(b.write(0x6060, 0, 10, 1), 0u);
  EXPECT_EQ(b.write(0x6060, 0, 8, 1), sdo_code(SdoAbort::kInvalidValue));  // CSP: not implemented
  EXPECT_EQ(b.write(0x6060, 0, 11, 1), sdo_code(SdoAbort::kValueTooHigh));  // HighLimit 10
  EXPECT_EQ(b.write(0x6076, 0, 0, 4), sdo_code(SdoAbort::kValueTooLow));    // LowLimit 1
  EXPECT_EQ(b.write(0x6060, 0, 10, 2), sdo_code(SdoAbort::kLengthMismatch));
  EXPECT_EQ(b.write(0x6061, 0, 10, 1), sdo_code(SdoAbort::kReadOnly));
  EXPECT_EQ(b.write(0x1000, 0, 1, 4), sdo_code(SdoAbort::kReadOnly));  // ro
  EXPECT_EQ(b.write(0x1008, 0, 1, 4), sdo_code(SdoAbort::kReadOnly));  // const
  EXPECT_EQ(b.write(0x2000, 0, 1, 4), sdo_code(SdoAbort::kNoObject));
  EXPECT_EQ(b.write(0x1018, 9, 1, 4), sdo_code(SdoAbort::kNoSubindex));
  EXPECT_EQ(b.write(0x1400, 2, 241, 1), sdo_code(SdoAbort::kValueTooHigh));
  EXPECT_EQ(b.write(0x1800, 2, 0, 1), sdo_code(SdoAbort::kValueTooLow));
  EXPECT_EQ(b.write(0x1400, 1, 0x201, 4), sdo_code(SdoAbort::kInvalidValue));  // not 0x200 + 3
  std::uint32_t abort = 0;
  b.read(0x2000, 0, &abort);
  EXPECT_EQ(abort, sdo_code(SdoAbort::kNoObject));
  const std::uint8_t block[8] = {0xC0, 0x18, 0x10, 1, 0, 0, 0, 0};  // ccs 6: block download
  EXPECT_EQ(SdoBench::abort_of(b.answer(block)), sdo_code(SdoAbort::kInvalidCommand));
  const std::uint8_t stray_segment[8] = {0x00, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(SdoBench::abort_of(b.answer(stray_segment)), sdo_code(SdoAbort::kInvalidCommand));
  EXPECT_EQ(b.drive.object_dictionary().get(0x6060, 0), 10u);  // no refused write changed it
  EXPECT_EQ(b.drive.counters().sdo_writes, 1u);
  hal::CanFrame short_request;  // SDO frames are 8 bytes: counted, not answered
  short_request.id = 0x600u + kSdoNode;
  short_request.dlc = 4;
  EXPECT_TRUE(b.deliver(short_request).empty());
  EXPECT_EQ(b.drive.rx_counters().of(protocol::RejectReason::kWrongDlc), 1u);
}

TEST(SimCia402Sdo, SegmentedUploadAndDownloadWithTheToggleBit) {
  SdoBench b;
  const std::uint8_t init[8] = {0x40, 0x08, 0x10, 0, 0, 0, 0, 0};  // 0x1008 device name
  const hal::CanFrame a = b.answer(init);
  ASSERT_EQ(a.data[0], 0x41);  // segmented, size indicated
  const std::string expected = "flexjoint simulated CiA 402 drive";
  EXPECT_EQ(SdoBench::abort_of(a), expected.size());
  std::string got;
  bool toggle = false, last = false;
  while (!last) {
    const std::uint8_t seg[8] = {static_cast<std::uint8_t>(0x60 | (toggle ? 0x10 : 0)), 0, 0, 0, 0, 0, 0, 0};
    const hal::CanFrame s = b.answer(seg);
    ASSERT_EQ(s.data[0] & 0xE0, 0x00);
    ASSERT_EQ((s.data[0] & 0x10) != 0, toggle);
    const int n = 7 - ((s.data[0] >> 1) & 7);
    for (int k = 0; k < n; ++k) got.push_back(static_cast<char>(s.data[1 + k]));
    last = (s.data[0] & 1) != 0;
    toggle = !toggle;
  }
  EXPECT_EQ(got, expected);

  // 0x6076 (u32) downloaded in one segment of 4 bytes, size indicated.
  const std::uint8_t dl[8] = {0x21, 0x76, 0x60, 0, 4, 0, 0, 0};
  EXPECT_EQ(b.answer(dl).data[0], 0x60);
  const std::uint8_t seg_wrong_toggle[8] = {static_cast<std::uint8_t>(0x10 | (3 << 1) | 1), 0xF4, 0x01, 0, 0, 0, 0, 0};
  EXPECT_EQ(SdoBench::abort_of(b.answer(seg_wrong_toggle)), sdo_code(SdoAbort::kToggleNotAlternated));
  EXPECT_EQ(b.answer(dl).data[0], 0x60);
  const std::uint8_t seg[8] = {static_cast<std::uint8_t>((3 << 1) | 1), 0xF4, 0x01, 0, 0, 0, 0, 0};  // 500
  EXPECT_EQ(b.answer(seg).data[0], 0x20);
  EXPECT_EQ(b.read(0x6076, 0), 500u);
  // A segmented download left idle is aborted by the server after sdo_timeout_us.
  EXPECT_EQ(b.answer(dl).data[0], 0x60);
  b.bus.sent.clear();
  b.drive.process_rx(b.t_us + b.drive.options().sdo_timeout_us);
  ASSERT_EQ(b.bus.sent.size(), 1u);
  EXPECT_EQ(SdoBench::abort_of(b.bus.sent[0]), sdo_code(SdoAbort::kTimeout));
}

TEST(SimCia402Sdo, PdoMappingFollowsTheCia301ProcedureAndOnlyFlexjointsMappingIsAccepted) {
  SdoBench b;
  b.nmt(c4::NmtCommand::kStart);
  ASSERT_EQ(b.sync().size(), 2u);  // TPDO1, TPDO2 in the stored configuration
  EXPECT_EQ(b.write(0x1A00, 1, 0x60770010, 4), sdo_code(SdoAbort::kDeviceState));  // PDO valid
  EXPECT_EQ(b.write(0x1800, 1, 0x80000183, 4), 0u);                            // invalid
  EXPECT_EQ(b.write(0x1A00, 1, 0x60770010, 4), sdo_code(SdoAbort::kDeviceState));  // sub 0 != 0
  EXPECT_EQ(b.write(0x1A00, 0, 0, 1), 0u);
  EXPECT_EQ(b.write(0x1A00, 1, 0x60710010, 4), sdo_code(SdoAbort::kNotMappable));  // rww: RPDO only
  EXPECT_EQ(b.write(0x1A00, 1, 0x60410020, 4), sdo_code(SdoAbort::kNotMappable));  // 32 bits of a u16
  EXPECT_EQ(b.write(0x1A00, 1, 0x10000020, 4), sdo_code(SdoAbort::kNotMappable));  // not mappable
  EXPECT_EQ(b.write(0x1A00, 1, 0x60770010, 4), 0u);  // swapped: torque actual first
  EXPECT_EQ(b.write(0x1A00, 2, 0x60410010, 4), 0u);
  EXPECT_EQ(b.write(0x1A00, 0, 2, 1), sdo_code(SdoAbort::kIncompatible));
  EXPECT_EQ(b.write(0x1A00, 0, 5, 1), sdo_code(SdoAbort::kValueTooHigh));
  const auto disabled = b.sync();
  ASSERT_EQ(disabled.size(), 1u);  // TPDO2 only
  EXPECT_EQ(disabled[0].id, c4::cob_id_tpdo2(kSdoNode));
  EXPECT_EQ(b.write(0x1A00, 1, 0x60410010, 4), 0u);
  EXPECT_EQ(b.write(0x1A00, 2, 0x60770010, 4), 0u);
  EXPECT_EQ(b.write(0x1A00, 0, 2, 1), 0u);
  EXPECT_EQ(b.write(0x1800, 1, 0x00000183, 4), 0u);
  EXPECT_EQ(b.write(0x1800, 1, 0x00000184, 4), sdo_code(SdoAbort::kInvalidValue));  // valid: no change
  EXPECT_EQ(b.sync().size(), 2u);
  // Transmission type 2: TPDO1 at every second SYNC.
  EXPECT_EQ(b.write(0x1800, 2, 2, 1), 0u);
  EXPECT_EQ(b.sync().size(), 1u);
  EXPECT_EQ(b.sync().size(), 2u);
  // An RPDO1 while RPDO1 is invalid is dropped and counted.
  EXPECT_EQ(b.write(0x1400, 1, 0x80000203, 4), 0u);
  b.deliver(c4::encode_rpdo1(kSdoNode, {0x06, 0}));
  EXPECT_EQ(b.drive.counters().rpdos_disabled, 1u);
}

TEST(SimCia402Sdo, FactoryDefaultsNeedTheBootConfigurationAndComeBackAfterAReboot) {
  SimCia402DriveOptions o;
  o.factory_defaults = true;
  o.boot_time_us = 0;
  SdoBench b(o);
  EXPECT_EQ(b.read(0x6060, 0), 0u);
  EXPECT_EQ(b.read(0x1017, 0), 0u);
  EXPECT_EQ(b.read(0x6076, 0), 1000u);
  EXPECT_EQ(b.drive.heartbeat_period_us(), 0u);
  b.nmt(c4::NmtCommand::kStart);
  for (std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x0F}}) {
    b.deliver(c4::encode_rpdo1(kSdoNode, {cw, 100}));
    b.sync();
  }
  EXPECT_TRUE(b.drive.armed());
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), 0.0);  // no mode of operation: no torque
  EXPECT_EQ(b.write(0x6060, 0, 10, 1), 0u);
  EXPECT_EQ(b.write(0x6076, 0, 500, 4), 0u);
  EXPECT_EQ(b.write(0x1017, 0, 50, 2), 0u);
  EXPECT_EQ(b.drive.heartbeat_period_us(), 50'000u);
  b.deliver(c4::encode_rpdo1(kSdoNode, {0x0F, 100}));
  b.sync();
  EXPECT_EQ(b.drive.applied_motor_torque_Nm(), static_cast<double>(0.05f));  // 100 per mille of 0.5 N m
  b.nmt(c4::NmtCommand::kResetNode);
  b.drive.process_rx(b.t_us + 1);
  EXPECT_EQ(b.read(0x6060, 0), 0u);
  EXPECT_EQ(b.read(0x6076, 0), 1000u);
  EXPECT_EQ(b.drive.heartbeat_period_us(), 0u);
}

TEST(SimCia402Sdo, InjectedFaultsWrongIdentityReadOnlyObjectAndSilence) {
  SimCia402DriveOptions o;
  o.faults.wrong_identity = true;
  o.faults.read_only_index = 0x6060;
  SdoBench b(o);
  EXPECT_EQ(b.read(0x1018, 2), canopen::kSimProductCode + 1);
  EXPECT_EQ(b.write(0x6060, 0, 10, 1), sdo_code(SdoAbort::kReadOnly));
  EXPECT_EQ(b.write(0x6076, 0, 500, 4), 0u);
  b.nmt(c4::NmtCommand::kStop);  // no SDO in stopped
  const std::uint8_t req[8] = {0x40, 0x18, 0x10, 1, 0, 0, 0, 0};
  EXPECT_TRUE(b.exchange(req).empty());
  SimCia402DriveOptions s;
  s.faults.sdo_silent = true;
  SdoBench silent(s);
  EXPECT_TRUE(silent.exchange(req).empty());
  EXPECT_EQ(silent.drive.counters().sdo_ignored, 1u);
  EXPECT_EQ(b.drive.counters().sdo_ignored, 1u);
}

}  // namespace
}  // namespace fj::sim
