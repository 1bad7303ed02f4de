#pragma once
// A test and fuzzing utility, not used by the loop (which decodes in its DriveBus and
// JointFeedback): the front-end for every received frame of a CANSimple bus with flexjoint link
// encoders. It classifies a frame by id against the bus layout, validates it with the message's
// decoder, and returns a tagged result. A rejected frame carries only its reason (std::variant:
// no way to read a value from it). FrameDecoder also counts.
//
// Check order (first failure wins): error frame, extended id, RTR, id unknown for this layout,
// DLC, then payload (non-finite float, out-of-range integer, sensor-error flag).
#include <cstddef>
#include <cstdint>
#include <variant>

#include "fj/hal/can_frame.hpp"
#include "fj/hal/tick.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/protocol/reject_counters.hpp"
#include "fj/protocol/reject_reason.hpp"

namespace fj::protocol {

// `joint` is the index into BusLayout, not a node id.
struct Rejected {
  RejectReason reason = RejectReason::kUnknownId;
};
struct HeartbeatMsg {
  std::size_t joint;
  odrive::Heartbeat heartbeat;
};
struct EncoderEstimatesMsg {
  std::size_t joint;
  odrive::EncoderEstimates estimates;
};
struct LinkEncoderMsg {
  std::size_t joint;
  link::LinkEncoderState state;
};
struct TorqueCommandMsg {
  std::size_t joint;
  float torque_Nm;  // motor side, as on the wire
};
struct AxisStateRequestMsg {
  std::size_t joint;
  odrive::AxisState requested;
};
struct EstopMsg {
  std::size_t joint;
};
struct ClearErrorsMsg {
  std::size_t joint;
};

using FrameContent = std::variant<Rejected, HeartbeatMsg, EncoderEstimatesMsg, LinkEncoderMsg,
                                  TorqueCommandMsg, AxisStateRequestMsg, EstopMsg, ClearErrorsMsg>;

struct DecodedFrame {
  FrameContent content;
  Tick timestamp_ticks = 0;  // the CanFrame's receive timestamp

  constexpr bool accepted() const { return !std::holds_alternative<Rejected>(content); }
  // The reason, for a rejected frame; nullptr for an accepted one.
  constexpr const RejectReason* reject_reason() const {
    const auto* r = std::get_if<Rejected>(&content);
    return r != nullptr ? &r->reason : nullptr;
  }
};

namespace detail {

template <class Value, class Make>
constexpr FrameContent wrap(const Decoded<Value>& d, Make make) {
  if (const Value* v = d.get()) return FrameContent{make(*v)};
  return FrameContent{Rejected{d.reason()}};
}

constexpr FrameContent classify_drive_frame(const hal::CanFrame& f, std::size_t j) {
  switch (static_cast<odrive::Cmd>(odrive::cmd_of(f.id))) {
    case odrive::Cmd::kHeartbeat:
      return wrap(odrive::decode_heartbeat(f), [j](const odrive::Heartbeat& v) {
        return HeartbeatMsg{j, v};
      });
    case odrive::Cmd::kGetEncoderEstimates:
      return wrap(odrive::decode_encoder_estimates(f), [j](const odrive::EncoderEstimates& v) {
        return EncoderEstimatesMsg{j, v};
      });
    case odrive::Cmd::kSetInputTorque:
      return wrap(odrive::decode_set_input_torque(f), [j](float v) {
        return TorqueCommandMsg{j, v};
      });
    case odrive::Cmd::kSetAxisState:
      return wrap(odrive::decode_set_axis_state(f), [j](odrive::AxisState v) {
        return AxisStateRequestMsg{j, v};
      });
    case odrive::Cmd::kEstop:
      return wrap(odrive::decode_estop(f), [j](const odrive::Empty&) { return EstopMsg{j}; });
    case odrive::Cmd::kClearErrors:
      return wrap(odrive::decode_clear_errors(f),
                  [j](const odrive::Empty&) { return ClearErrorsMsg{j}; });
  }
  return Rejected{RejectReason::kUnknownId};  // a CANSimple command this bus does not use
}

}  // namespace detail

// Pure: the classification of one frame. Precondition: layout.validate().ok().
template <std::size_t N>
constexpr DecodedFrame classify(const hal::CanFrame& f, const BusLayout<N>& layout) {
  DecodedFrame out{Rejected{}, f.timestamp_ticks};
  if (f.is_error()) {
    out.content = Rejected{RejectReason::kErrorFrame};
  } else if (f.is_extended()) {
    out.content = Rejected{RejectReason::kExtendedId};
  } else if (f.is_rtr()) {
    out.content = Rejected{RejectReason::kRtr};
  } else if (f.id <= hal::kMaxStandardId) {
    const std::uint8_t node = odrive::node_of(f.id);
    for (std::size_t j = 0; j < N; ++j) {
      if (node == layout.drive_node_ids[j]) {
        out.content = detail::classify_drive_frame(f, j);
        return out;
      }
      if (f.id == link::state_can_id(layout.link_encoders[j].node_id)) {
        out.content = detail::wrap(link::decode_link_encoder_state(f, layout.link_encoders[j]),
                                   [j](const link::LinkEncoderState& v) {
                                     return LinkEncoderMsg{j, v};
                                   });
        return out;
      }
    }
    out.content = Rejected{RejectReason::kUnknownId};
  } else {
    out.content = Rejected{RejectReason::kUnknownId};
  }
  return out;
}

// classify() plus counting. One per receiving node (the host loop, each simulated drive).
template <std::size_t N>
class FrameDecoder {
 public:
  // Precondition: layout.validate().ok() (checked once by the composition root).
  constexpr explicit FrameDecoder(const BusLayout<N>& layout) : layout_(layout) {}

  constexpr DecodedFrame decode(const hal::CanFrame& f) {
    DecodedFrame d = classify(f, layout_);
    if (const RejectReason* why = d.reject_reason())
      counters_.count_rejected(*why);
    else
      counters_.count_accepted();
    return d;
  }

  constexpr const RejectCounters& counters() const { return counters_; }
  constexpr const BusLayout<N>& layout() const { return layout_; }
  constexpr void reset_counters() { counters_ = {}; }

 private:
  BusLayout<N> layout_;
  RejectCounters counters_;
};

}  // namespace fj::protocol
