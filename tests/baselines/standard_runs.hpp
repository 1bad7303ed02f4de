#pragma once
// The two closed-loop runs every baseline is measured on, on the Section 5 two-link arm
// (TwoLinkPhysicalParams defaults: J = [0.1, 0.05] kg m^2, K = [100, 80] N m/rad), no friction:
//  - paper: the paper's sinusoids q_ld = [1 - 0.5 sin t, 1.2 - 0.4 sin t], starting at rest on
//    q_ld(0) with the springs holding gravity (so the initial velocity error is [0.5, 0.4] rad/s);
//  - move:  the C^4 rest-to-rest move [0.2, 0.3] -> [1.2, 1.0] rad in 2 s, starting exactly at
//    rest on its start.
#include "closed_loop_run.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"
#include "fj/trajectory/desired_trajectory.hpp"

namespace fj::test {

using Arm2 = TwoLinkPlanarArm<double>;

inline Arm2 section5_arm() {
  return Arm2::from_physical({});
}

template <class T>
DesiredTrajectory<T, 2> standard_move() {
  DesiredTrajectory<T, 2> d;
  d.kind = TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad << T(0.2), T(0.3);
  d.rest_to_rest.goal_rad << T(1.2), T(1.0);
  d.rest_to_rest.start_s = T(0);
  d.rest_to_rest.duration_s = T(2);
  return d;
}

struct StandardRun {
  const char* name;
  DesiredTrajectory<double, 2> desired;
  double duration_s;
};

inline StandardRun paper_run(double duration_s = 5.0) {
  return {"paper", paper_trajectory<double>(), duration_s};
}
inline StandardRun move_run(double duration_s = 3.0) {
  return {"move", standard_move<double>(), duration_s};
}

// Runs a controller (already built for run.desired, in any scalar) on a standard run.
template <class Controller>
RunResult<2> run_standard(Controller& c, const StandardRun& run) {
  const sim::Plant<Arm2> plant(section5_arm(), {});
  return run_closed_loop(c, plant, run.desired, at_rest_on(plant, run.desired.sample(0.0).q_rad),
                         run.duration_s);
}

}  // namespace fj::test
