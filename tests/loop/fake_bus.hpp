#pragma once
// A scripted CanBus for loop unit tests: fixed-size queues (no heap, so the loop's tick can be
// run under the allocation trap), a settable bus state, and a record of sent frames.
#include <array>
#include <cstddef>

#include "fj/hal/can_bus.hpp"

namespace fj::test {

class FakeBus final : public hal::CanBus {
 public:
  static constexpr std::size_t kDepth = 256;

  hal::IoResult send(const hal::CanFrame& f) override {
    if (state_ == hal::BusState::kBusOff) return hal::IoResult::kError;
    if (sent_count_ == kDepth) return hal::IoResult::kBusy;
    sent_[sent_count_++] = f;
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame& f) override {
    if (rx_head_ == rx_tail_) return hal::IoResult::kBusy;
    f = rx_[rx_head_++ % kDepth];
    return hal::IoResult::kOk;
  }
  hal::BusState bus_state() const override { return state_; }
  std::uint16_t tx_error_count() const override { return 0; }
  std::uint16_t rx_error_count() const override { return 0; }
  std::uint32_t rx_overrun_count() const override { return 0; }
  hal::IoResult request_bus_off_recovery() override {
    ++recovery_requests;
    state_ = hal::BusState::kErrorActive;
    return hal::IoResult::kOk;
  }

  void push(const hal::CanFrame& f) { rx_[rx_tail_++ % kDepth] = f; }
  void set_state(hal::BusState s) { state_ = s; }
  // Frames sent since the last clear_sent().
  std::size_t sent_count() const { return sent_count_; }
  const hal::CanFrame& sent(std::size_t i) const { return sent_[i]; }
  void clear_sent() { sent_count_ = 0; }

  int recovery_requests = 0;

 private:
  std::array<hal::CanFrame, kDepth> rx_{};
  std::array<hal::CanFrame, kDepth> sent_{};
  std::size_t rx_head_ = 0, rx_tail_ = 0, sent_count_ = 0;
  hal::BusState state_ = hal::BusState::kErrorActive;
};

}  // namespace fj::test
