#pragma once
// The bus state and error counters a SocketCAN socket learns from error frames (linux/can/error.h).
// Pure: no kernel needed, so it is tested on any host.
#include <cstdint>

#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"

namespace fj::hal::socketcan {

struct ErrorFrameState {
  BusState state = BusState::kErrorActive;
  std::uint16_t tx_error_count = 0;
  std::uint16_t rx_error_count = 0;
  std::uint32_t controller_rx_overflows = 0;  // CAN_ERR_CRTL_RX_OVERFLOW reports (saturating)
  std::uint32_t error_frames = 0;             // every error frame applied (saturating)
  std::uint32_t no_ack_reports = 0;           // CAN_ERR_ACK: nobody acknowledged our frame
};

// Updates `s` from one error frame as from_linux_frame() gives it: is_error() set, `id` holding
// the CAN_ERR_* class bits, data[1] the controller status, data[6]/data[7] TEC/REC when the
// class has CAN_ERR_CNT. The state follows the kernel's reports: CAN_ERR_BUSOFF -> bus-off;
// CAN_ERR_CRTL with *_PASSIVE -> error-passive, with *_WARNING or CAN_ERR_CRTL_ACTIVE ->
// error-active (warning is still error-active in ISO 11898-1); CAN_ERR_RESTARTED -> error-active
// with both counters 0 unless the frame carries counts. Frames without the error flag are ignored.
void apply_error_frame(const CanFrame& f, ErrorFrameState& s);

}  // namespace fj::hal::socketcan
