#pragma once
// ODrive "CANSimple" (open 0.5.x firmware), the subset a torque-controlling host uses.
// Facts (docs/can/protocol.md has the full table): classic CAN, 11-bit ids,
// can_id = node_id << 5 | cmd_id, payloads little-endian, floats IEEE-754 binary32.
// Pure functions: encoders build a frame, decoders validate one and never expose a rejected
// value. DLCs are exact: a frame of the right id but another length is rejected.
#include <cstdint>
#include <optional>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/byte_order.hpp"
#include "fj/protocol/reject_reason.hpp"

namespace fj::protocol::odrive {

inline constexpr std::uint8_t kMaxNodeId = 0x3F;  // 6-bit node id
inline constexpr std::uint32_t kCmdMask = 0x1F;   // 5-bit command id
inline constexpr unsigned kNodeShift = 5;

enum class Cmd : std::uint8_t {
  kHeartbeat = 0x01,            // drive -> host, cyclic
  kEstop = 0x02,                // host -> drive
  kSetAxisState = 0x07,         // host -> drive
  kGetEncoderEstimates = 0x09,  // drive -> host, cyclic
  kSetInputTorque = 0x0E,       // host -> drive
  kClearErrors = 0x18,          // host -> drive
};

// Exact DLC of each message as this codec sends and accepts it.
inline constexpr std::uint8_t kHeartbeatDlc = 8;
inline constexpr std::uint8_t kEstopDlc = 0;
inline constexpr std::uint8_t kSetAxisStateDlc = 4;
inline constexpr std::uint8_t kEncoderEstimatesDlc = 8;
inline constexpr std::uint8_t kSetInputTorqueDlc = 4;
inline constexpr std::uint8_t kClearErrorsDlc = 0;

// Precondition: node_id <= kMaxNodeId (BusLayout::validate() guarantees it for configured
// nodes). The node id is masked to 6 bits so the result is always a legal 11-bit id.
constexpr std::uint32_t can_id(std::uint8_t node_id, Cmd cmd) {
  return (static_cast<std::uint32_t>(node_id & kMaxNodeId) << kNodeShift) |
         static_cast<std::uint32_t>(cmd);
}
constexpr std::uint8_t node_of(std::uint32_t id) {
  return static_cast<std::uint8_t>((id >> kNodeShift) & kMaxNodeId);
}
constexpr std::uint8_t cmd_of(std::uint32_t id) {
  return static_cast<std::uint8_t>(id & kCmdMask);
}

// ODrive's axis states. Only the two a host commands are named; the wire carries any value
// (the heartbeat reports calibration states etc. too) and the codec passes it through.
enum class AxisState : std::uint8_t {
  kUndefined = 0,
  kIdle = 1,
  kClosedLoopControl = 8,
};

// Heartbeat 0x01, DLC 8. Layout of the open 0.5.x firmware and its published DBC:
// bytes 0-3 axis_error u32; byte 4 axis_state u8; byte 5 motor flags (bit 0: motor error);
// byte 6 encoder flags (bit 0: encoder error); byte 7 controller flags (bit 0: controller
// error, bit 7: trajectory done). The flag bytes are kept raw so a frame re-encodes exactly.
struct Heartbeat {
  std::uint32_t axis_error = 0;
  AxisState axis_state = AxisState::kUndefined;
  std::uint8_t motor_flags = 0;
  std::uint8_t encoder_flags = 0;
  std::uint8_t controller_flags = 0;

  constexpr bool motor_error() const { return (motor_flags & 0x01u) != 0; }
  constexpr bool encoder_error() const { return (encoder_flags & 0x01u) != 0; }
  constexpr bool controller_error() const { return (controller_flags & 0x01u) != 0; }
  constexpr bool trajectory_done() const { return (controller_flags & 0x80u) != 0; }
  // What the supervisor maps to Fault::kDriveReportsError.
  constexpr bool reports_error() const {
    return axis_error != 0 || motor_error() || encoder_error() || controller_error();
  }
  friend constexpr bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

// Get_Encoder_Estimates 0x09, DLC 8: motor-side position [rev] (bytes 0-3) and velocity
// [rev/s] (bytes 4-7). Accepted only with both floats finite.
struct EncoderEstimates {
  float position_rev = 0.0f;
  float velocity_rev_s = 0.0f;
  friend constexpr bool operator==(const EncoderEstimates&, const EncoderEstimates&) = default;
};

namespace detail {
constexpr hal::CanFrame make_frame(std::uint8_t node_id, Cmd cmd, std::uint8_t dlc) {
  hal::CanFrame f;
  f.id = can_id(node_id, cmd);
  f.dlc = dlc;
  return f;
}
constexpr bool id_is(const hal::CanFrame& f, Cmd cmd) {
  return cmd_of(f.id) == static_cast<std::uint8_t>(cmd);
}
}  // namespace detail

// ---- encoders ------------------------------------------------------------------------------

constexpr hal::CanFrame encode_heartbeat(std::uint8_t node_id, const Heartbeat& hb) {
  hal::CanFrame f = detail::make_frame(node_id, Cmd::kHeartbeat, kHeartbeatDlc);
  put_u32_le<0>(f.data, hb.axis_error);
  f.data[4] = static_cast<std::uint8_t>(hb.axis_state);
  f.data[5] = hb.motor_flags;
  f.data[6] = hb.encoder_flags;
  f.data[7] = hb.controller_flags;
  return f;
}

constexpr hal::CanFrame encode_estop(std::uint8_t node_id) {
  return detail::make_frame(node_id, Cmd::kEstop, kEstopDlc);
}

// Set_Axis_State 0x07: requested state as u32 (bytes 0-3).
constexpr hal::CanFrame encode_set_axis_state(std::uint8_t node_id, AxisState requested) {
  hal::CanFrame f = detail::make_frame(node_id, Cmd::kSetAxisState, kSetAxisStateDlc);
  put_u32_le<0>(f.data, static_cast<std::uint32_t>(requested));
  return f;
}

// Empty when a float is not finite: a NaN never goes on the wire.
constexpr std::optional<hal::CanFrame> encode_encoder_estimates(std::uint8_t node_id,
                                                                const EncoderEstimates& e) {
  if (!is_finite_f32(e.position_rev) || !is_finite_f32(e.velocity_rev_s)) return std::nullopt;
  hal::CanFrame f = detail::make_frame(node_id, Cmd::kGetEncoderEstimates, kEncoderEstimatesDlc);
  put_f32_le<0>(f.data, e.position_rev);
  put_f32_le<4>(f.data, e.velocity_rev_s);
  return f;
}

// Set_Input_Torque 0x0E: motor-side torque [Nm] as f32 (bytes 0-3). Empty when not finite.
constexpr std::optional<hal::CanFrame> encode_set_input_torque(std::uint8_t node_id,
                                                               float torque_Nm) {
  if (!is_finite_f32(torque_Nm)) return std::nullopt;
  hal::CanFrame f = detail::make_frame(node_id, Cmd::kSetInputTorque, kSetInputTorqueDlc);
  put_f32_le<0>(f.data, torque_Nm);
  return f;
}

constexpr hal::CanFrame encode_clear_errors(std::uint8_t node_id) {
  return detail::make_frame(node_id, Cmd::kClearErrors, kClearErrorsDlc);
}

// ---- decoders (the id's node is the caller's business; the command must match) -----------------

constexpr Decoded<Heartbeat> decode_heartbeat(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kHeartbeat), kHeartbeatDlc, why))
    return Decoded<Heartbeat>::reject(why);
  Heartbeat hb;
  hb.axis_error = get_u32_le<0>(f.data);
  hb.axis_state = static_cast<AxisState>(f.data[4]);
  hb.motor_flags = f.data[5];
  hb.encoder_flags = f.data[6];
  hb.controller_flags = f.data[7];
  return Decoded<Heartbeat>::accept(hb);
}

struct Empty {
  friend constexpr bool operator==(const Empty&, const Empty&) = default;
};

constexpr Decoded<Empty> decode_estop(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kEstop), kEstopDlc, why))
    return Decoded<Empty>::reject(why);
  return Decoded<Empty>::accept({});
}

// The requested state must fit the heartbeat's u8 axis_state (ODrive's states are 0..13);
// anything larger is out of range.
constexpr Decoded<AxisState> decode_set_axis_state(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kSetAxisState), kSetAxisStateDlc, why))
    return Decoded<AxisState>::reject(why);
  const std::uint32_t raw = get_u32_le<0>(f.data);
  if (raw > 0xFFu) return Decoded<AxisState>::reject(RejectReason::kOutOfRange);
  return Decoded<AxisState>::accept(static_cast<AxisState>(raw));
}

constexpr Decoded<EncoderEstimates> decode_encoder_estimates(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kGetEncoderEstimates), kEncoderEstimatesDlc, why))
    return Decoded<EncoderEstimates>::reject(why);
  const EncoderEstimates e{get_f32_le<0>(f.data), get_f32_le<4>(f.data)};
  if (!is_finite_f32(e.position_rev) || !is_finite_f32(e.velocity_rev_s))
    return Decoded<EncoderEstimates>::reject(RejectReason::kNonFinite);
  return Decoded<EncoderEstimates>::accept(e);
}

// Motor-side torque [Nm]; for the simulated drive.
constexpr Decoded<float> decode_set_input_torque(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kSetInputTorque), kSetInputTorqueDlc, why))
    return Decoded<float>::reject(why);
  const float torque_Nm = get_f32_le<0>(f.data);
  if (!is_finite_f32(torque_Nm)) return Decoded<float>::reject(RejectReason::kNonFinite);
  return Decoded<float>::accept(torque_Nm);
}

constexpr Decoded<Empty> decode_clear_errors(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::id_is(f, Cmd::kClearErrors), kClearErrorsDlc, why))
    return Decoded<Empty>::reject(why);
  return Decoded<Empty>::accept({});
}

}  // namespace fj::protocol::odrive
