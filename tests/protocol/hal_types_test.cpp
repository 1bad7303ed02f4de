// HAL value types: the fault enum's stable numbers and bands, sample ages, frame helpers.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <string>

#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"
#include "fj/hal/fault.hpp"
#include "fj/hal/sample.hpp"

namespace fj {
namespace {

constexpr Fault kAllFaults[] = {
    Fault::kNone,
    Fault::kTorqueSaturated,
    Fault::kTorqueSlewLimited,
    Fault::kFrameRejected,
    Fault::kFeedbackFrameLost,
    Fault::kBusErrorPassive,
    Fault::kFeedbackStale,
    Fault::kDeadlineOverrun,
    Fault::kDeflectionOutOfRange,
    Fault::kReferenceStarved,
    Fault::kReferenceFarFromArm,
    Fault::kDriveHeartbeatLost,
    Fault::kDriveReportsError,
    Fault::kNonFiniteState,
    Fault::kNonFiniteCommand,
    Fault::kBusOff,
    Fault::kDriveEnableTimeout,
    Fault::kDriveLeftClosedLoop,
    Fault::kInvalidConfig,
};

TEST(HalFault, NumbersAreStable) {
  // These numbers are in logs and summary files: changing one is a breaking change.
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kNone), 0);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kFeedbackStale), 200);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kDeadlineOverrun), 201);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kDeflectionOutOfRange), 202);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kReferenceStarved), 203);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kReferenceFarFromArm), 204);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kDriveHeartbeatLost), 300);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kDriveReportsError), 301);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kNonFiniteState), 302);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kNonFiniteCommand), 303);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kBusOff), 304);
  EXPECT_EQ(static_cast<std::uint16_t>(Fault::kInvalidConfig), 400);
}

TEST(HalFault, BandsRankSeverityAndOnlySafeStopAndAboveLatch) {
  EXPECT_EQ(severity(Fault::kNone), FaultSeverity::kNone);
  EXPECT_EQ(severity(Fault::kTorqueSaturated), FaultSeverity::kLimiting);
  EXPECT_EQ(severity(Fault::kFeedbackStale), FaultSeverity::kSafeStop);
  EXPECT_EQ(severity(Fault::kBusOff), FaultSeverity::kFault);
  EXPECT_EQ(severity(Fault::kInvalidConfig), FaultSeverity::kConfig);
  EXPECT_EQ(severity(static_cast<Fault>(999)), FaultSeverity::kFault);  // unknown: conservative
  for (const Fault f : kAllFaults) {
    EXPECT_EQ(is_latched(f), static_cast<std::uint16_t>(f) >= 200) << describe(f);
    EXPECT_EQ(static_cast<int>(severity(f)), static_cast<std::uint16_t>(f) / 100) << describe(f);
  }
}

TEST(HalFault, EveryFaultHasItsOwnDescription) {
  std::set<std::string> seen;
  for (const Fault f : kAllFaults) {
    const std::string d = describe(f);
    EXPECT_NE(d, "unknown fault") << static_cast<int>(f);
    EXPECT_TRUE(seen.insert(d).second) << "duplicate description " << d;
  }
  EXPECT_STREQ(describe(static_cast<Fault>(123)), "unknown fault");
}

TEST(HalSample, AgeIsTicksSinceProductionAndNeverProducedIsNeverFresh) {
  const Sample<float> never;
  EXPECT_EQ(never.age(1000), kNeverTick);
  EXPECT_FALSE(never.fresh(1000, 1'000'000));
  const auto s = Sample<float>::at(1.5f, 100);
  EXPECT_EQ(s.age(100), 0u);
  EXPECT_EQ(s.age(103), 3u);
  EXPECT_TRUE(s.fresh(103, 3));
  EXPECT_FALSE(s.fresh(104, 3));
  EXPECT_EQ(s.age(50), 0u);  // produced "in the future": saturates, no huge unsigned age
  EXPECT_EQ(ticks_since(5, 9), 0u);
}

TEST(HalCanFrame, WellFormedAndSameOnWire) {
  hal::CanFrame f;
  f.id = 0x7FF;
  EXPECT_TRUE(hal::is_well_formed(f));
  f.id = 0x800;
  EXPECT_FALSE(hal::is_well_formed(f));
  f.flags = hal::kCanFlagExtended;
  EXPECT_TRUE(hal::is_well_formed(f));
  f.id = 0x2000'0000;
  EXPECT_FALSE(hal::is_well_formed(f));
  f = {};
  f.dlc = 9;
  EXPECT_FALSE(hal::is_well_formed(f));
  f = {};
  f.flags = 0x20;  // no such flag
  EXPECT_FALSE(hal::is_well_formed(f));
  // CAN FD (this host build's frames hold 64 bytes): the codable lengths only, no RTR, BRS only
  // with FDF.
  static_assert(hal::kCanFrameCapacity == 64, "host builds carry CAN FD frames");
  f = {};
  f.flags = hal::kCanFlagFd | hal::kCanFlagBrs;
  for (const int n : {0, 1, 8, 12, 16, 20, 24, 32, 48, 64}) {
    f.dlc = static_cast<std::uint8_t>(n);
    EXPECT_TRUE(hal::is_well_formed(f)) << n;
  }
  for (const int n : {9, 13, 33, 63, 65}) {
    f.dlc = static_cast<std::uint8_t>(n);
    EXPECT_FALSE(hal::is_well_formed(f)) << n;
  }
  f.dlc = 12;
  f.flags = hal::kCanFlagFd | hal::kCanFlagRtr;
  EXPECT_FALSE(hal::is_well_formed(f));
  f.flags = hal::kCanFlagBrs;  // BRS on a classic frame
  f.dlc = 8;
  EXPECT_FALSE(hal::is_well_formed(f));
  f.flags = 0;
  f.dlc = 12;  // classic: at most 8
  EXPECT_FALSE(hal::is_well_formed(f));

  hal::CanFrame a, b;
  a.dlc = b.dlc = 2;
  a.data = {1, 2, 3};
  b.data = {1, 2, 4};  // differs only past dlc
  b.timestamp_ticks = 99;
  EXPECT_TRUE(hal::same_on_wire(a, b));
  EXPECT_FALSE(a == b);
  b.data[1] = 9;
  EXPECT_FALSE(hal::same_on_wire(a, b));
  // An FD frame compares its whole payload, and FD differs from classic.
  a = b = {};
  a.flags = b.flags = hal::kCanFlagFd;
  a.dlc = b.dlc = 64;
  b.data[63] = 1;
  EXPECT_FALSE(hal::same_on_wire(a, b));
  b.data[63] = 0;
  EXPECT_TRUE(hal::same_on_wire(a, b));
  a.dlc = b.dlc = 8;
  b.flags = 0;
  EXPECT_FALSE(hal::same_on_wire(a, b));
}

// The interfaces are implementable with nothing but the HAL headers (a compile-time check of
// their completeness), and a fake behaves as documented.
class FakeBus final : public hal::CanBus {
 public:
  hal::IoResult send(const hal::CanFrame& f) override {
    if (!hal::is_well_formed(f)) return hal::IoResult::kError;
    last = f;
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame&) override { return hal::IoResult::kBusy; }
  hal::BusState bus_state() const override { return hal::BusState::kErrorActive; }
  std::uint16_t tx_error_count() const override { return 0; }
  std::uint16_t rx_error_count() const override { return 0; }
  std::uint32_t rx_overrun_count() const override { return 0; }
  hal::IoResult request_bus_off_recovery() override { return hal::IoResult::kOk; }
  hal::CanFrame last{};
};

TEST(HalCanBus, AFakeBackendImplementsTheInterface) {
  FakeBus bus;
  hal::CanBus& b = bus;
  hal::CanFrame f;
  f.id = 0x123;
  f.dlc = 1;
  EXPECT_EQ(b.send(f), hal::IoResult::kOk);
  EXPECT_EQ(bus.last.id, 0x123u);
  f.id = 0x800;
  EXPECT_EQ(b.send(f), hal::IoResult::kError);
  hal::CanFrame out;
  EXPECT_EQ(b.receive(out), hal::IoResult::kBusy);
  EXPECT_STREQ(hal::describe(b.bus_state()), "error-active");
}

}  // namespace
}  // namespace fj
