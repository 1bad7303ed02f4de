#pragma once
// A closed-loop run of a core controller against the host plant, integrated here so that the
// tests control every detail: the controller ticks every period_s (1 ms), its torque is held
// (zero-order hold) over substeps RK4 steps of the plant (10 x 0.1 ms). The controller may run
// in float: the measurement is rounded to its scalar and the torque widened back, as on the
// target. Every tick is recorded.
#include <cmath>
#include <vector>

#include "fj/control/measurement.hpp"
#include "fj/sim/plant.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj::test {

template <int N>
struct TickRecord {
  double t_s = 0;
  sim::PlantState<double, N> x{};
  Vec<double, N> tau_Nm = Vec<double, N>::Zero();
  Vec<double, N> e_l_rad = Vec<double, N>::Zero();  // q_l - q_ld at the tick
};

template <int N>
struct RunResult {
  std::vector<TickRecord<N>> ticks;
  bool finite = true;
  bool fault = false;
  double rms_error_rad = 0;    // sqrt(mean |e_l|^2) over the ticks
  double max_error_rad = 0;    // max over ticks and joints of |e_l|
  double final_error_rad = 0;  // max over joints of |e_l| at the last tick
  double max_torque_Nm = 0;
};

template <class Controller, class PlantModel>
RunResult<PlantModel::kDof> run_closed_loop(
    Controller& c, const sim::Plant<PlantModel>& plant,
    const DesiredTrajectory<double, PlantModel::kDof>& desired,
    sim::PlantState<double, PlantModel::kDof> x, double duration_s, double period_s = 1e-3,
    int substeps = 10) {
  constexpr int N = PlantModel::kDof;
  using S = typename Controller::T;
  RunResult<N> r;
  const int ticks = static_cast<int>(std::lround(duration_s / period_s));
  r.ticks.reserve(static_cast<std::size_t>(ticks));
  double sum_e2 = 0;
  c.restart();
  for (int k = 0; k < ticks; ++k) {
    const double t = k * period_s;
    JointMeasurement<S, N> y;
    y.ql_rad = x.ql_rad.template cast<S>();
    y.dql_rad_s = x.dql_rad_s.template cast<S>();
    y.qm_rad = x.qm_rad.template cast<S>();
    y.dqm_rad_s = x.dqm_rad_s.template cast<S>();
    const auto cmd = c.step(y, static_cast<S>(t));
    if (cmd.fault != StepFault::kNone) r.fault = true;
    TickRecord<N> rec;
    rec.t_s = t;
    rec.x = x;
    rec.tau_Nm = cmd.tau_Nm.template cast<double>();
    rec.e_l_rad = x.ql_rad - desired.sample(t).q_rad;
    r.ticks.push_back(rec);
    sum_e2 += rec.e_l_rad.squaredNorm();
    r.max_error_rad = std::max(r.max_error_rad, rec.e_l_rad.cwiseAbs().maxCoeff());
    r.max_torque_Nm = std::max(r.max_torque_Nm, rec.tau_Nm.cwiseAbs().maxCoeff());
    for (int s = 0; s < substeps; ++s) x = plant.step(x, rec.tau_Nm, period_s / substeps);
    if (!x.finite() || x.ql_rad.cwiseAbs().maxCoeff() > 1e3) {
      r.finite = false;
      r.max_error_rad = INFINITY;
      r.rms_error_rad = INFINITY;
      r.final_error_rad = INFINITY;
      return r;
    }
  }
  r.rms_error_rad = std::sqrt(sum_e2 / ticks);
  r.final_error_rad = r.ticks.back().e_l_rad.cwiseAbs().maxCoeff();
  return r;
}

// Links and motors at rest with the springs holding the links against gravity at q_l
// (K (q_m - q_l) = G(q_l)): a static equilibrium of the plant for tau = G(q_l).
template <class Model>
sim::PlantState<double, Model::kDof> at_rest_on(const sim::Plant<Model>& plant,
                                                const Vec<double, Model::kDof>& ql_rad) {
  sim::PlantState<double, Model::kDof> x;
  x.ql_rad = ql_rad;
  x.qm_rad = plant.static_motor_position(ql_rad);
  return x;
}

}  // namespace fj::test
