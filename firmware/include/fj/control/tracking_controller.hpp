#pragma once
// What the firmware loop needs of a controller: a fixed-size measurement and a run time
// (RunTime: exact ticks from the loop) in, a torque out,
// a restart to its configured initial state, and its k status for telemetry. Checked at compile
// time (a concept, not a virtual interface: this is the per-tick path).
#include <concepts>

#include "fj/config_status.hpp"
#include "fj/control/k_state.hpp"
#include "fj/control/measurement.hpp"
#include "fj/trajectory/run_time.hpp"

namespace fj {

template <class C>
concept TrackingController = requires(C c, const C cc, const typename C::Measurement& y,
                                      const RunTime<typename C::T>& t, typename C::T s,
                                      const Vec<typename C::T, C::N>& q) {
  typename C::T;
  { C::N } -> std::convertible_to<int>;
  { c.step(y, t) } -> std::same_as<TorqueCommand<typename C::T, C::N>>;
  { c.restart() };
  { cc.config_status() } -> std::same_as<ConfigStatus>;
  { cc.k_status() } -> std::convertible_to<KStatus<typename C::T>>;
  // The reference it tracks; starved(): a streamed reference ran out (the loop safe-stops).
  { cc.trajectory().starved() } -> std::convertible_to<bool>;
  // streamed(): it runs on its sender's clock (the loop keeps that clock across a safe stop);
  // sample(t): the reference at run time t (the loop checks a run start against the arm).
  { cc.trajectory().streamed() } -> std::convertible_to<bool>;
  { cc.trajectory().sample(t).q_rad };
  // Start the reference at the arm's angles q, blended into it over a duration (a run start);
  // given the arm's velocities and a bound on the offset's rate too, in the arm's state (the
  // loop's run starts use this one).
  { c.blend_start(q, t, s) };
  { c.blend_start(q, q, t, s, q) };
  // The joint stiffness the law assumes (its model's, or its initial estimate), joint side: the
  // loop's default plausibility limit on the deflection derives from it.
  { cc.nominal_stiffness_Nm_per_rad() } -> std::convertible_to<Vec<typename C::T, C::N>>;
};

}  // namespace fj
