#pragma once
// Transport-delay compensation for the firmware loop (Smith-predictor style). The feedback a
// tick reads is older than the tick, and the torque it sends acts later than the tick:
//   - the link sample is the state link_age_ticks periods before the tick that reads it, the
//     motor sample motor_age_ticks before (CiA 402: the motor's TPDO carries the state at the
//     last SYNC, one period; on a serialised CAN bus every frame published at t is read at t + 1);
//   - the torque sent at tick k acts from k + command_delay_s[j] (the frame's time on the wire,
//     rounded to the predictor's substeps) to the next one's.
// Every Run tick, predict() assembles the state at t - D (D = the larger age; the fresher of
// link and motor is taken from the tick that read the state at t - D), integrates the model
// over [t - D, t + c] with the torques already sent where each joint's was in force, and returns
// the state at t + c, the instant the command computed now starts to act (c: the mean of the
// joints' command delays, in substeps). law_time() is the run time at t + c, so that the law
// compares the predicted state with the reference at the same instant. The law then sees the
// arm as on an ideal wire, up to the prediction's error.
//
// The integration holds M(q) and C(q, q') q' + g(q) at the state at t - D (one mass matrix,
// one Cholesky factor, one bias per tick) and integrates the springs and motors exactly as the
// model has them: q'' = M0^-1 (K (theta - q) - b0), J theta'' = u - K (theta - q), RK4 at
// `substeps` steps per period. 1.3 ms ahead on the paper's arm, links at up to 2 rad/s, it errs by
// 5e-8 rad and 1.2e-4 rad/s (tests/unit/delay_predictor_test.cpp, against the plant), below a
// 2^20-count link encoder's 6e-6 rad and the link velocity frame's 1e-3 rad/s.
// Friction, external torques and the drives' torque quantisation are not modelled.
// Allocation-free, templated on the model's scalar, bounded: at most (kMaxFeedbackAgeTicks + 1)
// * kMaxPredictionSubsteps RK4 steps of four N x N triangular solve pairs each.
#include <array>
#include <cstdint>

#include <Eigen/Cholesky>

#include "fj/config_status.hpp"
#include "fj/control/measurement.hpp"
#include "fj/hal/tick.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/trajectory/run_time.hpp"

namespace fj {

enum class DelayCompensation : std::uint8_t {
  kNone = 0,     // the law gets the feedback as read
  kPredict = 1,  // the law gets the state predicted to the instant its command acts
};

constexpr const char* describe(DelayCompensation d) {
  return d == DelayCompensation::kPredict ? "predict" : "none";
}

inline constexpr std::uint32_t kMaxFeedbackAgeTicks = 3;
inline constexpr std::uint32_t kMaxPredictionSubsteps = 16;

template <class T, int N>
struct DelayOptions {
  DelayCompensation mode = DelayCompensation::kNone;
  std::uint32_t link_age_ticks = 0;   // <= kMaxFeedbackAgeTicks
  std::uint32_t motor_age_ticks = 0;  // <= kMaxFeedbackAgeTicks
  // Per joint, in [0, period_s): from the tick's send to the drive applying the torque.
  Vec<T, N> command_delay_s = Vec<T, N>::Zero();
  // RK4 steps per period, 1..kMaxPredictionSubsteps; the period in ns must be a multiple of it.
  std::uint32_t substeps = 4;

  ConfigStatus validate(T period_s) const {
    if (link_age_ticks > kMaxFeedbackAgeTicks || motor_age_ticks > kMaxFeedbackAgeTicks)
      return {ConfigError::kOutOfRange, "loop.feedback_age_ticks (at most 3)"};
    if (substeps < 1 || substeps > kMaxPredictionSubsteps)
      return {ConfigError::kOutOfRange, "loop.prediction_substeps (1..16)"};
    for (int j = 0; j < N; ++j)
      if (!(command_delay_s(j) >= T(0) && command_delay_s(j) < period_s))  // NaN fails
        return {ConfigError::kOutOfRange, "loop.command_delay_s (in [0, period_s))"};
    return {};
  }
};

template <FlexibleJointModel Model>
class DelayPredictor {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Measurement = JointMeasurement<T, N>;
  using Options = DelayOptions<T, N>;

  /// Context: composition root. `model` is the law's nominal model (kept by value).
  DelayPredictor(const Model& model, const Options& options, T period_s)
      : model_(model), opt_(options), period_s_(period_s) {
    for (auto& u : sent_) u.setZero();
    config_ = first_error({check_finite_positive(period_s, "loop.period_s"), options.validate(period_s)});
    if (!config_.ok()) return;
    const auto s = static_cast<T>(opt_.substeps);
    T sum = T(0);
    for (int j = 0; j < N; ++j) {
      // Rounded to whole substeps, at most substeps - 1 (a delay below the period).
      const T d = opt_.command_delay_s(j) / period_s * s + T(0.5);
      std::uint32_t c = d > T(0) ? static_cast<std::uint32_t>(d) : 0u;
      if (c >= opt_.substeps) c = opt_.substeps - 1;
      command_substeps_[static_cast<std::size_t>(j)] = c;
      sum += static_cast<T>(c);
    }
    target_substeps_ = static_cast<std::uint32_t>(sum / T(N) + T(0.5));
    depth_ = opt_.link_age_ticks > opt_.motor_age_ticks ? opt_.link_age_ticks : opt_.motor_age_ticks;
    reset();
  }

  ConfigStatus config_status() const { return config_; }
  bool active() const { return opt_.mode == DelayCompensation::kPredict; }
  const Options& options() const { return opt_; }
  // Whether the law's time moves off the tick (a command delay of at least half a substep).
  std::uint32_t target_substeps() const { return target_substeps_; }
  std::uint32_t horizon_substeps() const { return depth_ * opt_.substeps + target_substeps_; }
  /// Context: composition root. A period in ns the substeps must divide.
  ConfigStatus check_period_ns(std::uint32_t period_ns) const {
    if (target_substeps_ != 0 && period_ns % opt_.substeps != 0)
      return {ConfigError::kOutOfRange, "loop.prediction_substeps (must divide the period in ns)"};
    return {};
  }

  /// Context: loop, at a run start: forget the feedback history; the torque in force before was
  /// zero (the loop sends zero torque outside Run).
  void reset() {
    history_count_ = 0;
    for (auto& u : sent_) u.setZero();
  }

  /// Context: loop, every tick after the controller: the joint-side torque in force from this
  /// tick on (what the loop sent, or zero).
  void record_sent(const Vec<T, N>& tau_Nm) {
    sent_head_ = (sent_head_ + 1) % kSent;
    sent_[sent_head_] = tau_Nm;
  }

  /// Context: loop, in Run, once per tick: `y` as read this tick. Returns the state predicted to
  /// the command's instant (y itself when inactive or the horizon is zero).
  Measurement predict(const Measurement& y) {
    push(y);
    if (!active() || horizon_substeps() == 0) return y;
    // The state at t - D: the link from the tick that read it (D - link_age ticks ago), likewise
    // the motor; early in a run, the oldest tick there is.
    const Measurement& yl = past(depth_ - opt_.link_age_ticks);
    const Measurement& ym = past(depth_ - opt_.motor_age_ticks);
    x_.q = yl.ql_rad;
    x_.dq = yl.dql_rad_s;
    x_.th = ym.qm_rad;
    x_.dth = ym.dqm_rad_s;
    llt_.compute(model_.inertia(x_.q));
    if (llt_.info() != Eigen::Success) return y;
    b0_ = bias_force(model_, x_.q, x_.dq);
    const T h = period_s_ / static_cast<T>(opt_.substeps);
    const auto s_count = static_cast<std::int64_t>(opt_.substeps);
    const std::uint32_t steps = horizon_substeps();
    for (std::uint32_t s = 0; s < steps; ++s) {
      // Joint j's torque at substep s (time t - D + s h): the one sent at tick
      // t - D + floor((s - c_j) / substeps), i.e. `back` ticks before this one (at least 1:
      // this tick's own torque is not known yet; past its delay the last one is held).
      for (int j = 0; j < N; ++j) {
        const std::int64_t rel = static_cast<std::int64_t>(s) -
                                 static_cast<std::int64_t>(command_substeps_[static_cast<std::size_t>(j)]);
        const std::int64_t fl = rel >= 0 ? rel / s_count : -((-rel + s_count - 1) / s_count);
        std::int64_t back = static_cast<std::int64_t>(depth_) - fl;
        if (back < 1) back = 1;
        u_(j) = sent(static_cast<std::uint32_t>(back))(j);
      }
      rk4_step(h);
    }
    Measurement p;
    p.ql_rad = x_.q;
    p.dql_rad_s = x_.dq;
    p.qm_rad = x_.th;
    p.dqm_rad_s = x_.dth;
    return p;
  }

  /// The law's run time for the tick `run_ticks` after the run's start: t + c, exact.
  RunTime<T> law_time(Tick run_ticks, std::uint32_t period_ns) const {
    if (!active() || target_substeps_ == 0) return RunTime<T>::of_ticks(run_ticks, period_ns);
    return RunTime<T>::of_ticks(run_ticks * opt_.substeps + target_substeps_, period_ns / opt_.substeps);
  }

 private:
  struct State {
    Vec<T, N> q = Vec<T, N>::Zero(), dq = Vec<T, N>::Zero(), th = Vec<T, N>::Zero(),
              dth = Vec<T, N>::Zero();
  };
  static constexpr std::uint32_t kHistory = kMaxFeedbackAgeTicks + 1;
  static constexpr std::uint32_t kSent = kMaxFeedbackAgeTicks + 2;

  void push(const Measurement& y) {
    head_ = (head_ + 1) % kHistory;
    history_[head_] = y;
    if (history_count_ < kHistory) ++history_count_;
  }
  // The measurement read `ago` ticks before this one (clamped to the oldest kept).
  const Measurement& past(std::uint32_t ago) const {
    if (ago + 1 > history_count_) ago = history_count_ - 1;
    return history_[(head_ + kHistory - ago) % kHistory];
  }
  // The torque sent `back` >= 1 ticks before this one (record_sent of the previous tick is 1).
  const Vec<T, N>& sent(std::uint32_t back) const { return sent_[(sent_head_ + kSent + 1 - back) % kSent]; }

  // d/dt of (q, q', theta, theta') with M and the bias frozen; into k.
  void derivative(const State& x, State& k) const {
    const Vec<T, N> spring = model_.stiffness_Nm_per_rad.cwiseProduct(x.th - x.q);
    k.q = x.dq;
    k.dq = llt_.solve(spring - b0_);
    k.th = x.dth;
    k.dth = (u_ - spring).cwiseQuotient(model_.motor_inertia_kgm2);
  }
  static void axpy(State& out, const State& x, T a, const State& k) {
    out.q = x.q + a * k.q;
    out.dq = x.dq + a * k.dq;
    out.th = x.th + a * k.th;
    out.dth = x.dth + a * k.dth;
  }
  void rk4_step(T h) {
    derivative(x_, k1_);
    axpy(tmp_, x_, h / T(2), k1_);
    derivative(tmp_, k2_);
    axpy(tmp_, x_, h / T(2), k2_);
    derivative(tmp_, k3_);
    axpy(tmp_, x_, h, k3_);
    derivative(tmp_, k4_);
    const T w = h / T(6);
    x_.q += w * (k1_.q + T(2) * k2_.q + T(2) * k3_.q + k4_.q);
    x_.dq += w * (k1_.dq + T(2) * k2_.dq + T(2) * k3_.dq + k4_.dq);
    x_.th += w * (k1_.th + T(2) * k2_.th + T(2) * k3_.th + k4_.th);
    x_.dth += w * (k1_.dth + T(2) * k2_.dth + T(2) * k3_.dth + k4_.dth);
  }

  Model model_;
  Options opt_;
  T period_s_;
  ConfigStatus config_{};
  std::array<std::uint32_t, static_cast<std::size_t>(N)> command_substeps_{};
  std::uint32_t target_substeps_ = 0;
  std::uint32_t depth_ = 0;
  std::array<Measurement, kHistory> history_{};
  std::uint32_t head_ = 0;
  std::uint32_t history_count_ = 0;
  std::array<Vec<T, N>, kSent> sent_{};
  std::uint32_t sent_head_ = 0;
  // Scratch of predict() (members, not stack: a 7-joint RK4 stage holds 4 x 4 x 7 scalars).
  Eigen::LLT<SquareMat<T, N>> llt_{};
  Vec<T, N> b0_ = Vec<T, N>::Zero();
  Vec<T, N> u_ = Vec<T, N>::Zero();
  State x_{}, tmp_{}, k1_{}, k2_{}, k3_{}, k4_{};
};

}  // namespace fj
