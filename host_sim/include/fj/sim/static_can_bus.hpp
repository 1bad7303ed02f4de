#pragma once
// An ideal classic CAN wire in fixed storage: the heap-free counterpart of SimCanBus's ideal
// wire (bitrate_bps 0, no latency, no loss), for simulated hardware that must run where there
// is no heap, i.e. on the target in the PIL image (tests/pil/src/pil_main.cpp).
//
// Semantics, the same as SimCanBus on its ideal wire: a frame sent on one endpoint reaches
// every OTHER endpoint whose receive is enabled and whose acceptance filter passes it
// ((id & mask) == (filter_id & mask)), never the sender, in global send order, at once, with
// timestamp_ticks = the bus's virtual time now_us() (1 tick = 1 us). Time moves only in
// advance_to() (never backwards: an earlier time is ignored). A full receive queue
// (kQueueDepth frames) loses the frame for that endpoint and counts an overrun. No error
// states: every endpoint is error-active with TEC = REC = 0.
//
// Capacity: at most kMaxEndpoints endpoints; attach() past that returns a detached endpoint
// (send() returns kError, receive() kBusy) and attach_overflows() counts it, so a too-small bus
// shows as config_status() not ok instead of writing out of bounds.
//
// Contexts: each endpoint's receive queue is single-producer single-consumer (an atomic head
// and tail, acquire/release): every sender to one endpoint must run in one context, and that
// endpoint's receive() in one context (possibly another, e.g. the loop interrupt receives what
// the background sends). advance_to() and the filter setters must not race with send(); the PIL
// image serialises them with its tick handshake. Never allocates, never throws, never blocks.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"

namespace fj::sim {

template <std::size_t kMaxEndpoints, std::size_t kQueueDepth>
class StaticCanBus {
  static_assert(kMaxEndpoints >= 2, "a bus needs two nodes");
  static_assert(kQueueDepth >= 2 && (kQueueDepth & (kQueueDepth - 1)) == 0,
                "the queue depth must be a power of two (free-running indices)");

 public:
  struct Counters {
    std::uint32_t rx_overruns = 0;  // frames lost for this endpoint: its queue was full
    std::uint32_t tx_sent = 0;      // frames this endpoint put on the wire
    std::uint32_t tx_errors = 0;    // send() refused: malformed frame or detached endpoint
  };

  class Endpoint final : public hal::CanBus {
   public:
    Endpoint(const Endpoint&) = delete;
    Endpoint& operator=(const Endpoint&) = delete;

    /// Context: this endpoint's sender. kOk: delivered to every accepting endpoint (a full one
    /// counts an overrun); kError: !hal::is_well_formed(frame) or a detached endpoint.
    hal::IoResult send(const hal::CanFrame& frame) override {
      if (bus_ == nullptr || !hal::is_well_formed(frame)) {
        ++counters_.tx_errors;
        return hal::IoResult::kError;
      }
      hal::CanFrame stamped = frame;
      stamped.timestamp_ticks = bus_->now_us_;
      for (std::size_t i = 0; i < bus_->attached_; ++i) {
        Endpoint& to = bus_->endpoints_[i];
        if (&to != this && to.accepts(stamped)) to.push(stamped);
      }
      ++counters_.tx_sent;
      return hal::IoResult::kOk;
    }
    /// Context: this endpoint's receiver. Oldest delivered frame; kBusy when none.
    hal::IoResult receive(hal::CanFrame& frame) override {
      const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
      if (head_.load(std::memory_order_acquire) == tail) return hal::IoResult::kBusy;
      frame = queue_[tail & kMask];
      tail_.store(tail + 1, std::memory_order_release);
      return hal::IoResult::kOk;
    }
    hal::BusState bus_state() const override { return hal::BusState::kErrorActive; }
    std::uint16_t tx_error_count() const override { return 0; }
    std::uint16_t rx_error_count() const override { return 0; }
    std::uint32_t rx_overrun_count() const override { return counters_.rx_overruns; }
    hal::IoResult request_bus_off_recovery() override { return hal::IoResult::kOk; }

    const char* name() const { return name_; }
    const Counters& counters() const { return counters_; }
    std::size_t rx_pending() const {
      return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
    }

   private:
    friend class StaticCanBus;
    static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(kQueueDepth - 1);
    Endpoint() = default;

    bool accepts(const hal::CanFrame& f) const {
      return receives_ && (f.id & filter_mask_) == (filter_id_ & filter_mask_);
    }
    void push(const hal::CanFrame& f) {
      const std::uint32_t head = head_.load(std::memory_order_relaxed);
      if (head - tail_.load(std::memory_order_acquire) >= kQueueDepth) {
        ++counters_.rx_overruns;
        return;
      }
      queue_[head & kMask] = f;
      head_.store(head + 1, std::memory_order_release);
    }

    StaticCanBus* bus_ = nullptr;  // null: detached
    const char* name_ = "";
    std::array<hal::CanFrame, kQueueDepth> queue_{};
    std::atomic<std::uint32_t> head_{0};  // written by the producer context only
    std::atomic<std::uint32_t> tail_{0};  // written by the consumer context only
    std::uint32_t filter_id_ = 0;
    std::uint32_t filter_mask_ = 0;  // 0: accept everything
    bool receives_ = true;
    Counters counters_;
  };

  StaticCanBus() = default;
  StaticCanBus(const StaticCanBus&) = delete;
  StaticCanBus& operator=(const StaticCanBus&) = delete;

  /// Start-up only. `name` must have static storage (it is kept, not copied).
  Endpoint& attach(const char* name) {
    if (attached_ == kMaxEndpoints) {
      ++attach_overflows_;
      return detached_;
    }
    Endpoint& e = endpoints_[attached_++];
    e.bus_ = this;
    e.name_ = name;
    return e;
  }
  void set_acceptance_filter(Endpoint& endpoint, std::uint32_t id, std::uint32_t mask) {
    endpoint.filter_id_ = id;
    endpoint.filter_mask_ = mask;
  }
  void set_receive_enabled(Endpoint& endpoint, bool enabled) { endpoint.receives_ = enabled; }

  void advance_to(std::uint64_t now_us) {
    if (now_us > now_us_) now_us_ = now_us;
  }
  std::uint64_t now_us() const { return now_us_; }

  std::size_t attached() const { return attached_; }
  std::uint32_t attach_overflows() const { return attach_overflows_; }
  ConfigStatus config_status() const {
    if (attach_overflows_ != 0) return {ConfigError::kOutOfRange, "static_can_bus.endpoints"};
    return {};
  }

 private:
  std::array<Endpoint, kMaxEndpoints> endpoints_{};
  Endpoint detached_{};
  std::size_t attached_ = 0;
  std::uint32_t attach_overflows_ = 0;
  std::uint64_t now_us_ = 0;
};

}  // namespace fj::sim
