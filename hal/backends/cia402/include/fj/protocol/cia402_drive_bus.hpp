#pragma once
// N CiA 402 servo drives on one CANopen bus in cyclic synchronous torque (mode 10): the
// hal::DriveBus the firmware loop uses. The firmware is the NMT master and the SYNC producer.
//
// Every tick, transmit() sends, in this order:
//   - NMT start to a drive whose heartbeat says boot-up or pre-operational (at most once every
//     kNmtRetryTicks per drive): PDOs flow only in operational;
//   - RPDO1 to every drive: controlword and target torque (per mille of the rated torque);
//   - one SYNC. The drives apply the RPDO1 received before it and answer with TPDO1
//     (statusword, torque actual) and TPDO2 (position actual, velocity actual), which the loop
//     drains on its next tick: a command reaches the motor at the next SYNC, its effect is seen
//     one SYNC later (the same one-period delay as a CANSimple drive sampled once a tick).
// The controlword follows the statusword: while enabling, controlword_toward_enabled() walks
// switch on disabled -> ready to switch on -> switched on -> operation enabled, one step per
// reported state; disable is quick stop (0x02); a fault reset is bit 7 set for one tick (an
// edge, as the profile requires), then disable voltage until enable is asked again.
//
// Status: a drive's state comes from TPDO1's statusword (operation enabled is kEnabled, fault
// and fault reaction kFault, the others kDisabled) and from its heartbeat (any NMT state but
// operational makes it kUnknown: a rebooted drive is seen at once). Its age is the age of the
// last TPDO1 or heartbeat. An EMCY with a nonzero code sets the error (code kept) until an EMCY
// 0x0000 (error reset) or forget_status().
// Feedback: TPDO2's counts through EncoderScale (motor rev, rev/s); torque actual from TPDO1.
//
// Boot by SDO (the constructor with boot tables; canopen_boot_sequence.hpp): at the first
// transmit() every drive's DriveBootSequence starts (NMT reset communication, boot-up, identity
// 0x1018, each table entry written and read back, NMT start), all drives concurrently, one NMT
// or SDO frame per drive per tick. Until a drive's sequence is done it gets no RPDO1 and no NMT
// start from the bus (so it cannot run with factory defaults), and its status is not enabled.
// A failed sequence is a latched boot fault (boot(j).fault(), format_boot_fault()) that the
// drive's status reports as an error (error_code: the abort code, 0 for a timeout or a
// mismatch) until a fault reset (clear_faults), which restarts that drive's sequence. A boot-up
// message from a started drive (it rebooted) makes its sequence configure it again before it is
// started again. Without boot tables the drives are assumed configured (the fixed mapping).
#include <array>
#include <cstddef>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/hal/drive.hpp"
#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/protocol/cia402.hpp"

namespace fj::protocol::cia402 {

// Capacity of a drive's boot table in the bus (the default table has kDefaultBootWrites).
inline constexpr std::size_t kMaxBootWrites = 32;
using BusBootTable = canopen::BootTable<kMaxBootWrites>;

// A table of smaller capacity in the bus's. Precondition: t.n_writes <= kMaxBootWrites.
template <std::size_t M>
constexpr BusBootTable to_bus_boot_table(const canopen::BootTable<M>& t) {
  BusBootTable b{t.node_id, t.identity, {}, 0};
  for (std::size_t i = 0; i < t.n_writes && i < M; ++i) b.push(t.writes[i]);
  if (t.n_writes > kMaxBootWrites) b.n_writes = kMaxBootWrites + 1;  // fails validate()
  return b;
}

struct DriveScaling {
  TorqueScale torque{1000};     // rated torque 0x6076 [mN m]
  EncoderScale encoder{1u << 17};  // increments per motor revolution

  constexpr ConfigStatus validate() const {
    const ConfigStatus t = torque.validate();
    return t.ok() ? encoder.validate() : t;
  }
};

template <std::size_t N>
class Cia402DriveBus {
 public:
  static constexpr std::size_t kDrives = N;
  static constexpr std::size_t kMaxFramesPerTick = 2 * N + 1;  // NMT + RPDO1 each, one SYNC
  // NMT start is repeated this often while a drive still reports pre-operational (a lost
  // NMT frame, or a drive that rebooted).
  static constexpr Tick kNmtRetryTicks = 50;

  constexpr Cia402DriveBus(const std::array<std::uint8_t, N>& node_ids,
                           const std::array<DriveScaling, N>& scaling)
      : node_ids_(node_ids), scaling_(scaling) {}
  // With a boot by SDO: tables[j] configures the drive of joint j (its node_id must be
  // node_ids[j]: config_status() checks).
  constexpr Cia402DriveBus(const std::array<std::uint8_t, N>& node_ids,
                           const std::array<DriveScaling, N>& scaling,
                           const std::array<BusBootTable, N>& tables,
                           const canopen::BootTimeouts& timeouts)
      : node_ids_(node_ids), scaling_(scaling), sdo_boot_(true) {
    for (std::size_t j = 0; j < N; ++j) boot_[j] = canopen::DriveBootSequence<kMaxBootWrites>(tables[j], timeouts);
  }

  constexpr ConfigStatus config_status() const {
    for (std::size_t j = 0; j < N; ++j) {
      if (!is_valid_node(node_ids_[j])) return {ConfigError::kOutOfRange, "bus.drive_node_ids (CANopen 1..127)"};
      for (std::size_t k = 0; k < j; ++k)
        if (node_ids_[k] == node_ids_[j])
          return {ConfigError::kOutOfRange, "bus.drive_node_ids (duplicate)"};
      if (const ConfigStatus s = scaling_[j].validate(); !s.ok()) return s;
      if (sdo_boot_) {
        if (const ConfigStatus s = boot_[j].table().validate(); !s.ok()) return s;
        if (boot_[j].table().node_id != node_ids_[j])
          return {ConfigError::kOutOfRange, "boot_table.node_id (not the joint's drive node id)"};
      }
    }
    return {};
  }

  // NMT, SYNC, and of each drive EMCY, TPDO1, TPDO2, RPDO1, SDO (0x580/0x600 + node, reserved
  // for configuration at boot) and heartbeat.
  constexpr bool uses_id(std::uint32_t id) const {
    if (id == kCobIdNmt || id == kCobIdSync) return true;
    for (const std::uint8_t n : node_ids_)
      for (const std::uint32_t base : {kCobIdEmcyBase, kCobIdTpdo1Base, kCobIdTpdo2Base,
                                       kCobIdRpdo1Base, kCobIdSdoTxBase, kCobIdSdoRxBase,
                                       kCobIdHeartbeatBase})
        if (id == cob_id(base, n)) return true;
    return false;
  }

  // The drive an id addresses or comes from (its node's function codes); N for NMT and SYNC,
  // which every drive on every bus hears, and for ids of no configured node.
  constexpr std::size_t joint_of_id(std::uint32_t id) const {
    if (!uses_id(id)) return N;
    return joint_of_node(classify(id).node);
  }

  constexpr hal::DriveRx receive(const hal::CanFrame& f, Tick now) {
    const CobId c = classify(f.id);
    if (c.function == Function::kNmt) return seen(N, decode_nmt(f));
    if (c.function == Function::kSync) return seen(N, decode_sync(f));  // another producer
    if (sdo_boot_ && c.function == Function::kOther && (f.id & ~kNodeMask) == kCobIdSdoTxBase) {
      const std::size_t k = joint_of_node(static_cast<std::uint8_t>(f.id & kNodeMask));
      if (k >= N) return {};
      boot_[k].on_sdo(f, now);
      return {hal::DriveRxKind::kOther, k, {}};
    }
    const std::size_t j = joint_of_node(c.node);
    if (c.function == Function::kOther || j >= N) return {};
    Drive& d = drive_[j];
    switch (c.function) {
      case Function::kTpdo1: {
        const auto p = decode_tpdo1(f);
        if (!p.get()) return rejected(j, p.reason());
        d.state = state_of(p.get()->statusword);
        d.torque_actual_permille = p.get()->torque_actual_permille;
        d.have_torque = true;
        update_status(j, now);
        return {hal::DriveRxKind::kStatus, j, {}};
      }
      case Function::kTpdo2: {
        const auto p = decode_tpdo2(f);
        if (!p.get()) return rejected(j, p.reason());
        const DriveScaling& s = scaling_[j];
        feedback_[j] = Sample<hal::DriveFeedback>::at(
            {s.encoder.position_rev(p.get()->position_counts),
             s.encoder.velocity_rev_s(p.get()->velocity_counts_s),
             s.torque.to_Nm(d.torque_actual_permille), d.have_torque},
            now);
        return {hal::DriveRxKind::kFeedback, j, {}};
      }
      case Function::kHeartbeat: {
        const auto h = decode_heartbeat(f);
        if (!h.get()) return rejected(j, h.reason());
        d.nmt = *h.get();
        d.heard_nmt = true;
        if (sdo_boot_ && d.nmt == NmtState::kBootUp) boot_[j].on_bootup(now);
        if (d.nmt != NmtState::kOperational) d.state = State::kUnknown;
        update_status(j, now);
        return {hal::DriveRxKind::kStatus, j, {}};
      }
      case Function::kEmcy: {
        const auto e = decode_emcy(f);
        if (!e.get()) return rejected(j, e.reason());
        d.emcy_code = e.get()->error_code;
        update_status(j, now);
        return {hal::DriveRxKind::kStatus, j, {}};
      }
      case Function::kRpdo1: return seen(j, decode_rpdo1(f));  // another master's command
      default: return {};
    }
  }

  constexpr std::uint32_t transmit(const hal::DriveCommand<N>& cmd, Tick now,
                                   hal::FrameBatch<kMaxFramesPerTick>& out) {
    if (cmd.clear_faults || cmd.disable) want_enabled_ = false;
    if (cmd.enable) want_enabled_ = true;
    if (sdo_boot_) {
      for (std::size_t j = 0; j < N; ++j) {
        canopen::DriveBootSequence<kMaxBootWrites>& b = boot_[j];
        if (!boot_started_ || (cmd.clear_faults && b.faulted())) b.start(now);
        const bool was_faulted = b.faulted();
        const bool was_done = b.done();
        if (const auto f = b.step(now)) out.push(*f);
        if (b.done() && !was_done) {  // its NMT start went out now
          drive_[j].nmt_sent = true;
          drive_[j].nmt_sent_tick = now;
        }
        if (b.faulted() != was_faulted) update_status(j, now);
      }
      boot_started_ = true;
    }
    for (std::size_t j = 0; j < N; ++j) {
      Drive& d = drive_[j];
      if (sdo_boot_ && !boot_[j].done()) continue;  // started by its boot sequence only
      const bool needs_start = d.heard_nmt && (d.nmt == NmtState::kBootUp || d.nmt == NmtState::kPreOperational);
      if (needs_start && (!d.nmt_sent || ticks_since(now, d.nmt_sent_tick) >= kNmtRetryTicks)) {
        out.push(encode_nmt(NmtCommand::kStart, node_ids_[j]));
        d.nmt_sent = true;
        d.nmt_sent_tick = now;
      }
    }
    std::uint32_t refused = 0;
    for (std::size_t j = 0; j < N; ++j) {
      Drive& d = drive_[j];
      if (sdo_boot_ && !boot_[j].done()) continue;  // not configured: no PDO
      RxPdo1 p;
      if (cmd.clear_faults && (d.controlword & kControlwordFaultReset) == 0) p.controlword = kControlwordFaultReset;
      else if (cmd.disable) p.controlword = kControlwordQuickStop;
      else if (want_enabled_) p.controlword = controlword_toward_enabled(d.state);
      else p.controlword = kControlwordDisableVoltage;
      if (cmd.send_torque) {
        const auto permille = scaling_[j].torque.to_permille(cmd.motor_torque_Nm[j]);
        if (permille) p.target_torque_permille = *permille;
        else ++refused;  // not finite: 0 goes out (the RPDO carries the controlword too)
      }
      d.controlword = p.controlword;
      out.push(encode_rpdo1(node_ids_[j], p));
    }
    const auto sync = encode_sync();
    if (sync) out.push(*sync);
    return refused;
  }

  constexpr void forget_status() {
    for (std::size_t j = 0; j < N; ++j) {
      status_[j] = {};
      drive_[j].emcy_code = 0;
      drive_[j].state = State::kUnknown;
    }
  }

  constexpr const Sample<hal::DriveFeedback>& feedback(std::size_t j) const { return feedback_[j]; }
  constexpr const Sample<hal::DriveStatus>& status(std::size_t j) const { return status_[j]; }
  // The profile's own view, for diagnostics.
  constexpr State state(std::size_t j) const { return drive_[j].state; }
  constexpr NmtState nmt_state(std::size_t j) const { return drive_[j].nmt; }
  constexpr std::uint16_t last_controlword(std::size_t j) const { return drive_[j].controlword; }
  // Boot by SDO (false: the drives are assumed configured).
  constexpr bool sdo_boot() const { return sdo_boot_; }
  constexpr const canopen::DriveBootSequence<kMaxBootWrites>& boot(std::size_t j) const { return boot_[j]; }
  constexpr bool all_booted() const {
    for (std::size_t j = 0; j < N; ++j)
      if (sdo_boot_ && !boot_[j].done()) return false;
    return true;
  }

  static constexpr hal::DriveState drive_state_of(State s) {
    switch (s) {
      case State::kOperationEnabled: return hal::DriveState::kEnabled;
      case State::kFault:
      case State::kFaultReactionActive: return hal::DriveState::kFault;
      case State::kSwitchOnDisabled:
      case State::kReadyToSwitchOn:
      case State::kSwitchedOn:
      case State::kQuickStopActive:
      case State::kNotReadyToSwitchOn: return hal::DriveState::kDisabled;
      case State::kUnknown: break;
    }
    return hal::DriveState::kUnknown;
  }

 private:
  static constexpr std::uint32_t kCobIdSdoTxBase = 0x580;
  static constexpr std::uint32_t kCobIdSdoRxBase = 0x600;

  struct Drive {
    State state = State::kUnknown;
    NmtState nmt = NmtState::kBootUp;
    bool heard_nmt = false;
    std::uint16_t emcy_code = 0;
    std::int16_t torque_actual_permille = 0;
    bool have_torque = false;
    std::uint16_t controlword = 0;  // the last one sent
    bool nmt_sent = false;
    Tick nmt_sent_tick = 0;
  };

  constexpr void update_status(std::size_t j, Tick now) {
    const Drive& d = drive_[j];
    hal::DriveStatus s;
    // A drive its boot sequence has not configured is never enabled, whatever its TPDO1 says (it
    // gets no RPDO1: a drive left running by an earlier master whose NMT reset was lost, or a
    // replayed log of running drives, would otherwise let the loop run with no torque sent).
    s.state = sdo_boot_ && !boot_[j].done() ? hal::DriveState::kUnknown : drive_state_of(d.state);
    const bool boot_fault = sdo_boot_ && boot_[j].faulted();
    s.error_code = d.emcy_code != 0 ? d.emcy_code : (boot_fault ? boot_[j].fault().abort_code : 0u);
    s.error = d.emcy_code != 0 || boot_fault;
    status_[j] = Sample<hal::DriveStatus>::at(s, now);
  }
  constexpr std::size_t joint_of_node(std::uint8_t node) const {
    return hal::joint_of_node(node_ids_, node);
  }
  static constexpr hal::DriveRx rejected(std::size_t j, RejectReason why) {
    return hal::drive_rx_rejected(j, why);
  }
  // NMT and SYNC belong to no joint: reported as joint 0.
  template <class V>
  static constexpr hal::DriveRx seen(std::size_t j, const Decoded<V>& d) {
    return hal::drive_rx_seen(j < N ? j : 0, d);
  }

  std::array<std::uint8_t, N> node_ids_{};
  std::array<DriveScaling, N> scaling_{};
  std::array<Drive, N> drive_{};
  std::array<Sample<hal::DriveFeedback>, N> feedback_{};
  std::array<Sample<hal::DriveStatus>, N> status_{};
  bool want_enabled_ = false;
  bool sdo_boot_ = false;
  bool boot_started_ = false;
  std::array<canopen::DriveBootSequence<kMaxBootWrites>, N> boot_{};
};

}  // namespace fj::protocol::cia402
