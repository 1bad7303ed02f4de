#pragma once
// What the model-based laws with no state of their own share (rigid computed torque, motor PD
// with gravity compensation, singular perturbation, feedback linearisation, passivity-based,
// torque feedback): the model, reference, gains and period they are built from, the
// configuration check they make once, the step contract of checked_step, and the accessors the
// firmware loop and the runner read. A law derives from
//   ModelBasedLaw<Law, Model, Gains, Evaluation>
// and supplies `Evaluation evaluate(const Measurement&, const RunTime<T>& t) const`; step() calls it.
// The paper's laws keep classes of their own: their k (and the adaptive law's estimates) make
// step() and restart() different.
#include "fj/config_status.hpp"
#include "fj/control/checked_step.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/model/joint_friction.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {

template <class Law, FlexibleJointModel Model, class GainsT, class EvaluationT>
class ModelBasedLaw {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Measurement = JointMeasurement<T, N>;
  using Evaluation = EvaluationT;
  using Gains = GainsT;

  ConfigStatus config_status() const { return config_; }
  // No state but the last evaluation, which restart forgets.
  void restart() { last_ = {}; }

  TorqueCommand<T, N> step(const Measurement& y, const RunTime<T>& t) {
    const Law& law = static_cast<const Law&>(*this);
    return checked_step(
        config_, y, t, [&law](const Measurement& m, const RunTime<T>& at) { return law.evaluate(m, at); }, last_);
  }

  const Evaluation& last() const { return last_; }
  // No k state: the default status, for the firmware loop's telemetry.
  const KStatus<T>& k_status() const { return k_status_; }
  const Model& model() const { return model_; }
  Vec<T, N> nominal_stiffness_Nm_per_rad() const { return model_.stiffness_Nm_per_rad; }
  const Gains& gains() const { return gains_; }
  const DesiredTrajectory<T, N>& trajectory() const { return trajectory_; }
  /// Context: the firmware loop at a run start (LoopOptions::start_blend_s).
  void blend_start(const Vec<T, N>& q_l_rad, const RunTime<T>& t0, T duration_s) {
    trajectory_.blend_from(q_l_rad, t0, duration_s);
  }
  // The same from the arm's angles and velocities (DesiredTrajectory::blend_from).
  void blend_start(const Vec<T, N>& q_l_rad, const Vec<T, N>& dq_l_rad_s, const RunTime<T>& t0, T duration_s,
                   const Vec<T, N>& max_offset_rate_rad_s) {
    trajectory_.blend_from(q_l_rad, dq_l_rad_s, t0, duration_s, max_offset_rate_rad_s);
  }
  T period_s() const { return period_s_; }

  /// Context: composition, once, before the first step. The motor-side friction model the law's
  /// evaluate() feeds forward at its nominal motor velocity, never the measured one (the
  /// measured velocity chatters through the sign function: Kim, Beck, Ott & Albu-Schaeffer
  /// 2019); the plant's friction shape (fj/model/joint_friction.hpp, docs/friction.md).
  /// Default none. An invalid model makes the law's configuration invalid (it never commands).
  void set_friction_compensation(const JointFriction<T, N>& f) {
    friction_compensation_ = f;
    config_ = first_error({config_, f.validate()});
  }
  const JointFriction<T, N>& friction_compensation() const { return friction_compensation_; }

 protected:
  ModelBasedLaw(const Model& model, const DesiredTrajectory<T, N>& trajectory, const Gains& gains,
                T period_s)
      : model_(model), trajectory_(trajectory), gains_(gains), period_s_(period_s),
        config_(first_error({check_finite_positive(period_s, "control.period_s"), check_model(model),
                             trajectory.validate(), gains.validate()})) {}

  Model model_;
  DesiredTrajectory<T, N> trajectory_;
  Gains gains_;
  T period_s_;
  ConfigStatus config_;
  KStatus<T> k_status_{};
  Evaluation last_{};
  JointFriction<T, N> friction_compensation_{};  // coefficients zero: no feed-forward

  // The feed-forward at the law's nominal motor velocity [N m] (zero when none is set).
  Vec<T, N> friction_feedforward_Nm(const Vec<T, N>& nominal_motor_velocity_rad_s) const {
    return friction_compensation_.any() ? friction_compensation_.torque_Nm(nominal_motor_velocity_rad_s)
                                        : Vec<T, N>::Zero();
  }
};

}  // namespace fj
