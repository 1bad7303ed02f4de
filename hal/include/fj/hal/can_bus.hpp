#pragma once
// The CAN transport seen by the firmware: one classic CAN controller, non-blocking.
// A small virtual interface: it sits on a boundary path (a handful of calls per tick), exactly
// one backend is linked per binary (SocketCAN, the MCU's controller, the host simulator).
// Call contexts are defined in fj/hal/call_contexts.hpp.
#include <cstdint>

#include "fj/hal/can_frame.hpp"
#include "fj/hal/io_result.hpp"

namespace fj::hal {

// ISO 11898-1 fault confinement state. Stable numbers.
enum class BusState : std::uint8_t {
  kErrorActive = 0,   // TEC and REC < 128: normal operation
  kErrorPassive = 1,  // TEC or REC >= 128: still sends, but cannot signal errors actively
  kBusOff = 2,        // TEC >= 256: the controller has left the bus until recovery
};

constexpr const char* describe(BusState s) {
  switch (s) {
    case BusState::kErrorActive:
      return "error-active";
    case BusState::kErrorPassive:
      return "error-passive";
    case BusState::kBusOff:
      return "bus-off";
  }
  return "unknown bus state";
}

class CanBus {
 public:
  /// Context: loop (also background before the loop starts). Queues `frame` for transmission
  /// and returns at once. kOk: queued; kBusy: transmit queue full, nothing queued (the caller
  /// decides whether to retry this tick); kError: bus-off or the frame is not well formed
  /// (is_well_formed() false). Never blocks, never allocates.
  virtual IoResult send(const CanFrame& frame) = 0;

  /// Context: loop (also background before the loop starts). Moves the oldest received frame,
  /// with its receive timestamp, into `frame`. kOk: `frame` written; kBusy: queue empty,
  /// `frame` untouched; kError: controller failure, `frame` untouched. Frames come out in
  /// arrival order. Never blocks, never allocates.
  virtual IoResult receive(CanFrame& frame) = 0;

  /// Context: any. The controller's fault confinement state as of its last status update.
  virtual BusState bus_state() const = 0;

  /// Context: any. Transmit error counter (TEC, 0..255; the controller is bus-off past 255).
  virtual std::uint16_t tx_error_count() const = 0;

  /// Context: any. Receive error counter (REC, 0..255 as reported by the controller).
  virtual std::uint16_t rx_error_count() const = 0;

  /// Context: any. Frames dropped since start-up because the receive queue was full (SocketCAN
  /// SO_RXQ_OVFL, an MCU FIFO overrun flag). Monotonic, saturates at its maximum.
  virtual std::uint32_t rx_overrun_count() const = 0;

  /// Context: loop or background. Asks the controller to leave bus-off (it rejoins after
  /// 128 x 11 recessive bits). kOk: request accepted or not needed; kBusy: recovery already in
  /// progress; kError: this backend cannot recover on request (e.g. SocketCAN without
  /// privileges; configure `restart-ms` instead). Non-blocking.
  virtual IoResult request_bus_off_recovery() = 0;

 protected:
  CanBus() = default;
  CanBus(const CanBus&) = default;
  CanBus& operator=(const CanBus&) = default;
  ~CanBus() = default;  // not deleted through the interface: objects live in the composition root
};

}  // namespace fj::hal
