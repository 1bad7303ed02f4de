#pragma once
// Per-joint torque saturation and slew limit, applied to every command that leaves the loop:
//   tau = clamp(tau_cmd, -limit, +limit), then |tau - tau_prev| <= slew_Nm_per_s * T.
// Reports whether either limit acted this tick (the limiting faults 100 and 101).
#include <algorithm>

#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
class TorqueLimiter {
 public:
  struct Result {
    Vec<T, N> tau_Nm = Vec<T, N>::Zero();
    bool saturated = false;
    bool slew_limited = false;
  };

  void configure(const Vec<T, N>& limit_Nm, const Vec<T, N>& slew_Nm_per_s, T period_s) {
    limit_Nm_ = limit_Nm;
    max_step_Nm_ = slew_Nm_per_s * period_s;
  }

  // The last torque sent is the reference for the slew limit; zero after reset.
  void reset() { previous_Nm_.setZero(); }

  Result apply(const Vec<T, N>& tau_cmd_Nm) {
    Result r;
    for (int i = 0; i < N; ++i) {
      T v = std::clamp(tau_cmd_Nm(i), -limit_Nm_(i), limit_Nm_(i));
      if (v != tau_cmd_Nm(i)) r.saturated = true;
      const T lo = previous_Nm_(i) - max_step_Nm_(i);
      const T hi = previous_Nm_(i) + max_step_Nm_(i);
      const T w = std::clamp(v, lo, hi);
      if (w != v) r.slew_limited = true;
      r.tau_Nm(i) = w;
    }
    previous_Nm_ = r.tau_Nm;
    return r;
  }

  const Vec<T, N>& previous_Nm() const { return previous_Nm_; }

 private:
  Vec<T, N> limit_Nm_ = Vec<T, N>::Zero();
  Vec<T, N> max_step_Nm_ = Vec<T, N>::Zero();
  Vec<T, N> previous_Nm_ = Vec<T, N>::Zero();
};

}  // namespace fj
