#pragma once
// From a parsed Scenario (host types, double) to the core's fixed-size value types, for any
// scalar T: the same scenario builds the double controller of fj-sim and the float one that the
// Cortex-M4F runs. Gain validity is the core's job (ConfigStatus); here only shapes are mapped.
#include <string>

#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/computed_torque_gains.hpp"
#include "fj/control/feedback_linearization_gains.hpp"
#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/singular_perturbation_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/control/tracking_gains.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"
#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj::sim {

template <class T, int N>
Vec<T, N> to_vec(const std::vector<double>& v) {
  Vec<T, N> out;
  for (int i = 0; i < N; ++i) out(i) = static_cast<T>(v.at(static_cast<std::size_t>(i)));
  return out;
}

template <class T, int N>
SquareMat<T, N> to_mat(const Matrix& m) {
  SquareMat<T, N> out;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      out(i, j) = static_cast<T>(m.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(j)));
  return out;
}

template <class Model>
Model build_model(const ModelSpec& m);

template <>
inline TwoLinkPlanarArm<double> build_model<TwoLinkPlanarArm<double>>(const ModelSpec& m) {
  TwoLinkPhysicalParams<double> p;
  p.link1_mass_kg = m.links.at(0).mass_kg;
  p.link1_length_m = m.links.at(0).length_m;
  p.link2_mass_kg = m.links.at(1).mass_kg;
  p.link2_length_m = m.links.at(1).length_m;
  p.gravity_m_s2 = m.gravity_m_s2;
  p.motor_inertia_kgm2 = to_vec<double, 2>(m.motor_inertia_kgm2);
  p.stiffness_Nm_per_rad = to_vec<double, 2>(m.stiffness_Nm_per_rad);
  return TwoLinkPlanarArm<double>::from_physical(p);
}

template <>
inline OneLinkArm<double> build_model<OneLinkArm<double>>(const ModelSpec& m) {
  OneLinkPhysicalParams<double> p;
  p.link_mass_kg = m.links.at(0).mass_kg;
  p.link_length_m = m.links.at(0).length_m;
  p.gravity_m_s2 = m.gravity_m_s2;
  p.motor_inertia_kgm2 = to_vec<double, 1>(m.motor_inertia_kgm2);
  p.stiffness_Nm_per_rad = to_vec<double, 1>(m.stiffness_Nm_per_rad);
  return OneLinkArm<double>::from_physical(p);
}

// A serial chain from the scenario's URDF, with the scenario's elastic parameters; gravity along
// -z of the URDF's root frame.
template <int N>
SerialChain<double, N> build_chain_model(const ModelSpec& m) {
  SerialChain<double, N> c = make_chain<N>(load_urdf_chain(m.urdf));
  c.gravity_m_s2 = spatial::Vec3<double>(0.0, 0.0, -m.gravity_m_s2);
  c.motor_inertia_kgm2 = to_vec<double, N>(m.motor_inertia_kgm2);
  c.stiffness_Nm_per_rad = to_vec<double, N>(m.stiffness_Nm_per_rad);
  return c;
}

// A model in another scalar, with the parameters computed in double and then cast (so float and
// double controllers see the same numbers up to rounding).
template <template <class> class ModelT, class T>
ModelT<T> cast_model(const ModelT<double>& m) {
  ModelT<T> out;
  out.theta = m.theta.template cast<T>();
  out.motor_inertia_kgm2 = m.motor_inertia_kgm2.template cast<T>();
  out.stiffness_Nm_per_rad = m.stiffness_Nm_per_rad.template cast<T>();
  return out;
}

template <class T, int N>
DesiredTrajectory<T, N> build_trajectory(const TrajectorySpec& s) {
  DesiredTrajectory<T, N> d;
  if (s.type == "sinusoid") {
    d.kind = TrajectoryKind::kSinusoid;
    d.sinusoid.offset_rad = to_vec<T, N>(s.offset_rad);
    d.sinusoid.amplitude_rad = to_vec<T, N>(s.amplitude_rad);
    d.sinusoid.frequency_rad_s = to_vec<T, N>(s.frequency_rad_s);
    d.sinusoid.phase_rad = to_vec<T, N>(s.phase_rad);
  } else if (s.type == "fourier") {
    d.kind = TrajectoryKind::kFourier;
    d.fourier.period_s = static_cast<T>(s.period_s);
    d.fourier.q0_rad = to_vec<T, N>(s.q0_rad);
    d.fourier.harmonics = static_cast<int>(s.fourier_a_rad_s.at(0).size());
    for (int i = 0; i < N; ++i) {
      for (int l = 0; l < d.fourier.harmonics; ++l) {
        d.fourier.a_rad_s(i, l) = static_cast<T>(s.fourier_a_rad_s.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(l)));
        d.fourier.b_rad_s(i, l) = static_cast<T>(s.fourier_b_rad_s.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(l)));
      }
    }
  } else {
    d.kind = TrajectoryKind::kRestToRest;
    d.rest_to_rest.start_rad = to_vec<T, N>(s.start_rad);
    d.rest_to_rest.goal_rad = to_vec<T, N>(s.goal_rad);
    d.rest_to_rest.start_s = static_cast<T>(s.start_s);
    d.rest_to_rest.duration_s = static_cast<T>(s.move_duration_s);
  }
  return d;
}

template <class T, int N>
TrackingGains<T, N> build_tracking_gains(const ControllerSpec& c) {
  TrackingGains<T, N> g;
  g.Lambda_l = to_mat<T, N>(c.Lambda_l);
  g.Lambda_m = to_mat<T, N>(c.Lambda_m);
  g.K_l = to_mat<T, N>(c.K_l);
  g.K_m = to_mat<T, N>(c.K_m);
  g.epsilon = static_cast<T>(c.epsilon);
  g.delta = static_cast<T>(c.delta);
  g.k0 = static_cast<T>(c.k0);
  g.k_integration = c.k_integration == "euler" ? KIntegration::kEuler : KIntegration::kEnergy;
  return g;
}

template <class T, int N, int P>
AdaptationGains<T, N, P> build_adaptation_gains(const ControllerSpec& c) {
  AdaptationGains<T, N, P> a;
  a.Gamma_theta = to_mat<T, P>(c.Gamma_theta);
  a.Gamma_J = to_mat<T, N>(c.Gamma_J);
  a.Gamma_K = to_mat<T, N>(c.Gamma_K);
  a.r = static_cast<T>(c.r);
  return a;
}

// The estimates a spec gives as `model` come from `model` (the scenario's truth).
template <class T, int N, int P, class Model>
InitialEstimates<T, N, P> build_initial_estimates(const ControllerSpec& c, const Model& model) {
  static_assert(Model::kDof == N && Model::kParams == P);
  InitialEstimates<T, N, P> e;
  e.theta_hat = c.theta_hat0_from_model ? Vec<T, P>(model.theta.template cast<T>()) : to_vec<T, P>(c.theta_hat0);
  e.J_hat = c.J_hat0_from_model ? Vec<T, N>(model.motor_inertia_kgm2.template cast<T>()) : to_vec<T, N>(c.J_hat0);
  e.K_hat = c.K_hat0_from_model ? Vec<T, N>(model.stiffness_Nm_per_rad.template cast<T>()) : to_vec<T, N>(c.K_hat0);
  return e;
}

// The baselines' gains (the spec holds them resolved: defaults filled in on load).
template <class T, int N>
ComputedTorqueGains<T, N> build_computed_torque_gains(const ControllerSpec& c) {
  ComputedTorqueGains<T, N> g;
  g.Kp = to_mat<T, N>(c.Kp);
  g.Kd = to_mat<T, N>(c.Kd);
  return g;
}

template <class T, int N>
MotorPdGains<T, N> build_motor_pd_gains(const ControllerSpec& c) {
  MotorPdGains<T, N> g;
  g.Kp = to_mat<T, N>(c.Kp);
  g.Kd = to_mat<T, N>(c.Kd);
  g.gravity_gradient_bound_Nm_per_rad = static_cast<T>(c.gravity_gradient_bound_Nm_per_rad);
  return g;
}

template <class T, int N>
SingularPerturbationGains<T, N> build_singular_perturbation_gains(const ControllerSpec& c) {
  SingularPerturbationGains<T, N> g;
  g.Kp = to_mat<T, N>(c.Kp);
  g.Kd = to_mat<T, N>(c.Kd);
  g.K_f_Nms_per_rad = to_vec<T, N>(c.K_f_Nms_per_rad);
  return g;
}

template <class T, int N>
FeedbackLinearizationGains<T, N> build_feedback_linearization_gains(const ControllerSpec& c) {
  FeedbackLinearizationGains<T, N> g;
  g.k0_per_s4 = to_vec<T, N>(c.k0_per_s4);
  g.k1_per_s3 = to_vec<T, N>(c.k1_per_s3);
  g.k2_per_s2 = to_vec<T, N>(c.k2_per_s2);
  g.k3_per_s = to_vec<T, N>(c.k3_per_s);
  return g;
}

template <class T, int N>
PassivityBasedGains<T, N> build_passivity_based_gains(const ControllerSpec& c) {
  PassivityBasedGains<T, N> g;
  g.Lambda_per_s = to_vec<T, N>(c.Lambda_per_s);
  g.Kv_link_Nms_per_rad = to_vec<T, N>(c.Kv_link_Nms_per_rad);
  g.Kv_motor_Nms_per_rad = to_vec<T, N>(c.Kv_motor_Nms_per_rad);
  return g;
}

template <class T, int N>
TorqueFeedbackGains<T, N> build_torque_feedback_gains(const ControllerSpec& c) {
  TorqueFeedbackGains<T, N> g;
  g.inertia_ratio = to_vec<T, N>(c.inertia_ratio);
  g.Kp_Nm_per_rad = to_vec<T, N>(c.Kp_Nm_per_rad);
  g.Kd_Nms_per_rad = to_vec<T, N>(c.Kd_Nms_per_rad);
  g.offset_gain_per_s = to_vec<T, N>(c.offset_gain_per_s);
  g.link_damping_s = to_vec<T, N>(c.link_damping_s);
  if (!c.friction_observer_rad_s.empty()) g.friction_observer_rad_s = to_vec<T, N>(c.friction_observer_rad_s);
  return g;
}

// controller.friction_compensation as the laws' motor friction model, in the scalar T (all
// zero, no feed-forward, when the section is absent).
template <class T, int N>
JointFriction<T, N> build_friction_compensation(const ControllerSpec& c) {
  JointFriction<T, N> f;
  const FrictionCompensationSpec& s = c.friction_compensation;
  if (!s.enabled) return f;
  auto set = [](Vec<T, N>& out, const std::vector<double>& v) {
    if (!v.empty()) out = to_vec<T, N>(v);
  };
  set(f.coulomb_Nm, s.motor_coulomb_Nm);
  set(f.stribeck_Nm, s.motor_stribeck_Nm);
  set(f.stribeck_velocity_rad_s, s.motor_stribeck_velocity_rad_s);
  set(f.viscous_Nms_per_rad, s.motor_viscous_Nms_per_rad);
  f.smoothing_velocity_rad_s = static_cast<T>(s.smoothing_velocity_rad_s);
  return f;
}

// adaptive_passivity's gains for a model, in the scalar T: the spec's values, the model's
// default Gamma when the spec has none, theta_hat0 from the spec (or the controller model's
// theta: `model`), and the projection's box when given.
template <class T = double, class Model>
AdaptivePassivityGains<T, Model::kDof, Model::kParams> build_adaptive_passivity_gains(
    const ControllerSpec& c, const Model& controller_model) {
  constexpr int N = Model::kDof;
  constexpr int P = Model::kParams;
  AdaptivePassivityGains<T, N, P> g;
  g.lead_corner_rad_s = to_vec<T, N>(c.lead_corner_rad_s);
  g.spring_share = to_vec<T, N>(c.spring_share);
  g.motor_bandwidth_rad_s = to_vec<T, N>(c.motor_bandwidth_rad_s);
  g.cross_position_per_s = static_cast<T>(c.cross_position_per_s);
  g.cross_lead = static_cast<T>(c.cross_lead);
  g.estimate_filter_rad_s = static_cast<T>(c.estimate_filter_rad_s);
  g.adaptation_gain = c.adaptation_gain.empty()
                          ? Vec<T, P>(adaptive_passivity_default_gamma<Model>().template cast<T>())
                          : to_vec<T, P>(c.adaptation_gain);
  g.theta_hat0 = c.theta_hat0_from_model ? Vec<T, P>(controller_model.theta.template cast<T>())
                                         : to_vec<T, P>(c.theta_hat0);
  if (!c.theta_min.empty()) {
    g.theta_min = to_vec<T, P>(c.theta_min);
    g.theta_max = to_vec<T, P>(c.theta_max);
  }
  return g;
}

// The controller's model: the truth with controller.model_scale's factors applied to theta, J
// and K (parameter mismatch; the plant keeps the truth). No model_scale: the truth.
template <class Model>
Model build_controller_model(const Model& truth, const ControllerSpec& c) {
  Model m = truth;
  if (c.theta_scale.empty()) return m;
  for (int i = 0; i < Model::kParams; ++i) m.theta(i) *= c.theta_scale.at(static_cast<std::size_t>(i));
  for (int j = 0; j < Model::kDof; ++j) {
    m.motor_inertia_kgm2(j) *= c.J_scale.at(static_cast<std::size_t>(j));
    m.stiffness_Nm_per_rad(j) *= c.K_scale.at(static_cast<std::size_t>(j));
  }
  return m;
}

template <int N>
PlantOptions<double, N> build_plant_options(const PlantSpec& p) {
  PlantOptions<double, N> o;
  if (!p.link_viscous_Nms_per_rad.empty()) o.link_viscous_Nms_per_rad = to_vec<double, N>(p.link_viscous_Nms_per_rad);
  if (!p.motor_viscous_Nms_per_rad.empty()) o.motor_viscous_Nms_per_rad = to_vec<double, N>(p.motor_viscous_Nms_per_rad);
  if (!p.torque_limit_Nm.empty()) o.torque_limit_Nm = to_vec<double, N>(p.torque_limit_Nm);
  auto set = [](Vec<double, N>& out, const std::vector<double>& v) {
    if (!v.empty()) out = to_vec<double, N>(v);
  };
  set(o.motor_friction.coulomb_Nm, p.motor_coulomb_Nm);
  set(o.motor_friction.stribeck_Nm, p.motor_stribeck_Nm);
  set(o.motor_friction.stribeck_velocity_rad_s, p.motor_stribeck_velocity_rad_s);
  set(o.link_friction.coulomb_Nm, p.link_coulomb_Nm);
  set(o.link_friction.stribeck_Nm, p.link_stribeck_Nm);
  set(o.link_friction.stribeck_velocity_rad_s, p.link_stribeck_velocity_rad_s);
  o.motor_friction.smoothing_velocity_rad_s = p.friction_smoothing_velocity_rad_s;
  o.link_friction.smoothing_velocity_rad_s = p.friction_smoothing_velocity_rad_s;
  return o;
}

template <int N>
PlantState<double, N> build_initial_state(const InitialStateSpec& s) {
  return {to_vec<double, N>(s.ql_rad), to_vec<double, N>(s.dql_rad_s), to_vec<double, N>(s.qm_rad),
          to_vec<double, N>(s.dqm_rad_s)};
}

}  // namespace fj::sim
