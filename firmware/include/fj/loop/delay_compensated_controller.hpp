#pragma once
// Any TrackingController with transport-delay compensation in front of it: each step hands the
// law the state a DelayPredictor (fj/loop/delay_predictor.hpp) predicts to the instant the
// command acts, at that instant's run time. The firmware loop takes it as its controller, so
// every law gets it without a change, the serial chains' too. The predictor needs the torque in
// force from each tick on: the loop's last_torque_Nm() (after the limiter) when given with
// take_applied_torque(), else what this controller returned. Inactive (DelayCompensation::kNone),
// every step is the law's own, bit for bit. Allocation-free; the law and the predictor are owned
// by the composition root.
#include <type_traits>

#include "fj/control/tracking_controller.hpp"
#include "fj/loop/delay_predictor.hpp"

namespace fj {

template <TrackingController Law, class Predictor>
class DelayCompensatedController {
 public:
  using T = typename Law::T;
  static constexpr int N = Law::N;
  using Measurement = typename Law::Measurement;
  static_assert(std::is_same_v<typename Predictor::T, T> && Predictor::N == N,
                "the predictor of the law's scalar and joints");

  DelayCompensatedController(Law& law, Predictor& predictor) : law_(law), predictor_(predictor) {}

  /// Context: composition root. `tau_Nm` is read at every step: the torque sent at the previous
  /// tick (the firmware loop's last_torque_Nm(), which outlives this object's use).
  void take_applied_torque(const Vec<T, N>& tau_Nm) { applied_ = &tau_Nm; }

  TorqueCommand<T, N> step(const Measurement& y, const RunTime<T>& t) {
    if (!predictor_.active()) return law_.step(y, t);
    predictor_.record_sent(applied_ != nullptr ? *applied_ : returned_);
    const Measurement p = predictor_.predict(y);
    last_input_ = p;
    const RunTime<T> at = t.exact() ? predictor_.law_time(t.ticks(), t.period_ns()) : t;
    const TorqueCommand<T, N> cmd = law_.step(p, at);
    returned_ = cmd.fault == StepFault::kNone ? cmd.tau_Nm : Vec<T, N>::Zero();
    return cmd;
  }
  // A run start: the law's, and the predictor forgets its history (zero torque before).
  void restart() {
    law_.restart();
    predictor_.reset();
    returned_.setZero();
  }
  ConfigStatus config_status() const {
    return first_error({law_.config_status(), predictor_.config_status()});
  }
  decltype(auto) k_status() const { return law_.k_status(); }
  decltype(auto) trajectory() const { return law_.trajectory(); }
  void blend_start(const Vec<T, N>& q_l_rad, const RunTime<T>& t0, T duration_s) {
    law_.blend_start(q_l_rad, t0, duration_s);
  }
  // The same from the arm's angles and velocities, for the laws that take them.
  void blend_start(const Vec<T, N>& q_l_rad, const Vec<T, N>& dq_l_rad_s, const RunTime<T>& t0,
                   T duration_s, const Vec<T, N>& max_offset_rate_rad_s)
    requires requires(Law& l, const Vec<T, N>& v, const RunTime<T>& r, T d) { l.blend_start(v, v, r, d, v); }
  {
    law_.blend_start(q_l_rad, dq_l_rad_s, t0, duration_s, max_offset_rate_rad_s);
  }
  Vec<T, N> nominal_stiffness_Nm_per_rad() const { return law_.nominal_stiffness_Nm_per_rad(); }
  // What the law evaluated last (for the laws that keep it).
  decltype(auto) last() const
    requires requires(const Law& l) { l.last(); }
  {
    return law_.last();
  }

  const Law& law() const { return law_; }
  const Predictor& predictor() const { return predictor_; }
  // The state the law stepped on at the last active step.
  const Measurement& last_input() const { return last_input_; }

 private:
  Law& law_;
  Predictor& predictor_;
  const Vec<T, N>* applied_ = nullptr;
  Vec<T, N> returned_ = Vec<T, N>::Zero();
  Measurement last_input_{};
};

}  // namespace fj
