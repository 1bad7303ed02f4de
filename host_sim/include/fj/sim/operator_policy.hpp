#pragma once
// The operator of a long run (the scenario's `operator`, OperatorSpec): the one place where
// fj-sim's firmware path (FirmwarePath) and fj-controller decide when to ask the loop to resume
// from SafeStop or to recover from Fault, so both ask on the same tick.
//
// Contract: call after_tick(now, loop) once after each loop.tick(now) from the first entry into
// Run on. A state entered on tick e (SafeStop, or Fault, also when SafeStop escalated) asks on
// tick e + after (after = round(after_s / period_s), at least 1), then again every `after` ticks
// while the state lasts. The request takes effect at the loop's next tick.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "fj/hal/tick.hpp"
#include "fj/loop/supervisor.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {

class OperatorPolicy {
 public:
  OperatorPolicy(const OperatorSpec& spec, double period_s)
      : resume_after_(ticks(spec.resume_after_s, period_s)), recover_after_(ticks(spec.recover_after_s, period_s)) {}

  bool any() const { return resume_after_ >= 0 || recover_after_ >= 0; }

  template <class Loop>
  void after_tick(Tick now, Loop& loop) {
    const LoopState s = loop.state();
    if (s != state_) {
      state_ = s;
      since_ = now;
    }
    const auto in_state = static_cast<std::int64_t>(now - since_);
    if (s == LoopState::kSafeStop && resume_after_ >= 0 && in_state > 0 && in_state % resume_after_ == 0) {
      loop.request_resume();
      ++resumes_requested_;
    } else if (s == LoopState::kFault && recover_after_ >= 0 && in_state > 0 && in_state % recover_after_ == 0) {
      loop.request_recovery();
      ++recoveries_requested_;
    }
  }

  std::uint64_t resumes_requested() const { return resumes_requested_; }
  std::uint64_t recoveries_requested() const { return recoveries_requested_; }

 private:
  static std::int64_t ticks(double after_s, double period_s) {
    if (after_s < 0) return -1;
    return std::max<std::int64_t>(1, std::llround(after_s / period_s));
  }

  std::int64_t resume_after_, recover_after_;
  LoopState state_ = LoopState::kRun;
  Tick since_ = 0;
  std::uint64_t resumes_requested_ = 0, recoveries_requested_ = 0;
};

}  // namespace fj::sim
