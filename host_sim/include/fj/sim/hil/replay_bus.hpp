#pragma once
// A hal::CanBus that plays back logged frames: receive() hands out, in order, the frames whose
// time (microseconds since the replay's origin) is at or before the time set with advance_to().
// send() goes nowhere: it counts and returns kOk. Never bus-off. Host-only.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fj/hal/can_bus.hpp"
#include "fj/sim/hil/candump_log.hpp"

namespace fj::sim::hil {

class ReplayBus final : public hal::CanBus {
 public:
  /// `frames` in time order, times relative to `origin_us`; the span must outlive the bus.
  ReplayBus(std::span<const LoggedFrame> frames, std::int64_t origin_us) : frames_(frames), origin_us_(origin_us) {}

  void advance_to(std::int64_t t_us) { now_us_ = t_us; }
  bool exhausted() const { return next_ >= frames_.size(); }

  hal::IoResult send(const hal::CanFrame&) override {
    ++frames_sent_;
    return hal::IoResult::kOk;
  }
  hal::IoResult receive(hal::CanFrame& f) override {
    if (next_ >= frames_.size() || frames_[next_].time_us - origin_us_ > now_us_) return hal::IoResult::kBusy;
    f = frames_[next_].frame;
    f.timestamp_ticks = static_cast<Tick>(frames_[next_].time_us - origin_us_);
    ++next_;
    return hal::IoResult::kOk;
  }
  hal::BusState bus_state() const override { return hal::BusState::kErrorActive; }
  std::uint16_t tx_error_count() const override { return 0; }
  std::uint16_t rx_error_count() const override { return 0; }
  std::uint32_t rx_overrun_count() const override { return 0; }
  hal::IoResult request_bus_off_recovery() override { return hal::IoResult::kOk; }

  std::uint64_t frames_sent() const { return frames_sent_; }
  std::size_t frames_fed() const { return next_; }

 private:
  std::span<const LoggedFrame> frames_;
  std::int64_t origin_us_;
  std::int64_t now_us_ = 0;
  std::size_t next_ = 0;
  std::uint64_t frames_sent_ = 0;
};

}  // namespace fj::sim::hil
