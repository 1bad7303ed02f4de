#pragma once
// External joint torques on the link side of the plant (scenario key `external_torques`): each
// event adds torque_Nm to joint `joint` (0-based, as the scenario's fault keys count drives;
// trace column tau_ext_<joint + 1>) while start_s <= t < start_s + duration_s, t counted from the
// run's start. Both paths hold the value at the start of each control period over that period
// (as the plant holds tau), so a window on whole periods acts on exactly those periods.
// Host-side only.
#include <vector>

#include "fj/math/types.hpp"

namespace fj::sim {

struct ExternalTorqueSpec {
  int joint = 0;
  double torque_Nm = 0;
  double start_s = 0;
  double duration_s = 0;
};

// The sum of the events active at t [N m] per joint. Events naming a joint >= N are ignored
// (parse_scenario refuses them).
template <int N>
Vec<double, N> external_torque_at(const std::vector<ExternalTorqueSpec>& events, double t_s) {
  Vec<double, N> tau = Vec<double, N>::Zero();
  for (const ExternalTorqueSpec& e : events)
    if (e.joint >= 0 && e.joint < N && t_s >= e.start_s && t_s < e.start_s + e.duration_s)
      tau(e.joint) += e.torque_Nm;
  return tau;
}

}  // namespace fj::sim
