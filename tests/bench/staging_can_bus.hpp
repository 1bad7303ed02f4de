#pragma once
// A hal::CanBus with a fixed transmit mailbox in front of a simulated-bus endpoint, for timing
// the firmware loop tick alone. send() copies into a fixed array (as an MCU's TX mailboxes or a
// SocketCAN socket buffer would take the frame, without heap); flush() hands the frames to the
// simulated endpoint after the tick, outside the timed interval, at the same virtual time, so
// the rig sees exactly what it would see without the mailbox. receive() and the status calls go
// straight to the endpoint (popping a std::deque frees, never allocates).
#include <array>
#include <cstddef>

#include "fj/hal/can_bus.hpp"

namespace fj::bench {

class StagingCanBus final : public hal::CanBus {
 public:
  // The loop sends at most one frame per drive per tick, plus the supervisor's commands.
  static constexpr std::size_t kMailboxFrames = 64;

  explicit StagingCanBus(hal::CanBus& downstream) : down_(downstream) {}

  hal::IoResult send(const hal::CanFrame& frame) override {
    if (count_ == kMailboxFrames) return hal::IoResult::kBusy;
    mailbox_[count_++] = frame;
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame& frame) override { return down_.receive(frame); }
  hal::BusState bus_state() const override { return down_.bus_state(); }
  std::uint16_t tx_error_count() const override { return down_.tx_error_count(); }
  std::uint16_t rx_error_count() const override { return down_.rx_error_count(); }
  std::uint32_t rx_overrun_count() const override { return down_.rx_overrun_count(); }
  hal::IoResult request_bus_off_recovery() override { return down_.request_bus_off_recovery(); }

  // Frames the downstream refused (kBusy / kError) are counted and dropped.
  void flush() {
    for (std::size_t i = 0; i < count_; ++i)
      if (down_.send(mailbox_[i]) != hal::IoResult::kOk) ++refused_;
    count_ = 0;
  }
  std::size_t refused() const { return refused_; }

 private:
  hal::CanBus& down_;
  std::array<hal::CanFrame, kMailboxFrames> mailbox_{};
  std::size_t count_ = 0;
  std::size_t refused_ = 0;
};

}  // namespace fj::bench
