#include "fj/hal/socketcan/error_frame_state.hpp"

#include <linux/can/error.h>

#include <limits>

namespace fj::hal::socketcan {
namespace {

void saturating_increment(std::uint32_t& n) {
  if (n != std::numeric_limits<std::uint32_t>::max()) ++n;
}

}  // namespace

void apply_error_frame(const CanFrame& f, ErrorFrameState& s) {
  if (!f.is_error()) return;
  saturating_increment(s.error_frames);
  const std::uint32_t cls = f.id;

  if ((cls & CAN_ERR_RESTARTED) != 0) {
    s.state = BusState::kErrorActive;  // the controller rejoined with fresh counters
    s.tx_error_count = 0;
    s.rx_error_count = 0;
  }
  if ((cls & CAN_ERR_CRTL) != 0) {
    const std::uint8_t ctrl = f.data[1];
    if ((ctrl & CAN_ERR_CRTL_RX_OVERFLOW) != 0) saturating_increment(s.controller_rx_overflows);
    if ((ctrl & (CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_PASSIVE)) != 0) {
      s.state = BusState::kErrorPassive;
    } else if ((ctrl & (CAN_ERR_CRTL_ACTIVE | CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_WARNING)) !=
               0) {
      s.state = BusState::kErrorActive;
    }
  }
  if ((cls & CAN_ERR_BUSOFF) != 0) s.state = BusState::kBusOff;
  if ((cls & CAN_ERR_ACK) != 0) saturating_increment(s.no_ack_reports);
  // data[6] TEC, data[7] REC; error frames always have CAN_ERR_DLC (8) bytes.
  if ((cls & CAN_ERR_CNT) != 0 && f.dlc >= 8) {
    s.tx_error_count = f.data[6];
    s.rx_error_count = f.data[7];
  }
}

}  // namespace fj::hal::socketcan
