// Writes frames produced by the C++ encoders, for an independent reader of docs/can/flexjoint.dbc:
//   <dir>/frames.log      candump -L format: "(0.001000) vcan0 02E#0000C03F"
//   <dir>/expected.jsonl  one line per frame: the DBC message name and every signal's physical
//                         value in DBC units (rev, rev/s, motor Nm, counts, rad/s, raw integers)
// Before writing, each frame goes through the C++ front-end and must decode to its inputs (or be
// rejected for the documented reason); exit status 1 otherwise. Floats are written with %.17g,
// which is exact for a float widened to double, so the reader can compare with ==.
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include "dbc_dump_writer.hpp"
#include <variant>

#include "frame_decoder.hpp"
#include "fj/protocol/waypoint_frame.hpp"

namespace {

using namespace fj::protocol;
using fj::hal::CanFrame;

constexpr BusLayout<2> kLayout = reference_two_joint_layout();

template <class Msg>
std::optional<Msg> decode_as(const CanFrame& f) {
  const DecodedFrame d = classify(f, kLayout);
  if (const auto* m = std::get_if<Msg>(&d.content)) return *m;
  return std::nullopt;
}

using Writer = fj::test::DbcDumpWriter;
using fj::test::dbc_field;
using fj::test::dbc_num;
std::string num(double v) { return dbc_num(v); }
std::string num(std::int64_t v) { return dbc_num(v); }
std::string field(const char* name, const std::string& value) { return dbc_field(name, value); }

void heartbeats(Writer& w) {
  const odrive::Heartbeat cases[] = {
      {0, odrive::AxisState::kIdle, 0, 0, 0},
      {0, odrive::AxisState::kClosedLoopControl, 0, 0, 0x80},
      {0x0000'4000, odrive::AxisState::kIdle, 1, 0, 0},
      {0xFFFF'FFFF, static_cast<odrive::AxisState>(13), 1, 1, 0x81},
  };
  for (std::uint8_t node = 0; node < 2; ++node)
    for (const auto& hb : cases) {
      const CanFrame f = odrive::encode_heartbeat(node, hb);
      const auto d = decode_as<HeartbeatMsg>(f);
      w.check(d.has_value() && d->joint == node && d->heartbeat == hb, "heartbeat");
      w.add(f, "Drive" + std::to_string(node) + "_Heartbeat",
            field("Axis_Error", num(std::int64_t{hb.axis_error})) + ", " +
                field("Axis_State", num(std::int64_t{static_cast<std::uint8_t>(hb.axis_state)})) +
                ", " + field("Motor_Error_Flag", num(std::int64_t{hb.motor_error()})) + ", " +
                field("Encoder_Error_Flag", num(std::int64_t{hb.encoder_error()})) + ", " +
                field("Controller_Error_Flag", num(std::int64_t{hb.controller_error()})) + ", " +
                field("Trajectory_Done_Flag", num(std::int64_t{hb.trajectory_done()})));
    }
}

void drive_commands(Writer& w) {
  for (std::uint8_t node = 0; node < 2; ++node) {
    const std::string drive = "Drive" + std::to_string(node);
    for (const float t : {0.0f, 1.0f, -0.5f, 0.123456789f, -12.75f, 1e-7f}) {
      const auto f = odrive::encode_set_input_torque(node, t);
      w.check(f.has_value(), "torque encode");
      if (!f) continue;
      const auto d = decode_as<TorqueCommandMsg>(*f);
      w.check(d.has_value() && d->torque_Nm == t, "torque decode");
      w.add(*f, drive + "_Set_Input_Torque", field("Input_Torque", num(double{t})));
    }
    for (const float p : {0.0f, 3.14159f, -250.5f, 1.0e6f})
      for (const float v : {0.0f, -7.25f, 0.001f}) {
        const auto f = odrive::encode_encoder_estimates(node, {p, v});
        w.check(f.has_value(), "estimates encode");
        if (!f) continue;
        const auto d = decode_as<EncoderEstimatesMsg>(*f);
        w.check(d.has_value() && d->estimates.position_rev == p && d->estimates.velocity_rev_s == v,
                "estimates decode");
        w.add(*f, drive + "_Get_Encoder_Estimates",
              field("Pos_Estimate", num(double{p})) + ", " + field("Vel_Estimate", num(double{v})));
      }
    for (const odrive::AxisState s :
         {odrive::AxisState::kIdle, odrive::AxisState::kClosedLoopControl}) {
      const CanFrame f = odrive::encode_set_axis_state(node, s);
      const auto d = decode_as<AxisStateRequestMsg>(f);
      w.check(d.has_value() && d->requested == s, "axis state decode");
      w.add(f, drive + "_Set_Axis_State",
            field("Axis_Requested_State", num(std::int64_t{static_cast<std::uint8_t>(s)})));
    }
    const CanFrame estop = odrive::encode_estop(node);
    w.check(std::holds_alternative<EstopMsg>(classify(estop, kLayout).content), "estop");
    w.add(estop, drive + "_Estop", "");
    const CanFrame clear = odrive::encode_clear_errors(node);
    w.check(std::holds_alternative<ClearErrorsMsg>(classify(clear, kLayout).content), "clear");
    w.add(clear, drive + "_Clear_Errors", "");
  }
}

void link_encoders(Writer& w) {
  const link::LinkEncoderState cases[] = {
      {0, 0, 0, 0},
      {16383, link::quantize_velocity(-1.0f), 255, 0},
      {8192, link::quantize_velocity(32.767f), 17, 0},
      {1, link::quantize_velocity(-32.767f), 200, 0},
      {12345, link::quantize_velocity(0.0076f), 3, link::kStatusSensorError},  // rejected by C++
  };
  for (std::size_t j = 0; j < 2; ++j) {
    const link::LinkEncoderConfig& cfg = kLayout.link_encoders[j];
    for (const auto& s : cases) {
      const CanFrame f = link::encode_link_encoder_state(cfg.node_id, s);
      const DecodedFrame d = classify(f, kLayout);
      if (s.sensor_error()) {
        w.check(d.reject_reason() != nullptr && *d.reject_reason() == RejectReason::kSensorError,
                "link sensor error rejected");
      } else {
        const auto* m = std::get_if<LinkEncoderMsg>(&d.content);
        w.check(m != nullptr && m->joint == j && m->state == s, "link decode");
      }
      w.add(f, "LinkEnc" + std::to_string(j) + "_State",
            field("Position_Counts", num(std::int64_t{s.position_counts})) + ", " +
                field("Velocity", num(cfg.velocity_rad_s<double>(s.velocity_raw))) + ", " +
                field("Sequence", num(std::int64_t{s.sequence})) + ", " +
                field("Sensor_Error", num(std::int64_t{s.sensor_error()})) + ", " +
                field("Status_Reserved", num(std::int64_t{s.status >> 1})));
    }
  }
}

void waypoints(Writer& w) {
  const std::uint32_t indices[] = {0, 1, 123456, 0xFFFFFFFFu};
  const float positions[] = {0.0f, 1.2f, -3.1415927f, 1e-7f, 250.5f};
  for (std::uint8_t j = 0; j < 2; ++j)
    for (const std::uint32_t k : indices)
      for (const float q : positions) {
        const waypoint::Waypoint in{j, k, q};
        const CanFrame f = waypoint::encode(kLayout.waypoint_node_id, in);
        const auto d = waypoint::decode(f, kLayout.waypoint_node_id, 2);
        w.check(d.get() != nullptr && *d.get() == in, "waypoint decode");
        w.add(f, "Waypoint_J" + std::to_string(j),
              field("Index", num(std::int64_t{k})) + ", " + field("Position", num(double{q})));
      }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output-dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  Writer w;
  if (!w.open(dir)) return 2;
  heartbeats(w);
  drive_commands(w);
  link_encoders(w);
  waypoints(w);
  return w.finish();
}
