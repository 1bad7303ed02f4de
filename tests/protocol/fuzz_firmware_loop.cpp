// libFuzzer target for the firmware loop's whole receive path (built by run_fuzz_loop.sh with
// clang, libFuzzer, ASan and UBSan): a FirmwareLoop composed as on a rig — the paper's arm under
// a real law, two drives (ODrive CANSimple or CiA 402), two link encoders whose state may come as
// CAN FD, optionally a streamed reference (StreamedReference + WaypointAssembler, taken by the
// loop), the joints spread over 2-4 buses behind one hal::MultiCanBus (hal::route_drives) — is fed
// a sequence of operations decoded from the input: frames with any id, flags, DLC and payload;
// ticks whose clock advances, stalls, goes back or jumps; operator requests; bus states. A small
// simulated rig (drives that follow the loop's commands, link encoders) can publish healthy
// frames so that inputs reach Run and stay there.
//
// The loop is configured as fj-sim's firmware path configures it for paper-case1 (node ids,
// 2^20-count link encoders with the zero at half a turn, 100:1 gears, CiA 402 rated torque
// 500 mN m and 2^17 counts per turn, max_deflection_rad 1.1 / 1.3, 10 ms streamed waypoints),
// so that the seed corpus converted from the HIL's candump logs (candump_to_corpus.py) replays
// a real run. The torque limits differ per joint (50 and 30 N m) so that a limit applied to the
// wrong joint shows.
//
// Input: two header bytes, then ops (at most kMaxOps = 4096 ops and kMaxTicks = 32 ticks per
// input: a tick costs about 5 us here under the sanitizers, and the clock ops reach every time
// limit in a few ticks).
//   header[0]: bit 0 drive protocol (0 CANSimple, 1 CiA 402); bits 1-2 law and scalar
//              (0 nonadaptive double, 1 passivity_based double, 2 nonadaptive float,
//              3 passivity_based float); bit 3 streamed reference; bits 4-5 buses (2, 3, 4, 4);
//              bit 6 auto_enable off; bit 7 a 0.5 s start blend (compiled-in reference only).
//   header[1]: bits 0-1 bus of joint 0, bits 2-3 bus of joint 1 (modulo the bus count);
//              bit 4 link velocity estimated; bit 5 motor velocity estimated; bit 6
//              max_start_offset_rad off (infinity); bit 7 max_deflection_rad derived (0).
//   op byte b, arg = b & 15:
//   0x0_ tick(last + 1), arg + 1 times          0x1_ tick(last + (arg << 8 | u8)) (0: same)
//   0x2_ tick(last - 1 - (arg << 8 | u8))       0x3_ tick(last + (u32 << 2 arg)); 0x3F: tick(u64)
//   0x4_ request: arg % 4 = enable, resume, recovery, all three
//   0x5_ bus arg & 3: state (arg >> 2) active, error-passive, bus-off, or u8 flags (bit 0 bus-off
//        whose recovery request fails, bit 1 send busy, bit 2 receive error, bit 3 error-passive)
//   0x6_ frame on bus arg & 3: flags u8 (any bits), id u16 (arg bit 2: u32; not masked), dlc u8
//        (any value), then length() payload bytes
//   0x7_ standard frame on bus arg & 3: arg bit 2 FD, bit 3 BRS; id u16 & 0x7FF, dlc u8, payload
//   0x8_ the rig publishes one period of frames (arg bit 0 link frames as FD, bit 1 with BRS,
//        bit 2 no drive status, bit 3 no link frames)
//   0x9_ rig setting of joint arg & 1, what = arg >> 1: 0 link angle += i16 mrad, 1 motor angle
//        += i16 mrad, 2 link velocity raw i16, 3 motor velocity f32, 4 drive error u8 (0: none),
//        5 link sequence += u8, 6 link counts u32 (raw, replaces the angle), 7 motor rev f32 (raw)
//   0xA_ waypoint of both joints (arg bit 3: joint 0 only) at index next + (arg & 7) - 1, at the
//        rig's link angles + i8 * 10 mrad
//   0xB_ waypoint frame of joint arg (any, up to 15): index u32, position f32 (raw bits)
//   0xC_ a protocol frame with fuzzed fields, joint/bus from u8 (bit 0 joint, bits 1-2 bus):
//        arg 0 ODrive heartbeat (error u32, state u8, flags u8 x3), 1 encoder estimates (f32 x2),
//        2 link encoder state (i32, i16, u8, u8; arg 3: the same as FD), 4 CiA TPDO1 (u16, i16),
//        5 TPDO2 (i32, i32), 6 heartbeat (u8), 7 EMCY (u16, u8), 8 NMT (u8, u8), 9 SYNC (u8),
//        10 Set_Input_Torque of another host (f32), 11 RPDO1 of another master (u16, i16),
//        12 Set_Axis_State (u32), 13 Estop, 14 Clear_Errors, 15 waypoint of joint 0 (u32, f32)
//   0xD_ rig period and tick(last + 1), arg + 1 times
//   0xE_ mode: 0/1 rig follows the loop's commands off/on, 2/3 rig streams waypoints off/on,
//        4/5 rig link frames classic/FD, 6 rig drives reboot (ODrive idle, CiA pre-operational)
//   0xF_ rig period and tick(last + 1), 4 (arg + 1) times
//
// Invariants, checked after every tick (a violation prints what and where to stderr and traps):
//   T1 every torque the loop sends (ODrive Set_Input_Torque, CiA 402 RPDO1 target torque in per
//      mille of the rated torque) is finite and within that joint's limit at the motor
//      (torque_limit_Nm / |gear_ratio|), and is last_torque_Nm() through the drive conversion (a
//      CiA 402 RPDO1 of a tick that sends no torque carries 0); last_torque_Nm() is finite and
//      within the limit.
//   T2 outside Run the loop commands no torque: every torque frame carries 0, and a CANSimple
//      drive modelled from the frames the loop sent (SimDrive's semantics: closed loop from idle
//      starts at 0, Estop and idle disarm) applies 0 N m after the tick (docs: "Enable and SafeStop
//      send zero torque; entering Fault disables every drive"); a tick that enters Fault sends
//      every drive a disable, then or on the next tick (a fault found after the supervisor's
//      step: zero torque that tick, "Estop follows on the next tick"): CANSimple Estop, a CiA 402
//      controlword that does not enable (disable voltage 0x00, quick stop 0x02, fault reset 0x80).
//   T3 the supervisor moves only along its graph (supervisor.hpp's drawing and the code). The
//      single transitions, from the drawing and from Supervisor::update / raise:
//        Boot -> WaitForDrives                  (options valid)
//        WaitForDrives -> Enable                (auto_enable or request_enable())
//        WaitForDrives -> Fault                 (a stalled clock: "a fault in every state")
//        Enable -> Run                          (every drive enabled)
//        Enable -> Fault                        (3xx: bus-off, drive error, heartbeat lost,
//                                               enable timeout, stalled clock)
//        Run -> SafeStop, Run -> Fault          (2xx, 3xx)
//        SafeStop -> Run                        (request_resume())
//        SafeStop -> Fault                      (a 3xx escalates)
//        Fault -> WaitForDrives                 (request_recovery() on a tick whose clock advanced)
//      One tick may chain at most three of them (a raise before the state's step, the step, a
//      raise by the loop after it: e.g. Enable -> Run -> SafeStop when the reference is far from
//      the arm); the change of Supervisor::transitions() over the tick must be the length of
//      such a chain from the state before to the state after. Edges that need a request are
//      taken only with that request made and not yet used (WaitForDrives -> Enable also with
//      auto_enable).
//   T4 the latched fault is a known Fault value of the state's band: none in WaitForDrives,
//      Enable and Run, 2xx in SafeStop, 3xx in Fault, none or 400 in Boot.
//   T5 frames sent: well formed, of the drives' protocol and to a configured node (CANSimple:
//      Clear_Errors, Estop, Set_Axis_State, Set_Input_Torque; CiA 402: NMT start, RPDO1, SYNC),
//      each drive's frames on its joint's bus only, at most Drives::kMaxFramesPerTick per bus;
//      a CANSimple closed-loop request only on a tick that ends in Enable; no CiA 402 controlword
//      toward enabled on a tick that begins and ends in Boot, WaitForDrives or Fault.
//   T6 the counters add up: frames received = accepted + rejected, the reject counters agree.
//   No sanitizer report (ASan, UBSan with -fno-sanitize-recover=all).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

#include "fj/control/nonadaptive_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/hal/multi_can_bus.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/streamed_reference.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace {

using fj::LoopState;
using fj::Tick;
using fj::hal::BusState;
using fj::hal::CanFrame;
using fj::hal::IoResult;
namespace od = fj::protocol::odrive;
namespace co = fj::protocol::cia402;
namespace link = fj::protocol::link;
namespace wp = fj::protocol::waypoint;

constexpr int kMaxOps = 4096;
constexpr int kMaxTicks = 32;
constexpr std::size_t kBuses = 4;

// Where the input is, for the message of a violation.
struct Where {
  int op = 0;
  int ticks = 0;
  Tick now = 0;
  int prev_state = 0;
  int state = 0;
  int fault = 0;
  const char* instance = "";
} g_where;

// FJ_FUZZ_TRACE=1: one line per tick on stderr (state, fault, torque), to see where an input goes.
const bool g_trace = std::getenv("FJ_FUZZ_TRACE") != nullptr;

[[noreturn]] void fail(const char* what, double a = 0, double b = 0) {
  std::fprintf(stderr,
               "invariant violated: %s [%g, %g] (%s; op %d, tick %d, now %llu, state %d -> %d, "
               "latched fault %d)\n",
               what, a, b, g_where.instance, g_where.op, g_where.ticks,
               static_cast<unsigned long long>(g_where.now), g_where.prev_state, g_where.state,
               g_where.fault);
  __builtin_trap();
}

#define FJ_REQUIRE(cond, ...)                               \
  do {                                                      \
    if (!(cond)) fail(#cond __VA_OPT__(, ) __VA_ARGS__); \
  } while (0)

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool empty() const { return n == 0; }
  std::uint8_t u8() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::uint64_t u64() {
    const std::uint64_t lo = u32();
    return lo | (static_cast<std::uint64_t>(u32()) << 32);
  }
  float f32() {
    const std::uint32_t v = u32();
    float f;
    std::memcpy(&f, &v, sizeof f);
    return f;
  }
};

// ---- the buses ---------------------------------------------------------------------------------

// A scripted controller: a receive ring, a record of every send attempt this tick (with what
// send() answered), a settable state. Sends are refused as SocketCAN and SimCanBus refuse them:
// bus-off and malformed frames are kError.
class FuzzBus final : public fj::hal::CanBus {
 public:
  static constexpr std::size_t kRxDepth = 128;
  static constexpr std::size_t kTxRecord = 64;

  IoResult send(const CanFrame& f) override {
    IoResult r = IoResult::kOk;
    if (state_ == BusState::kBusOff || !fj::hal::is_well_formed(f)) r = IoResult::kError;
    else if (tx_busy_) r = IoResult::kBusy;
    if (sent_n_ < kTxRecord) {
      sent_[sent_n_] = f;
      result_[sent_n_] = r;
      ++sent_n_;
    } else {
      tx_overflow_ = true;
    }
    return r;
  }
  IoResult receive(CanFrame& f) override {
    if (rx_error_) return IoResult::kError;
    if (rx_count_ == 0) return IoResult::kBusy;
    f = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % kRxDepth;
    --rx_count_;
    return IoResult::kOk;
  }
  BusState bus_state() const override { return state_; }
  std::uint16_t tx_error_count() const override { return state_ == BusState::kBusOff ? 256 : 0; }
  std::uint16_t rx_error_count() const override { return state_ == BusState::kErrorPassive ? 128 : 0; }
  std::uint32_t rx_overrun_count() const override { return overruns_; }
  IoResult request_bus_off_recovery() override {
    if (state_ != BusState::kBusOff) return IoResult::kOk;
    if (recovery_fails_) return IoResult::kError;
    state_ = BusState::kErrorActive;
    return IoResult::kOk;
  }

  void reset() {
    rx_head_ = rx_count_ = sent_n_ = 0;
    overruns_ = 0;
    state_ = BusState::kErrorActive;
    recovery_fails_ = tx_busy_ = rx_error_ = tx_overflow_ = false;
  }
  void push(const CanFrame& f) {
    if (rx_count_ == kRxDepth) {
      ++overruns_;
      return;
    }
    rx_[(rx_head_ + rx_count_) % kRxDepth] = f;
    ++rx_count_;
  }
  void set_state(BusState s, bool recovery_fails = false) {
    state_ = s;
    recovery_fails_ = recovery_fails;
  }
  void set_tx_busy(bool b) { tx_busy_ = b; }
  void set_rx_error(bool b) { rx_error_ = b; }
  void clear_sent() { sent_n_ = 0; }
  std::size_t sent_count() const { return sent_n_; }
  const CanFrame& sent(std::size_t i) const { return sent_[i]; }
  IoResult sent_result(std::size_t i) const { return result_[i]; }
  bool tx_overflow() const { return tx_overflow_; }

 private:
  std::array<CanFrame, kRxDepth> rx_{};
  std::array<CanFrame, kTxRecord> sent_{};
  std::array<IoResult, kTxRecord> result_{};
  std::size_t rx_head_ = 0, rx_count_ = 0, sent_n_ = 0;
  std::uint32_t overruns_ = 0;
  BusState state_ = BusState::kErrorActive;
  bool recovery_fails_ = false, tx_busy_ = false, rx_error_ = false, tx_overflow_ = false;
};

FuzzBus g_bus[kBuses];

using Buses = fj::hal::MultiCanBus<kBuses>;

// ---- the configuration (fj-sim's firmware path for paper-case1, firmware_path_config.hpp) -------

constexpr double kGear[2] = {100.0, 100.0};
constexpr double kTorqueLimit_Nm[2] = {50.0, 30.0};
constexpr std::uint32_t kLinkCountsPerRev = 1u << 20;
constexpr std::uint32_t kCiaRated_mNm = 500;
constexpr std::uint32_t kCiaCountsPerRev = 1u << 17;
constexpr double kPi = 3.14159265358979323846;

struct Header {
  bool cia402 = false;
  int law = 0;  // 0 nonadaptive double, 1 passivity_based double, 2/3 the same in float
  bool streamed = false;
  std::size_t bus_count = 2;
  bool auto_enable = true;
  bool blend = false;
  std::array<std::uint8_t, 2> bus_of_joint{};
  bool link_estimated = false, motor_estimated = false, start_offset_off = false, deflection_derived = false;

  static Header parse(std::uint8_t a, std::uint8_t b) {
    Header h;
    h.cia402 = (a & 1) != 0;
    h.law = (a >> 1) & 3;
    h.streamed = (a & 8) != 0;
    static constexpr std::size_t kCount[4] = {2, 3, 4, 4};
    h.bus_count = kCount[(a >> 4) & 3];
    h.auto_enable = (a & 0x40) == 0;
    h.blend = (a & 0x80) != 0 && !h.streamed;
    h.bus_of_joint = {static_cast<std::uint8_t>((b & 3) % h.bus_count),
                      static_cast<std::uint8_t>(((b >> 2) & 3) % h.bus_count)};
    h.link_estimated = (b & 0x10) != 0;
    h.motor_estimated = (b & 0x20) != 0;
    h.start_offset_off = (b & 0x40) != 0;
    h.deflection_derived = (b & 0x80) != 0;
    return h;
  }
};

template <class T>
fj::LoopOptions<T, 2> loop_options(const Header& h, const std::array<std::uint8_t, 2>& nodes) {
  fj::LoopOptions<T, 2> o;
  o.period_s = T(0.001);
  o.bus.drive_node_ids = nodes;
  for (std::size_t j = 0; j < 2; ++j) {
    auto& e = o.bus.link_encoders[j];
    e.node_id = static_cast<std::uint8_t>(link::kFirstNodeId + j);
    e.counts_per_rev = kLinkCountsPerRev;
    e.min_position_counts = 0;
    e.max_position_counts = static_cast<std::int32_t>(kLinkCountsPerRev - 1);
    e.zero_offset_counts = static_cast<std::int32_t>(kLinkCountsPerRev / 2);
    o.drives[j].gear_ratio = T(kGear[j]);
    const int i = static_cast<int>(j);
    o.torque_limit_Nm(i) = T(kTorqueLimit_Nm[j]);
    o.max_deflection_rad(i) = h.deflection_derived ? T(0) : T(j == 0 ? 1.1 : 1.3);
    o.max_start_offset_rad(i) = h.start_offset_off ? std::numeric_limits<T>::infinity() : T(0.5);
  }
  o.auto_enable = h.auto_enable;
  o.start_blend_s = h.blend ? T(0.5) : T(0);
  o.link_velocity = h.link_estimated ? fj::VelocitySource::kEstimated : fj::VelocitySource::kReported;
  o.motor_velocity = h.motor_estimated ? fj::VelocitySource::kEstimated : fj::VelocitySource::kReported;
  return o;
}

// The rig's joint-side angles at rest: the paper's start, 0.1 rad off the trajectory's q(0) =
// (1.0, 1.2) (paper-case1's initial_state), the motors deflected as gravity needs (roughly).
struct RigJoint {
  double ql = 1.1, qm = 1.16;
  std::int16_t link_vel_raw = 0;
  float motor_vel_rev_s = 0.0f;
  std::uint8_t seq = 0;
  std::uint8_t error = 0;
  bool counts_override = false;
  std::int32_t counts = 0;
  bool rev_override = false;
  float rev = 0.0f;
  // ODrive axis / CiA 402 drive as the rig plays it.
  od::AxisState axis = od::AxisState::kIdle;
  co::State cia = co::State::kSwitchOnDisabled;
  co::NmtState nmt = co::NmtState::kPreOperational;
  std::uint16_t prev_cw = 0;
};

struct Rig {
  std::array<RigJoint, 2> j{};
  bool follow = true;
  bool stream = false;
  bool fd = false;
  std::uint32_t next_index = 1000;  // the host's own numbering
  int stream_phase = 0;
};

std::int32_t link_counts(const RigJoint& r) {
  if (r.counts_override) return r.counts;
  const double c = std::floor(r.ql / (2 * kPi) * kLinkCountsPerRev + 0.5) + kLinkCountsPerRev / 2;
  const double m = std::fmod(std::fmod(c, kLinkCountsPerRev) + kLinkCountsPerRev, kLinkCountsPerRev);
  return static_cast<std::int32_t>(m);
}

// ---- the drive protocols -----------------------------------------------------------------------

struct Odrive {
  using Drives = od::OdriveDriveBus<2>;
  static constexpr std::array<std::uint8_t, 2> kNodes{0x00, 0x01};
  static Drives make() { return Drives(kNodes); }
  static const char* name() { return "CANSimple"; }

  template <class Emit>
  static void publish(Rig& rig, std::size_t j, bool status, Emit&& emit) {
    RigJoint& r = rig.j[j];
    if (status) {
      od::Heartbeat hb;
      hb.axis_error = r.error;
      hb.axis_state = r.axis;
      emit(od::encode_heartbeat(kNodes[j], hb));
    }
    const float rev = r.rev_override ? r.rev : static_cast<float>(r.qm * kGear[j] / (2 * kPi));
    if (const auto f = od::encode_encoder_estimates(kNodes[j], {rev, r.motor_vel_rev_s})) emit(*f);
  }
  // The rig's drives follow what they receive (SimDrive, simplified).
  static void react(Rig& rig, const CanFrame& f) {
    if (f.is_extended() || f.id > fj::hal::kMaxStandardId) return;
    const std::size_t j = fj::hal::joint_of_node(kNodes, od::node_of(f.id));
    if (j >= 2) return;
    RigJoint& r = rig.j[j];
    switch (static_cast<od::Cmd>(od::cmd_of(f.id))) {
      case od::Cmd::kSetAxisState:
        if (r.error == 0) r.axis = od::AxisState::kClosedLoopControl;
        break;
      case od::Cmd::kEstop: r.axis = od::AxisState::kIdle; break;
      case od::Cmd::kClearErrors: r.error = 0; break;
      default: break;
    }
  }
  static void reboot(RigJoint& r) { r.axis = od::AxisState::kIdle; }
};

struct Cia402 {
  using Drives = co::Cia402DriveBus<2>;
  static constexpr std::array<std::uint8_t, 2> kNodes{0x01, 0x02};
  static Drives make() {
    co::DriveScaling s;
    s.torque.rated_torque_mNm = kCiaRated_mNm;
    s.encoder.counts_per_rev = kCiaCountsPerRev;
    return Drives(kNodes, {s, s});
  }
  static const char* name() { return "CiA 402"; }

  template <class Emit>
  static void publish(Rig& rig, std::size_t j, bool status, Emit&& emit) {
    RigJoint& r = rig.j[j];
    if (status) {
      emit(co::encode_heartbeat(kNodes[j], r.nmt));
      if (r.error != 0) emit(co::encode_emcy(kNodes[j], co::Emcy{static_cast<std::uint16_t>(0x2300 + r.error), 1, {}}));
    }
    if (r.nmt != co::NmtState::kOperational) return;
    if (status) emit(co::encode_tpdo1(kNodes[j], {co::statusword_of(r.cia), 0}));
    const double rev = r.rev_override ? static_cast<double>(r.rev) : r.qm * kGear[j] / (2 * kPi);
    const double counts = std::floor(rev * kCiaCountsPerRev + 0.5);
    const auto c = static_cast<std::int32_t>(!std::isfinite(counts) ? 0.0 : counts > 2e9 ? 2e9 : counts < -2e9 ? -2e9 : counts);
    const double v = static_cast<double>(r.motor_vel_rev_s) * kCiaCountsPerRev;
    const auto vc = static_cast<std::int32_t>(std::isfinite(v) && std::fabs(v) < 2e9 ? v : 0.0);
    emit(co::encode_tpdo2(kNodes[j], {c, vc}));
  }
  // The rig's drives walk the state machine one step per controlword (SimCia402Drive, simplified).
  static void react(Rig& rig, const CanFrame& f) {
    if (f.is_extended() || f.id > fj::hal::kMaxStandardId) return;
    if (f.id == co::kCobIdNmt) {
      const auto n = co::decode_nmt(f);
      if (n.get() == nullptr || n.get()->command != co::NmtCommand::kStart) return;
      for (std::size_t j = 0; j < 2; ++j)
        if (n.get()->node == 0 || n.get()->node == kNodes[j]) rig.j[j].nmt = co::NmtState::kOperational;
      return;
    }
    for (std::size_t j = 0; j < 2; ++j) {
      if (f.id != co::cob_id_rpdo1(kNodes[j])) continue;
      const auto p = co::decode_rpdo1(f);
      if (p.get() == nullptr) return;
      RigJoint& r = rig.j[j];
      const std::uint16_t cw = p.get()->controlword;
      const co::Command c = co::command_of(cw, r.prev_cw);
      r.prev_cw = cw;
      if (r.nmt != co::NmtState::kOperational) return;
      using S = co::State;
      switch (c) {
        case co::Command::kFaultReset:
          if (r.cia == S::kFault) {
            r.cia = S::kSwitchOnDisabled;
            r.error = 0;
          }
          break;
        case co::Command::kShutdown:
          if (r.cia == S::kSwitchOnDisabled || r.cia == S::kSwitchedOn || r.cia == S::kOperationEnabled)
            r.cia = S::kReadyToSwitchOn;
          break;
        case co::Command::kSwitchOn:
          if (r.cia == S::kReadyToSwitchOn || r.cia == S::kOperationEnabled) r.cia = S::kSwitchedOn;
          break;
        case co::Command::kEnableOperation:
          if (r.cia == S::kSwitchedOn) r.cia = S::kOperationEnabled;
          break;
        case co::Command::kDisableVoltage:
        case co::Command::kQuickStop:
          if (r.cia != S::kFault) r.cia = S::kSwitchOnDisabled;
          break;
        default: break;
      }
      if (r.error != 0 && r.cia != S::kSwitchOnDisabled) r.cia = S::kFault;
    }
  }
  static void reboot(RigJoint& r) {
    r.nmt = co::NmtState::kPreOperational;
    r.cia = co::State::kSwitchOnDisabled;
  }
};

// ---- the supervisor's graph (T3) ----------------------------------------------------------------

constexpr int kStates = 6;
constexpr int st(LoopState s) { return static_cast<int>(s); }

constexpr bool edge(int a, int b) {
  using S = LoopState;
  const auto is = [&](S x, S y) { return a == st(x) && b == st(y); };
  return is(S::kBoot, S::kWaitForDrives) || is(S::kWaitForDrives, S::kEnable) ||
         is(S::kWaitForDrives, S::kFault) || is(S::kEnable, S::kRun) || is(S::kEnable, S::kFault) ||
         is(S::kRun, S::kSafeStop) || is(S::kRun, S::kFault) || is(S::kSafeStop, S::kRun) ||
         is(S::kSafeStop, S::kFault) || is(S::kFault, S::kWaitForDrives);
}

struct Requests {
  bool enable = false, resume = false, recovery = false;
};

// A chain of k single transitions from `from` to `to` whose request-bound edges have their
// request (and Fault -> WaitForDrives a clock that advanced); on success the requests it used are
// consumed and `enters_fault` says whether the chain enters Fault. k <= 3 (see T3).
bool chain(int from, int to, int k, Requests& req, bool auto_enable, bool clock_advanced,
           bool& enters_fault) {
  if (k == 0) return from == to;
  for (int mid = 0; mid < kStates; ++mid) {
    if (!edge(from, mid)) continue;
    Requests r = req;
    if (from == st(LoopState::kWaitForDrives) && mid == st(LoopState::kEnable)) {
      if (!auto_enable && !r.enable) continue;
      r.enable = false;
    }
    if (from == st(LoopState::kSafeStop) && mid == st(LoopState::kRun)) {
      if (!r.resume) continue;
      r.resume = false;
    }
    if (from == st(LoopState::kFault) && mid == st(LoopState::kWaitForDrives)) {
      if (!r.recovery || !clock_advanced) continue;
      r.recovery = false;
    }
    bool later = false;
    if (chain(mid, to, k - 1, r, auto_enable, clock_advanced, later)) {
      req = r;
      enters_fault = later || mid == st(LoopState::kFault);
      return true;
    }
  }
  return false;
}

// ---- one composed loop -------------------------------------------------------------------------

// The CANSimple drive as the loop's frames leave it (T2): SimDrive's torque hold.
struct HeldTorque {
  bool armed = false;
  float motor_Nm = 0.0f;
};

template <class Proto, class Ctrl>
class Instance {
 public:
  using T = typename Ctrl::T;
  using Drives = typename Proto::Drives;
  using Loop = fj::FirmwareLoop<Ctrl, Drives>;
  using Arm = fj::TwoLinkPlanarArm<T>;

  Instance(const Header& h, Buses& buses)
      : h_(h), opt_(loop_options<T>(h, Proto::kNodes)), ref_(fj::StreamOptions<T>{}), assembler_(ref_),
        ctrl_(make_controller(h.streamed ? streamed_trajectory(ref_) : fj::paper_trajectory<T>())),
        drives_(Proto::make()), buses_(buses), loop_(opt_, ctrl_, drives_, buses_) {
    if (h.streamed) loop_.take_waypoints(assembler_);
    if (!loop_.config_status().ok()) {
      std::fprintf(stderr, "configuration refused: %s\n", loop_.config_status().field);
      fail("the fuzzed configuration validates");
    }
    for (std::size_t j = 0; j < 2; ++j) {
      motor_limit_Nm_[j] = kTorqueLimit_Nm[j] / std::fabs(kGear[j]);
      permille_limit_[j] =
          static_cast<int>(std::floor(motor_limit_Nm_[j] * 1e6 / kCiaRated_mNm * (1 + 1e-6) + 0.5));
    }
  }

  void run(Reader& in) {
    int ticks = 0;
    for (int op = 0; op < kMaxOps && ticks < kMaxTicks && !in.empty(); ++op) {
      g_where.op = op;
      const std::uint8_t b = in.u8();
      const int arg = b & 15;
      switch (b >> 4) {
        case 0x0:
          for (int i = 0; i <= arg && ticks < kMaxTicks; ++i, ++ticks) tick(last_ + 1);
          break;
        case 0x1: tick(last_ + ((static_cast<Tick>(arg) << 8) | in.u8())), ++ticks; break;
        case 0x2: tick(last_ - 1 - ((static_cast<Tick>(arg) << 8) | in.u8())), ++ticks; break;
        case 0x3:
          if (arg == 15) tick(in.u64());
          else tick(last_ + (static_cast<Tick>(in.u32()) << (2 * arg)));
          ++ticks;
          break;
        case 0x4:
          if (arg % 4 == 0 || arg % 4 == 3) request_enable();
          if (arg % 4 == 1 || arg % 4 == 3) request_resume();
          if (arg % 4 == 2 || arg % 4 == 3) request_recovery();
          break;
        case 0x5: set_bus(static_cast<std::size_t>(arg & 3), arg >> 2, in); break;
        case 0x6: {
          CanFrame f;
          f.flags = in.u8();
          f.id = (arg & 4) ? in.u32() : in.u16();
          read_payload(f, in);
          push(static_cast<std::size_t>(arg & 3), f);
          break;
        }
        case 0x7: {
          CanFrame f;
          if (arg & 4) f.flags |= fj::hal::kCanFlagFd;
          if (arg & 8) f.flags |= fj::hal::kCanFlagBrs;
          f.id = in.u16() & fj::hal::kMaxStandardId;
          read_payload(f, in);
          push(static_cast<std::size_t>(arg & 3), f);
          break;
        }
        case 0x8: publish((arg & 1) != 0, (arg & 2) != 0, (arg & 4) == 0, (arg & 8) == 0); break;
        case 0x9: rig_set(static_cast<std::size_t>(arg & 1), arg >> 1, in); break;
        case 0xA: {
          const std::uint32_t index = rig_.next_index + static_cast<std::uint32_t>(arg & 7) - 1;
          rig_.next_index = index + 1;
          const double off = static_cast<std::int8_t>(in.u8()) * 0.01;
          send_waypoint(0, index, static_cast<float>(rig_.j[0].ql + off));
          if ((arg & 8) == 0) send_waypoint(1, index, static_cast<float>(rig_.j[1].ql + off));
          break;
        }
        case 0xB: {
          const std::uint32_t index = in.u32();
          const float pos = in.f32();
          push(planner_bus(), wp::encode(opt_.bus.waypoint_node_id,
                                         {static_cast<std::uint8_t>(arg), index, pos}));
          break;
        }
        case 0xC: template_frame(arg, in); break;
        case 0xD:
          for (int i = 0; i <= arg && ticks < kMaxTicks; ++i, ++ticks) rig_tick();
          break;
        case 0xE: mode(arg); break;
        case 0xF:
          for (int i = 0; i < 4 * (arg + 1) && ticks < kMaxTicks; ++i, ++ticks) rig_tick();
          break;
      }
    }
  }

 private:
  static Ctrl make_controller(const fj::DesiredTrajectory<T, 2>& traj) {
    const Arm arm = Arm::from_physical(fj::TwoLinkPhysicalParams<T>());
    if constexpr (std::is_same_v<Ctrl, fj::NonadaptiveController<Arm>>)
      return Ctrl(arm, traj, fj::TrackingGains<T, 2>(), T(1e-3));
    else
      return Ctrl(arm, traj, fj::PassivityBasedGains<T, 2>(), T(1e-3));
  }
  static fj::DesiredTrajectory<T, 2> streamed_trajectory(fj::StreamedReference<T, 2>& ref) {
    fj::DesiredTrajectory<T, 2> d;
    d.kind = fj::TrajectoryKind::kStreamed;
    d.stream = &ref;
    return d;
  }

  std::size_t bus_of(std::size_t joint) const { return h_.bus_of_joint[joint]; }
  std::size_t planner_bus() const { return h_.bus_count - 1; }
  void push(std::size_t bus, const CanFrame& f) { g_bus[bus % h_.bus_count].push(f); }

  static void read_payload(CanFrame& f, Reader& in) {
    f.dlc = in.u8();
    for (std::size_t i = 0; i < f.length(); ++i) f.data[i] = in.u8();
  }

  void request_enable() {
    loop_.request_enable();
    req_.enable = true;
  }
  void request_resume() {
    loop_.request_resume();
    req_.resume = true;
  }
  void request_recovery() {
    loop_.request_recovery();
    req_.recovery = true;
  }

  void set_bus(std::size_t bus, int what, Reader& in) {
    FuzzBus& b = g_bus[bus % h_.bus_count];
    switch (what) {
      case 0: b.set_state(BusState::kErrorActive); break;
      case 1: b.set_state(BusState::kErrorPassive); break;
      case 2: b.set_state(BusState::kBusOff); break;
      default: {
        const std::uint8_t f = in.u8();
        if (f & 1) b.set_state(BusState::kBusOff, true);
        else if (f & 8) b.set_state(BusState::kErrorPassive);
        b.set_tx_busy((f & 2) != 0);
        b.set_rx_error((f & 4) != 0);
      }
    }
  }

  void rig_set(std::size_t j, int what, Reader& in) {
    RigJoint& r = rig_.j[j];
    switch (what) {
      case 0: r.ql += static_cast<std::int16_t>(in.u16()) * 1e-3; r.counts_override = false; break;
      case 1: r.qm += static_cast<std::int16_t>(in.u16()) * 1e-3; r.rev_override = false; break;
      case 2: r.link_vel_raw = static_cast<std::int16_t>(in.u16()); break;
      case 3: r.motor_vel_rev_s = in.f32(); break;
      case 4: r.error = in.u8(); break;
      case 5: r.seq = static_cast<std::uint8_t>(r.seq + in.u8()); break;
      case 6: r.counts = static_cast<std::int32_t>(in.u32()); r.counts_override = true; break;
      default: r.rev = in.f32(); r.rev_override = true; break;
    }
  }

  void send_waypoint(std::uint8_t joint, std::uint32_t index, float pos) {
    push(planner_bus(), wp::encode(opt_.bus.waypoint_node_id, {joint, index, pos}));
  }

  void template_frame(int kind, Reader& in) {
    const std::uint8_t sel = in.u8();
    const std::size_t j = sel & 1;
    const std::size_t bus = static_cast<std::size_t>((sel >> 1) & 3);
    const std::uint8_t od_node = Odrive::kNodes[j], co_node = Cia402::kNodes[j];
    switch (kind) {
      case 0: {
        od::Heartbeat hb;
        hb.axis_error = in.u32();
        hb.axis_state = static_cast<od::AxisState>(in.u8());
        hb.motor_flags = in.u8();
        hb.encoder_flags = in.u8();
        hb.controller_flags = in.u8();
        push(bus, od::encode_heartbeat(od_node, hb));
        break;
      }
      case 1: {
        od::EncoderEstimates e;
        e.position_rev = in.f32();
        e.velocity_rev_s = in.f32();
        CanFrame f = od::detail::make_frame(od_node, od::Cmd::kGetEncoderEstimates, od::kEncoderEstimatesDlc);
        fj::protocol::put_f32_le<0>(f.data, e.position_rev);  // NaN and infinity too
        fj::protocol::put_f32_le<4>(f.data, e.velocity_rev_s);
        push(bus, f);
        break;
      }
      case 2:
      case 3: {
        link::LinkEncoderState s;
        s.position_counts = static_cast<std::int32_t>(in.u32());
        s.velocity_raw = static_cast<std::int16_t>(in.u16());
        s.sequence = in.u8();
        s.status = in.u8();
        CanFrame f = link::encode_link_encoder_state(opt_.bus.link_encoders[j].node_id, s);
        if (kind == 3) f.flags = fj::hal::kCanFlagFd | fj::hal::kCanFlagBrs;
        push(bus, f);
        break;
      }
      case 4: {
        const std::uint16_t sw = in.u16();
        push(bus, co::encode_tpdo1(co_node, {sw, static_cast<std::int16_t>(in.u16())}));
        break;
      }
      case 5: {
        const auto pos = static_cast<std::int32_t>(in.u32());
        push(bus, co::encode_tpdo2(co_node, {pos, static_cast<std::int32_t>(in.u32())}));
        break;
      }
      case 6: {
        CanFrame f = co::encode_heartbeat(co_node, co::NmtState::kOperational);
        f.data[0] = in.u8();
        push(bus, f);
        break;
      }
      case 7: {
        co::Emcy e;
        e.error_code = in.u16();
        e.error_register = in.u8();
        push(bus, co::encode_emcy(co_node, e));
        break;
      }
      case 8: {
        CanFrame f = co::encode_nmt(co::NmtCommand::kStart, 0);
        f.data[0] = in.u8();
        f.data[1] = in.u8();
        push(bus, f);
        break;
      }
      case 9: {
        CanFrame f;
        f.id = co::kCobIdSync;
        const std::uint8_t c = in.u8();
        f.dlc = c == 0 ? 0 : 1;
        f.data[0] = c;
        push(bus, f);
        break;
      }
      case 10: {
        CanFrame f = od::detail::make_frame(od_node, od::Cmd::kSetInputTorque, od::kSetInputTorqueDlc);
        fj::protocol::put_f32_le<0>(f.data, in.f32());
        push(bus, f);
        break;
      }
      case 11: {
        const std::uint16_t cw = in.u16();
        push(bus, co::encode_rpdo1(co_node, {cw, static_cast<std::int16_t>(in.u16())}));
        break;
      }
      case 12: {
        CanFrame f = od::encode_set_axis_state(od_node, od::AxisState::kClosedLoopControl);
        fj::protocol::put_u32_le<0>(f.data, in.u32());
        push(bus, f);
        break;
      }
      case 13: push(bus, od::encode_estop(od_node)); break;
      case 14: push(bus, od::encode_clear_errors(od_node)); break;
      default: {
        const std::uint32_t index = in.u32();
        send_waypoint(0, index, in.f32());
        break;
      }
    }
  }

  void mode(int arg) {
    switch (arg) {
      case 0: rig_.follow = false; break;
      case 1: rig_.follow = true; break;
      case 2: rig_.stream = false; break;
      case 3: rig_.stream = true; break;
      case 4: rig_.fd = false; break;
      case 5: rig_.fd = true; break;
      case 6:
        for (RigJoint& r : rig_.j) Proto::reboot(r);
        break;
      default: break;
    }
  }

  void publish(bool fd, bool brs, bool status, bool links) {
    for (std::size_t j = 0; j < 2; ++j) {
      Proto::publish(rig_, j, status, [&](const CanFrame& f) { push(bus_of(j), f); });
      if (!links) continue;
      RigJoint& r = rig_.j[j];
      link::LinkEncoderState s;
      s.position_counts = link_counts(r);
      s.velocity_raw = r.link_vel_raw;
      s.sequence = r.seq++;
      CanFrame f = link::encode_link_encoder_state(opt_.bus.link_encoders[j].node_id, s);
      if (fd) f.flags = static_cast<std::uint8_t>(fj::hal::kCanFlagFd | (brs ? fj::hal::kCanFlagBrs : 0));
      push(bus_of(j), f);
    }
  }

  // The host's planner: a waypoint of both joints every 10 ticks (the stream's period), at the
  // rig's link angles (the arm holds still, so the reference starts at the arm).
  void stream() {
    if (!rig_.stream || rig_.stream_phase++ % 10 != 0) return;
    const std::uint32_t index = rig_.next_index++;
    for (std::uint8_t j = 0; j < 2; ++j) send_waypoint(j, index, static_cast<float>(rig_.j[j].ql));
  }

  void rig_tick() {
    publish(rig_.fd, rig_.fd, true, true);
    stream();
    tick(last_ + 1);
  }

  // ---- the tick and the invariants ----------------------------------------------------------

  void tick(Tick now) {
    for (std::size_t b = 0; b < h_.bus_count; ++b) g_bus[b].clear_sent();
    const LoopState prev = loop_.state();
    const std::uint32_t transitions_before = loop_.supervisor().transitions();
    const bool advanced = !has_ticked_ || now > last_;
    loop_.tick(now);
    has_ticked_ = true;
    last_ = now;
    const LoopState next = loop_.state();
    g_where.now = now;
    ++g_where.ticks;
    g_where.prev_state = st(prev);
    g_where.state = st(next);
    g_where.fault = static_cast<int>(loop_.latched_fault());
    if (g_trace)
      std::fprintf(stderr, "tick %llu: %s -> %s, fault %d, tau %g %g, received %u rejected %u\n",
                   static_cast<unsigned long long>(now), fj::describe(prev), fj::describe(next),
                   g_where.fault, static_cast<double>(loop_.last_torque_Nm()(0)),
                   static_cast<double>(loop_.last_torque_Nm()(1)), loop_.stats().frames_received,
                   loop_.stats().frames_rejected);

    const bool entered_fault =
        check_graph(prev, next, loop_.supervisor().transitions() - transitions_before, advanced);
    check_fault(next);
    disabled_ = {};
    prev_ = prev;
    check_sent(next);
    check_estop(entered_fault);
    check_counters();
    if (rig_.follow)
      for (std::size_t b = 0; b < h_.bus_count; ++b)
        for (std::size_t i = 0; i < g_bus[b].sent_count(); ++i)
          if (g_bus[b].sent_result(i) == IoResult::kOk) Proto::react(rig_, g_bus[b].sent(i));
  }

  // Returns whether the tick entered Fault.
  bool check_graph(LoopState prev, LoopState next, std::uint32_t k, bool advanced) {
    FJ_REQUIRE(k <= 3, k);
    bool enters_fault = false;
    FJ_REQUIRE(chain(st(prev), st(next), static_cast<int>(k), req_, h_.auto_enable, advanced, enters_fault), k);
    return enters_fault;
  }

  // T2: entering Fault disables every drive, on the tick that entered Fault or, when the fault
  // was found after the supervisor's step (a non-finite state or command: zero torque goes out
  // that tick), on the next one.
  void check_estop(bool entered_fault) {
    const bool all = disabled_[0] && disabled_[1];
    if (disable_due_) FJ_REQUIRE(all, static_cast<double>(disabled_[0]), static_cast<double>(disabled_[1]));
    disable_due_ = entered_fault && !all;
  }

  void check_fault(LoopState s) {
    const fj::Fault f = loop_.latched_fault();
    FJ_REQUIRE(std::strcmp(fj::describe(f), "unknown fault") != 0, static_cast<double>(f));
    const fj::FaultSeverity sev = fj::severity(f);
    switch (s) {
      case LoopState::kBoot:
        FJ_REQUIRE(f == fj::Fault::kNone || f == fj::Fault::kInvalidConfig, static_cast<double>(f));
        break;
      case LoopState::kWaitForDrives:
      case LoopState::kEnable:
      case LoopState::kRun: FJ_REQUIRE(f == fj::Fault::kNone, static_cast<double>(f)); break;
      case LoopState::kSafeStop: FJ_REQUIRE(sev == fj::FaultSeverity::kSafeStop, static_cast<double>(f)); break;
      case LoopState::kFault: FJ_REQUIRE(sev == fj::FaultSeverity::kFault, static_cast<double>(f)); break;
    }
  }

  void check_torque_value(std::size_t j, double motor_Nm, LoopState s) {
    FJ_REQUIRE(std::isfinite(motor_Nm), motor_Nm);
    FJ_REQUIRE(std::fabs(motor_Nm) <= motor_limit_Nm_[j] * (1 + 1e-6), motor_Nm, motor_limit_Nm_[j]);
    if (s != LoopState::kRun) FJ_REQUIRE(motor_Nm == 0.0, motor_Nm, static_cast<double>(j));
  }

  void check_sent(LoopState s) {
    const auto& tau = loop_.last_torque_Nm();
    for (std::size_t j = 0; j < 2; ++j) {
      const auto t = static_cast<double>(tau(static_cast<int>(j)));
      FJ_REQUIRE(std::isfinite(t), t);
      FJ_REQUIRE(std::fabs(t) <= kTorqueLimit_Nm[j], t, kTorqueLimit_Nm[j]);
    }
    bool any_bus_off = false;
    for (std::size_t b = 0; b < h_.bus_count; ++b) any_bus_off = any_bus_off || g_bus[b].bus_state() == BusState::kBusOff;
    for (std::size_t b = 0; b < h_.bus_count; ++b) {
      const FuzzBus& bus = g_bus[b];
      FJ_REQUIRE(!bus.tx_overflow() && bus.sent_count() <= Drives::kMaxFramesPerTick,
                 static_cast<double>(bus.sent_count()));
      for (std::size_t i = 0; i < bus.sent_count(); ++i) {
        const CanFrame& f = bus.sent(i);
        FJ_REQUIRE(fj::hal::is_well_formed(f) && !f.is_extended() && !f.is_fd() && !f.is_rtr(),
                   f.id, f.flags);
        const std::size_t j = drives_.joint_of_id(f.id);
        if (j < 2) FJ_REQUIRE(b == bus_of(j), static_cast<double>(b), static_cast<double>(j));
        if constexpr (std::is_same_v<Proto, Odrive>) check_odrive_frame(f, j, s);
        else check_cia402_frame(f, j, s);
      }
    }
    // A frame for every drive (no route) goes to every bus, unless a bus-off bus cut it short.
    if (!any_bus_off && h_.bus_count > 1) {
      std::size_t broadcast[kBuses] = {};
      for (std::size_t b = 0; b < h_.bus_count; ++b)
        for (std::size_t i = 0; i < g_bus[b].sent_count(); ++i)
          broadcast[b] += drives_.joint_of_id(g_bus[b].sent(i).id) >= 2;
      for (std::size_t b = 1; b < h_.bus_count; ++b)
        FJ_REQUIRE(broadcast[b] == broadcast[0], static_cast<double>(broadcast[b]), static_cast<double>(broadcast[0]));
    }
    if constexpr (std::is_same_v<Proto, Odrive>)
      for (std::size_t j = 0; j < 2; ++j)
        if (s != LoopState::kRun && held_[j].armed)
          FJ_REQUIRE(held_[j].motor_Nm == 0.0f, static_cast<double>(held_[j].motor_Nm), static_cast<double>(j));
  }

  void check_odrive_frame(const CanFrame& f, std::size_t j, LoopState s) {
    FJ_REQUIRE(j < 2, f.id);  // CANSimple has no broadcast: every frame is a configured node's
    const auto& tau = loop_.last_torque_Nm();
    switch (static_cast<od::Cmd>(od::cmd_of(f.id))) {
      case od::Cmd::kSetInputTorque: {
        const auto d = od::decode_set_input_torque(f);
        FJ_REQUIRE(d.ok(), f.id);
        const float v = *d.get();
        check_torque_value(j, static_cast<double>(v), s);
        FJ_REQUIRE(v == opt_.drives[j].motor_torque_Nm(tau(static_cast<int>(j))), static_cast<double>(v));
        if (held_[j].armed) held_[j].motor_Nm = v;
        break;
      }
      case od::Cmd::kSetAxisState: {
        const auto d = od::decode_set_axis_state(f);
        FJ_REQUIRE(d.ok() && *d.get() == od::AxisState::kClosedLoopControl, f.id);
        FJ_REQUIRE(s == LoopState::kEnable, f.id);
        if (!held_[j].armed) held_[j] = {true, 0.0f};
        break;
      }
      case od::Cmd::kEstop:
        FJ_REQUIRE(od::decode_estop(f).ok(), f.id);
        held_[j] = {};
        disabled_[j] = true;
        break;
      case od::Cmd::kClearErrors: FJ_REQUIRE(od::decode_clear_errors(f).ok(), f.id); break;
      default: fail("a CANSimple command the loop does not send", f.id);
    }
  }

  void check_cia402_frame(const CanFrame& f, std::size_t j, LoopState s) {
    if (f.id == co::kCobIdSync) {
      FJ_REQUIRE(co::decode_sync(f).ok(), f.dlc);
      return;
    }
    if (f.id == co::kCobIdNmt) {
      const auto n = co::decode_nmt(f);
      FJ_REQUIRE(n.ok() && n.get()->command == co::NmtCommand::kStart &&
                     fj::hal::joint_of_node(Cia402::kNodes, n.get()->node) < 2,
                 f.data[0], f.data[1]);
      return;
    }
    FJ_REQUIRE(j < 2 && f.id == co::cob_id_rpdo1(Cia402::kNodes[j]), f.id);
    const auto p = co::decode_rpdo1(f);
    FJ_REQUIRE(p.ok(), f.id);
    const int permille = p.get()->target_torque_permille;
    FJ_REQUIRE(std::abs(permille) <= permille_limit_[j], permille, permille_limit_[j]);
    if (s != LoopState::kRun) FJ_REQUIRE(permille == 0, permille, static_cast<double>(j));
    const std::uint16_t cw = p.get()->controlword;
    const bool disables = cw == co::kControlwordDisableVoltage || cw == co::kControlwordQuickStop ||
                          cw == co::kControlwordFaultReset;
    if (disables) disabled_[j] = true;
    const auto idle = [](LoopState x) {
      return x == LoopState::kBoot || x == LoopState::kWaitForDrives || x == LoopState::kFault;
    };
    if (idle(prev_) && idle(s)) FJ_REQUIRE(disables, cw);
    // The torque on the wire is last_torque_Nm() through the gear and the rated torque.
    const auto motor = opt_.drives[j].motor_torque_Nm(loop_.last_torque_Nm()(static_cast<int>(j)));
    co::TorqueScale scale{kCiaRated_mNm};
    const auto want = scale.to_permille(motor);
    FJ_REQUIRE(want.has_value() && (*want == permille || permille == 0), permille, want ? *want : 0);
  }

  void check_counters() {
    const fj::LoopStats& s = loop_.stats();
    FJ_REQUIRE(s.frames_received == s.frames_accepted + s.frames_rejected, s.frames_received);
    const auto& c = loop_.reject_counters();
    FJ_REQUIRE(c.accepted == s.frames_accepted && c.total_rejected() == s.frames_rejected, c.accepted);
  }

  Header h_;
  fj::LoopOptions<T, 2> opt_;
  fj::StreamedReference<T, 2> ref_;
  fj::WaypointAssembler<T, 2> assembler_;
  Ctrl ctrl_;
  Drives drives_;
  Buses& buses_;
  Loop loop_;
  Rig rig_{};
  Requests req_{};
  std::array<HeldTorque, 2> held_{};
  std::array<bool, 2> disabled_{};  // a disable (T2) sent to each drive this tick
  bool disable_due_ = false;
  LoopState prev_ = LoopState::kBoot;  // the state before this tick
  double motor_limit_Nm_[2] = {};
  int permille_limit_[2] = {};
  Tick last_ = std::numeric_limits<Tick>::max();  // the first tick(last_ + 1) is tick 0
  bool has_ticked_ = false;
};

// The MultiCanBus of each (protocol, bus count, routing): route_drives walks every standard id,
// so each is built once and copied per input.
Buses& buses_for(const Header& h) {
  static std::optional<Buses> cache[2][3][4][4];
  static Buses current{std::array<fj::hal::CanBus*, kBuses>{}};
  auto& slot = cache[h.cia402][h.bus_count - 2][h.bus_of_joint[0]][h.bus_of_joint[1]];
  if (!slot) {
    std::array<fj::hal::CanBus*, kBuses> eps{};
    for (std::size_t i = 0; i < h.bus_count; ++i) eps[i] = &g_bus[i];
    slot.emplace(eps);
    if (h.cia402) fj::hal::route_drives(*slot, Cia402::make(), h.bus_of_joint);
    else fj::hal::route_drives(*slot, Odrive::make(), h.bus_of_joint);
    if (!slot->config_status().ok()) fail("the buses' routes validate");
  }
  current = *slot;
  return current;
}

template <class Proto, class Ctrl>
void run_instance(const Header& h, Reader& in, const char* name) {
  g_where.instance = name;
  Instance<Proto, Ctrl> inst(h, buses_for(h));
  inst.run(in);
}

template <class Proto>
void run_protocol(const Header& h, Reader& in) {
  using A64 = fj::TwoLinkPlanarArm<double>;
  using A32 = fj::TwoLinkPlanarArm<float>;
  const bool cia = std::is_same_v<Proto, Cia402>;
  switch (h.law) {
    case 0: run_instance<Proto, fj::NonadaptiveController<A64>>(h, in, cia ? "CiA 402, nonadaptive, double" : "CANSimple, nonadaptive, double"); break;
    case 1: run_instance<Proto, fj::PassivityBasedController<A64>>(h, in, cia ? "CiA 402, passivity_based, double" : "CANSimple, passivity_based, double"); break;
    case 2: run_instance<Proto, fj::NonadaptiveController<A32>>(h, in, cia ? "CiA 402, nonadaptive, float" : "CANSimple, nonadaptive, float"); break;
    default: run_instance<Proto, fj::PassivityBasedController<A32>>(h, in, cia ? "CiA 402, passivity_based, float" : "CANSimple, passivity_based, float"); break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const Header h = Header::parse(data[0], data[1]);
  Reader in{data + 2, size - 2};
  g_where = {};
  for (FuzzBus& b : g_bus) b.reset();
  if (h.cia402) run_protocol<Cia402>(h, in);
  else run_protocol<Odrive>(h, in);
  return 0;
}
