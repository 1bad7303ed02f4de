#pragma once
// From a ScenarioConfig (doubles) to the core's controller in the image's scalar T. Model
// parameters are derived in double and then cast, as fj::sim::cast_model does on the host, so
// the float controller sees the host's numbers rounded once.
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "scenario_config.hpp"

namespace fj::pil {

inline TwoLinkPlanarArm<double> build_model_double(const ScenarioConfig& c) {
  TwoLinkPhysicalParams<double> p;
  p.link1_mass_kg = c.link_mass_kg[0];
  p.link1_length_m = c.link_length_m[0];
  p.link2_mass_kg = c.link_mass_kg[1];
  p.link2_length_m = c.link_length_m[1];
  p.gravity_m_s2 = c.gravity_m_s2;
  p.motor_inertia_kgm2 << c.motor_inertia_kgm2[0], c.motor_inertia_kgm2[1];
  p.stiffness_Nm_per_rad << c.stiffness_Nm_per_rad[0], c.stiffness_Nm_per_rad[1];
  return TwoLinkPlanarArm<double>::from_physical(p);
}

template <class T>
TwoLinkPlanarArm<T> build_model(const ScenarioConfig& c) {
  const TwoLinkPlanarArm<double> m = build_model_double(c);
  TwoLinkPlanarArm<T> out;
  out.theta = m.theta.cast<T>();
  out.motor_inertia_kgm2 = m.motor_inertia_kgm2.cast<T>();
  out.stiffness_Nm_per_rad = m.stiffness_Nm_per_rad.cast<T>();
  return out;
}

template <class T, int N>
Vec<T, N> to_vec(const double (&v)[N]) {
  Vec<T, N> out;
  for (int i = 0; i < N; ++i) out(i) = static_cast<T>(v[i]);
  return out;
}

template <class T, int N>
SquareMat<T, N> to_diag(const double (&v)[N]) {
  return to_vec<T, N>(v).asDiagonal();
}

template <class T>
DesiredTrajectory<T, 2> build_trajectory(const ScenarioConfig& c) {
  DesiredTrajectory<T, 2> d;
  d.kind = TrajectoryKind::kSinusoid;
  d.sinusoid.offset_rad = to_vec<T>(c.offset_rad);
  d.sinusoid.amplitude_rad = to_vec<T>(c.amplitude_rad);
  d.sinusoid.frequency_rad_s = to_vec<T>(c.frequency_rad_s);
  d.sinusoid.phase_rad = to_vec<T>(c.phase_rad);
  return d;
}

template <class T>
TrackingGains<T, 2> build_tracking_gains(const ScenarioConfig& c) {
  TrackingGains<T, 2> g;
  g.Lambda_l = to_diag<T>(c.Lambda_l);
  g.Lambda_m = to_diag<T>(c.Lambda_m);
  g.K_l = to_diag<T>(c.K_l);
  g.K_m = to_diag<T>(c.K_m);
  g.epsilon = static_cast<T>(c.epsilon);
  g.delta = static_cast<T>(c.delta);
  g.k0 = static_cast<T>(c.k0);
  g.k_integration = c.k_integration_energy ? KIntegration::kEnergy : KIntegration::kEuler;
  return g;
}

template <class T>
AdaptationGains<T, 2, 5> build_adaptation_gains(const ScenarioConfig& c) {
  AdaptationGains<T, 2, 5> a;
  a.Gamma_theta = to_diag<T>(c.Gamma_theta);
  a.Gamma_J = to_diag<T>(c.Gamma_J);
  a.Gamma_K = to_diag<T>(c.Gamma_K);
  a.r = static_cast<T>(c.r);
  return a;
}

template <class T>
InitialEstimates<T, 2, 5> build_initial_estimates(const ScenarioConfig& c) {
  InitialEstimates<T, 2, 5> e;
  e.theta_hat = to_vec<T>(c.theta_hat0);
  e.J_hat = to_vec<T>(c.J_hat0);
  e.K_hat = to_vec<T>(c.K_hat0);
  return e;
}

// The controller of a scenario, selected at compile time (one law per image).
template <class T, ControllerKind Kind>
struct ControllerFor;

template <class T>
struct ControllerFor<T, ControllerKind::kNonadaptive> {
  using type = NonadaptiveController<TwoLinkPlanarArm<T>>;
  static type make(const ScenarioConfig& c) {
    return type(build_model<T>(c), build_trajectory<T>(c), build_tracking_gains<T>(c),
                static_cast<T>(c.period_s));
  }
};

template <class T>
struct ControllerFor<T, ControllerKind::kAdaptive> {
  using type = AdaptiveController<TwoLinkPlanarArm<T>>;
  static type make(const ScenarioConfig& c) {
    return type(build_trajectory<T>(c), build_tracking_gains<T>(c), build_adaptation_gains<T>(c),
                build_initial_estimates<T>(c), static_cast<T>(c.period_s));
  }
};

}  // namespace fj::pil
