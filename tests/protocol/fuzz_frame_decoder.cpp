// libFuzzer target for the frame decoders (built by run_fuzz.sh with clang, ASan and UBSan).
// Input bytes map onto a CanFrame: [0..3] id (u32 LE, any value), [4] flags (low 6 bits: EFF,
// RTR, ERR, FD, BRS and one undefined), [5] dlc (low 4 bits: 0..15), [6..13] data, [14..17] a float for the
// conversions. Besides "no crash, no UB", every input checks the decoders' contracts:
//   - an accepted frame is a standard data frame with id <= 0x7FF and the message's DLC, classic
//     CAN unless it is a link encoder's (whose frame may come as CAN FD, the same 8 bytes);
//   - its floats are finite; a link encoder reading is in range and not flagged invalid;
//   - re-encoding the decoded message for its joint's node reproduces the frame on the wire;
//   - the front-end and the message's own decoder agree; a second decode gives the same result;
//   - FrameDecoder counts exactly one outcome per frame, with a reason that has a description;
//   - the DriveBus of each protocol (CANSimple, CiA 402) answers for a joint it has, stores
//     feedback only from a frame it accepted as feedback, and only finite values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <variant>

#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "frame_decoder.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/protocol/sequence_tracker.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace {

using namespace fj::protocol;
using fj::hal::CanFrame;

[[noreturn]] void fail(const char* what, const CanFrame& f) {
  std::fprintf(stderr, "invariant violated: %s (id=0x%X flags=0x%X dlc=%u)\n", what,
               static_cast<unsigned>(f.id), static_cast<unsigned>(f.flags),
               static_cast<unsigned>(f.dlc));
  std::abort();
}

#define FJ_REQUIRE(cond, frame)      \
  do {                               \
    if (!(cond)) fail(#cond, frame); \
  } while (0)

BusLayout<3> three_joint_layout() {
  BusLayout<3> l;
  l.drive_node_ids = {0x1F, 0x00, 0x07};
  l.link_encoders[0].node_id = 0x3E;
  l.link_encoders[1].node_id = 0x20;
  l.link_encoders[1].min_position_counts = -1'000'000;
  l.link_encoders[1].max_position_counts = 1'000'000;
  l.link_encoders[2].node_id = 0x2A;
  l.link_encoders[2].counts_per_rev = 1u << 20;
  l.link_encoders[2].min_position_counts = INT32_MIN;
  l.link_encoders[2].max_position_counts = INT32_MAX;
  l.link_encoders[2].zero_offset_counts = INT32_MIN;
  return l;
}

template <std::size_t N>
CanFrame reencode(const DecodedFrame& d, const BusLayout<N>& layout, const CanFrame& in) {
  struct Visitor {
    const BusLayout<N>& l;
    const CanFrame& in;
    CanFrame operator()(const Rejected&) const { fail("re-encoding a rejected frame", in); }
    CanFrame operator()(const HeartbeatMsg& m) const {
      return odrive::encode_heartbeat(l.drive_node_ids[m.joint], m.heartbeat);
    }
    CanFrame operator()(const EncoderEstimatesMsg& m) const {
      const auto f = odrive::encode_encoder_estimates(l.drive_node_ids[m.joint], m.estimates);
      FJ_REQUIRE(f.has_value(), in);  // accepted floats are finite, so they re-encode
      return *f;
    }
    CanFrame operator()(const LinkEncoderMsg& m) const {
      return link::encode_link_encoder_state(l.link_encoders[m.joint].node_id, m.state);
    }
    CanFrame operator()(const TorqueCommandMsg& m) const {
      const auto f = odrive::encode_set_input_torque(l.drive_node_ids[m.joint], m.torque_Nm);
      FJ_REQUIRE(f.has_value(), in);
      return *f;
    }
    CanFrame operator()(const AxisStateRequestMsg& m) const {
      return odrive::encode_set_axis_state(l.drive_node_ids[m.joint], m.requested);
    }
    CanFrame operator()(const EstopMsg& m) const {
      return odrive::encode_estop(l.drive_node_ids[m.joint]);
    }
    CanFrame operator()(const ClearErrorsMsg& m) const {
      return odrive::encode_clear_errors(l.drive_node_ids[m.joint]);
    }
  };
  return std::visit(Visitor{layout, in}, d.content);
}

// The message's own decoder must agree with the front-end's verdict.
template <std::size_t N>
void check_own_decoder(const DecodedFrame& d, const BusLayout<N>& layout, const CanFrame& f) {
  if (const auto* m = std::get_if<EncoderEstimatesMsg>(&d.content)) {
    const auto own = odrive::decode_encoder_estimates(f);
    FJ_REQUIRE(own.ok() && *own.get() == m->estimates, f);
    FJ_REQUIRE(is_finite_f32(m->estimates.position_rev), f);
    FJ_REQUIRE(is_finite_f32(m->estimates.velocity_rev_s), f);
  } else if (const auto* t = std::get_if<TorqueCommandMsg>(&d.content)) {
    FJ_REQUIRE(odrive::decode_set_input_torque(f).ok(), f);
    FJ_REQUIRE(is_finite_f32(t->torque_Nm), f);
  } else if (const auto* l = std::get_if<LinkEncoderMsg>(&d.content)) {
    const auto& cfg = layout.link_encoders[l->joint];
    FJ_REQUIRE(link::decode_link_encoder_state(f, cfg).ok(), f);
    FJ_REQUIRE(cfg.position_in_range(l->state.position_counts), f);
    FJ_REQUIRE(l->state.velocity_raw != link::kVelocityInvalidRaw, f);
    FJ_REQUIRE(!l->state.sensor_error(), f);
    // The conversions are defined for every accepted reading (UBSan watches the arithmetic).
    volatile double q = cfg.template position_rad<double>(l->state.position_counts);
    volatile float v = cfg.template velocity_rad_s<float>(l->state.velocity_raw);
    (void)q;
    (void)v;
  } else if (std::holds_alternative<HeartbeatMsg>(d.content)) {
    FJ_REQUIRE(odrive::decode_heartbeat(f).ok(), f);
  }
}

template <std::size_t N>
void check(const CanFrame& f, FrameDecoder<N>& decoder) {
  const RejectCounters before = decoder.counters();
  const DecodedFrame d = decoder.decode(f);
  const DecodedFrame again = classify(f, decoder.layout());
  FJ_REQUIRE(d.content.index() == again.content.index(), f);
  FJ_REQUIRE(d.timestamp_ticks == f.timestamp_ticks, f);

  const RejectCounters& after = decoder.counters();
  if (d.accepted()) {
    FJ_REQUIRE(after.accepted == before.accepted + 1, f);
    FJ_REQUIRE(after.rejected == before.rejected, f);
    FJ_REQUIRE(!f.is_error() && !f.is_extended() && !f.is_rtr(), f);
    FJ_REQUIRE(f.id <= fj::hal::kMaxStandardId && f.dlc <= fj::hal::kMaxClassicDlc, f);
    check_own_decoder(d, decoder.layout(), f);
    CanFrame back = reencode(d, decoder.layout(), f);
    // Unknown flag bits (0x20) are outside the wire format; everything else must match.
    CanFrame wire = f;
    wire.flags = static_cast<std::uint8_t>(wire.flags & fj::hal::kCanFlagMask);
    const auto fd_bits = static_cast<std::uint8_t>(wire.flags & (fj::hal::kCanFlagFd | fj::hal::kCanFlagBrs));
    if (fd_bits != 0) {
      FJ_REQUIRE(std::holds_alternative<LinkEncoderMsg>(d.content) && f.is_fd(), f);
      back.flags = static_cast<std::uint8_t>(back.flags | fd_bits);  // the encoder writes classic
    }
    FJ_REQUIRE(fj::hal::same_on_wire(back, wire), f);
  } else {
    const RejectReason* why = d.reject_reason();
    FJ_REQUIRE(why != nullptr, f);
    const auto i = static_cast<std::size_t>(*why);
    FJ_REQUIRE(i < kRejectReasonCount, f);
    FJ_REQUIRE(std::strcmp(describe(*why), "unknown reject reason") != 0, f);
    FJ_REQUIRE(after.accepted == before.accepted, f);
    FJ_REQUIRE(after.of(*why) == before.of(*why) + 1, f);
    FJ_REQUIRE(after.total_rejected() == before.total_rejected() + 1, f);
  }
}

template <class Drives>
void check_drive_bus(const CanFrame& f, Drives& drives) {
  const auto before = drives.feedback(0).tick + drives.feedback(1).tick;
  const fj::hal::DriveRx rx = drives.receive(f, f.timestamp_ticks);
  FJ_REQUIRE(rx.kind == fj::hal::DriveRxKind::kNotMine || rx.joint < Drives::kDrives, f);
  if (rx.kind == fj::hal::DriveRxKind::kRejected)
    FJ_REQUIRE(std::strcmp(describe(rx.reason), "unknown reject reason") != 0, f);
  if (rx.kind != fj::hal::DriveRxKind::kFeedback)
    FJ_REQUIRE(drives.feedback(0).tick + drives.feedback(1).tick == before, f);
  if (rx.kind == fj::hal::DriveRxKind::kFeedback) {
    const auto& fb = drives.feedback(rx.joint);
    FJ_REQUIRE(fb.valid && is_finite_f32(fb.value.position_rev) && is_finite_f32(fb.value.velocity_rev_s), f);
    FJ_REQUIRE(f.dlc == 8 && !f.is_rtr() && !f.is_extended() && !f.is_error(), f);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint8_t in[18] = {};
  std::memcpy(in, data, size < sizeof in ? size : sizeof in);

  CanFrame f;
  f.id = static_cast<std::uint32_t>(in[0]) | (static_cast<std::uint32_t>(in[1]) << 8) |
         (static_cast<std::uint32_t>(in[2]) << 16) | (static_cast<std::uint32_t>(in[3]) << 24);
  f.flags = static_cast<std::uint8_t>(in[4] & 0x3F);
  f.dlc = static_cast<std::uint8_t>(in[5] & 0x0F);
  std::memcpy(f.data.data(), in + 6, 8);
  f.timestamp_ticks = size;

  static FrameDecoder<2> two(reference_two_joint_layout());
  static FrameDecoder<3> three(three_joint_layout());
  check(f, two);
  check(f, three);
  static odrive::OdriveDriveBus<2> odrives(reference_two_joint_layout().drive_node_ids);
  static cia402::Cia402DriveBus<2> cia402s({1, 2}, {cia402::DriveScaling{}, cia402::DriveScaling{}});
  check_drive_bus(f, odrives);
  check_drive_bus(f, cia402s);

  // A waypoint frame: accepted only when well formed, its position finite and re-encoding to the
  // same bytes; whatever indices arrive, the reference it feeds stays finite and bounded in time.
  static fj::StreamedReference<float, 2> ref{fj::StreamOptions<float>{}};
  static fj::WaypointAssembler<float, 2> assembler{ref};
  const auto w = waypoint::decode(f, waypoint::kDefaultNodeId, 2);
  if (const auto* wp = w.get()) {
    FJ_REQUIRE(is_finite_f32(wp->position_rad) && wp->joint < 2, f);
    CanFrame known = f;  // flag bits without a meaning are ignored by every decoder
    known.flags = static_cast<std::uint8_t>(known.flags & fj::hal::kCanFlagMask);
    FJ_REQUIRE(fj::hal::same_on_wire(waypoint::encode(waypoint::kDefaultNodeId, *wp), known), f);
    assembler.take(*wp);
    const auto s = ref.sample(static_cast<float>(wp->index % 4096u) * 1e-3f);
    FJ_REQUIRE(std::isfinite(s.q_rad(0)) && std::isfinite(s.q_rad(1)) && std::isfinite(s.d4q_rad_s4(0)), f);
  }

  // Pure helpers on arbitrary values: quantisation never returns a value outside its contract,
  // conversions never hit UB (including the float narrowing of absurd values).
  float x = 0.0f;
  std::memcpy(&x, in + 14, sizeof x);
  const std::int16_t raw = link::quantize_velocity(x);
  FJ_REQUIRE(raw == link::kVelocityInvalidRaw ||
                 (raw >= -link::kVelocityMaxRaw && raw <= link::kVelocityMaxRaw),
             f);
  const DriveConversion<double> conv{-12.5, 0.25};
  volatile float motor_Nm = conv.motor_torque_Nm(static_cast<double>(x) * 1e300);
  volatile float rev = conv.motor_position_rev(static_cast<double>(x));
  volatile double rad = conv.joint_position_rad(x);
  (void)motor_Nm;
  (void)rev;
  (void)rad;
  static SequenceTracker seq;
  (void)seq.update(in[6]);
  return 0;
}
