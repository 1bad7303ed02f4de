#pragma once
// Builds the scenario's model and controller as fj-sim does (the same builders: builders.hpp,
// and the same law dispatch: law_from_spec.hpp) and hands them to a callable: the composition
// step the HIL tools (fj-controller, fj-plant, fj-replay) share. Host-only.
#include <optional>
#include <string>
#include <type_traits>

#include "fj/sim/builders.hpp"
#include "fj/sim/law_from_spec.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/trajectory/streamed_reference.hpp"

// The serial-chain joint counts the HIL tools are built for, as a bit mask (bit N: chains of N
// joints; host_sim/CMakeLists.txt sets it from FJ_SERIAL_CHAIN_DOFS, the counts fj-sim runs).
#ifndef FJ_HIL_CHAIN_DOFS_MASK
#define FJ_HIL_CHAIN_DOFS_MASK 0
#endif

namespace fj::sim::hil {

inline constexpr unsigned kHilChainDofsMask = FJ_HIL_CHAIN_DOFS_MASK;

namespace detail {
template <int N, class F>
int with_chain_model(const Scenario& sc, F& f) {
  if constexpr (N > 7) {
    std::string built;
    for (int n = 1; n <= 7; ++n)
      if ((kHilChainDofsMask >> n) & 1u) built += (built.empty() ? "" : ", ") + std::to_string(n);
    throw ScenarioError(sc.name + ": model: a serial chain of " + std::to_string(sc.model.dof()) +
                        " joints, but the HIL tools are built for chains of these joint counts only: " +
                        (built.empty() ? std::string("none") : built) +
                        " (FJ_SERIAL_CHAIN_DOFS, host_sim/CMakeLists.txt)");
  } else {
    if constexpr (((kHilChainDofsMask >> N) & 1u) != 0)
      if (sc.model.dof() == N) return f(build_chain_model<N>(sc.model));
    return with_chain_model<N + 1>(sc, f);
  }
}
}  // namespace detail

// f(const Model& truth) for the scenario's model type, the truth built as fj-sim builds it
// (two_link_planar_arm, one_link_arm, serial_chain of a built joint count). Throws ScenarioError
// for an unknown model.
template <class F>
int with_scenario_model(const Scenario& sc, F&& f) {
  if (sc.model.type == "two_link_planar_arm") return f(build_model<TwoLinkPlanarArm<double>>(sc.model));
  if (sc.model.type == "one_link_arm") return f(build_model<OneLinkArm<double>>(sc.model));
  if (sc.model.type == "serial_chain") return detail::with_chain_model<1>(sc, f);
  throw ScenarioError(sc.name + ": model.type: unknown model '" + sc.model.type + "'");
}

// f(const Model& truth, Controller& ctrl, StreamedReference<double, N>* stream) for the
// scenario's model and controller.type: every law fj-sim has, in double, built by with_law as
// fj-sim's simulate_in builds it. With trajectory.stream the controller tracks *stream
// (DesiredTrajectory kind kStreamed), which the caller feeds (a WaypointAssembler on the loop:
// the waypoints come over the bus); otherwise stream is null. Throws ScenarioError for an unknown
// model or law, or a controller that rejects its configuration.
template <class F>
int with_scenario_controller(const Scenario& sc, F&& f) {
  return with_scenario_model(sc, [&](const auto& truth) {
    using Model = std::remove_cvref_t<decltype(truth)>;
    constexpr int N = Model::kDof;
    auto traj = build_trajectory<double, N>(sc.trajectory);
    std::optional<StreamedReference<double, N>> stream;
    if (sc.trajectory.stream_period_s > 0) {
      StreamOptions<double> so;
      so.sample_period_s = sc.trajectory.stream_period_s;
      so.lookahead_samples = sc.trajectory.stream_lookahead_samples;
      stream.emplace(so);
      traj.kind = TrajectoryKind::kStreamed;
      traj.stream = &*stream;
    }
    return with_law<double>(sc, truth, traj, [&](auto& c) -> int { return f(truth, c, stream ? &*stream : nullptr); });
  });
}

}  // namespace fj::sim::hil
