#pragma once
// The joint impedance law (fj/control/joint_impedance_controller.hpp) on the plant, without the
// scenario runner: a hold at q0, the law at 1 kHz with its torque held, RK4 at 0.1 ms. Shared by
// the make-test check on the 3-joint arm and the iiwa measurement (fj_impedance_iiwa).
#include <cmath>
#include <cstdint>
#include <vector>

#include "fj/control/joint_impedance_controller.hpp"
#include "fj/sim/plant.hpp"

namespace fj::sim::impedance {

constexpr double kPeriod_s = 1e-3;
constexpr int kSubsteps = 10;

template <class Model>
DesiredTrajectory<double, Model::kDof> hold(const Vec<double, Model::kDof>& q0) {
  DesiredTrajectory<double, Model::kDof> d;
  d.kind = TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad = q0;
  d.rest_to_rest.goal_rad = q0;
  return d;
}

// At rest at q, the springs holding gravity.
template <class Model>
PlantState<double, Model::kDof> static_state(const Model& m, const Vec<double, Model::kDof>& q) {
  PlantState<double, Model::kDof> x;
  x.ql_rad = q;
  x.qm_rad = q + m.gravity(q).cwiseQuotient(m.stiffness_Nm_per_rad);
  return x;
}

struct ImpedanceRun {
  std::vector<double> storage_J;  // S at every tick (the law's storage, constant q_d)
  double max_velocity_rad_s_end = 0;
  std::vector<double> mean_ql_rad;  // the link angles' mean over the last average_s
};

// Runs the law from x for duration_s with tau_ext held; returns the final state in x.
template <class Model>
ImpedanceRun simulate(const Model& m, JointImpedanceController<Model>& law, PlantState<double, Model::kDof>& x,
             const Vec<double, Model::kDof>& tau_ext_Nm, double duration_s, const Vec<double, Model::kDof>& q_d,
             double period_s = kPeriod_s, double average_s = 0) {
  constexpr int N = Model::kDof;
  const Plant<Model> plant(m, {});
  ImpedanceRun r;
  const auto ticks = static_cast<std::size_t>(std::llround(duration_s / period_s));
  const auto period_ns = static_cast<std::uint32_t>(std::llround(period_s * 1e9));
  const auto averaged = static_cast<std::size_t>(std::llround(average_s / period_s));
  Vec<double, N> sum = Vec<double, N>::Zero();
  for (std::size_t k = 0; k < ticks; ++k) {
    r.storage_J.push_back(law.storage_J(x.ql_rad, x.dql_rad_s, x.qm_rad, x.dqm_rad_s, q_d));
    const JointMeasurement<double, N> y{x.ql_rad, x.dql_rad_s, x.qm_rad, x.dqm_rad_s};
    const auto cmd = law.step(y, RunTime<double>::of_ticks(k, period_ns));
    for (int s = 0; s < kSubsteps; ++s) x = plant.step(x, cmd.tau_Nm, period_s / kSubsteps, tau_ext_Nm);
    if (k + averaged >= ticks) sum += x.ql_rad;
  }
  for (int j = 0; j < N; ++j) r.mean_ql_rad.push_back(averaged ? sum(j) / static_cast<double>(averaged) : x.ql_rad(j));
  r.max_velocity_rad_s_end = x.dql_rad_s.cwiseAbs().maxCoeff();
  return r;
}

// Per joint j: from rest at q0, a steady push_Nm on joint j alone for settle_s; the static
// stiffness push / (q_j - q0_j) [N m/rad], q_j averaged over the last 0.25 s (whole periods of
// any mode still ringing average out).
template <class Model>
Vec<double, Model::kDof> static_stiffness(const Model& m, const JointImpedanceGains<double, Model::kDof>& g,
                                          const Vec<double, Model::kDof>& q0, double push_Nm, double settle_s,
                                          double* max_end_velocity_rad_s) {
  constexpr int N = Model::kDof;
  Vec<double, N> k = Vec<double, N>::Zero();
  *max_end_velocity_rad_s = 0;
  for (int j = 0; j < N; ++j) {
    JointImpedanceController<Model> law(m, hold<Model>(q0), g, kPeriod_s);
    PlantState<double, N> x = static_state(m, q0);
    Vec<double, N> push = Vec<double, N>::Zero();
    push(j) = push_Nm;
    const ImpedanceRun r = simulate(m, law, x, push, settle_s, q0, kPeriod_s, 0.25);
    *max_end_velocity_rad_s = std::max(*max_end_velocity_rad_s, r.max_velocity_rad_s_end);
    k(j) = push_Nm / (r.mean_ql_rad[static_cast<std::size_t>(j)] - q0(j));
  }
  return k;
}

}  // namespace fj::sim::impedance
