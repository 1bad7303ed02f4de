// A loss burst on the firmware path, as the random-fault soak injects it (tools/bench/hil_soak.sh:
// paper-case1, CANSimple, 1 s start blend, the operator resuming and recovering after 0.1 s),
// cut down to the one burst that mattered. Two defects made seed 5 diverge at 189 s:
//   - the simulated drives had no command watchdog, so through the 50 ms silence they held the
//     last torque the loop sent (50 N m there) and spun the arm past 40 rad/s;
//   - a run restarted on an arm still moving after a stop began its reference at rest, 4.7 rad/s
//     away from the arm, and the paper's law went into a chatter at the torque limit that did not
//     end (k above 100), which is how the last torque came to be 50 N m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fj/control/nonadaptive_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/runner.hpp"

namespace fj::sim {
namespace {

using Arm = TwoLinkPlanarArm<double>;
using Ctrl = NonadaptiveController<Arm>;

// paper-case1 on the firmware path with the soak's start blend, a 50 ms silence of the whole bus
// at run time 1.0 s, and (with_operator) the soak's operator.
Scenario burst_scenario(double duration_s, bool with_operator) {
  Scenario s = load_scenario(resolve_scenario_path("paper-case1"));
  s.duration_s = duration_s;
  s.path = "firmware";
  s.hardware.start_blend_s = 1.0;
  s.faults.silence_at_s = 1.0;
  s.faults.silence_for_s = 0.05;
  if (with_operator) s.operator_policy = {0.1, 0.1};
  return s;
}

// The drives stop by themselves: with no watchdog set, the scenario's drives get one of twice the
// loop's staleness limit (20 ms), so they hold the last torque no longer than that.
TEST(ResumeAfterLoss, ADriveStopsItsTorqueByItselfWhenTheBusFallsSilent) {
  const Scenario s = burst_scenario(1.2, false);
  EXPECT_EQ(s.hardware.watchdog_timeout_us, 20000.0);
  const Arm truth = build_model<Arm>(s.model);
  Ctrl ctrl{truth, build_trajectory<double, 2>(s.trajectory), build_tracking_gains<double, 2>(s.controller), s.period_s};
  FirmwarePath<Arm, Ctrl> path{s, truth, ctrl};
  // Run tick 0 was the boot's last tick; the silence starts on run tick 1000.
  for (int i = 1; i < 1000; ++i) {
    path.tick();
    path.advance();
  }
  ASSERT_EQ(path.loop().state(), LoopState::kRun);
  const double before_Nm = path.rig().applied_torque_Nm().cwiseAbs().maxCoeff();
  EXPECT_GT(before_Nm, 1.0);  // the arm is held against gravity
  int stopped_after = -1;
  for (int i = 0; i < 45 && stopped_after < 0; ++i) {
    path.tick();
    path.advance();
    if (path.rig().applied_torque_Nm().norm() == 0.0) stopped_after = i + 1;
  }
  std::printf("torque %.2f N m before the silence, zero %d ms into it\n", before_Nm, stopped_after);
  // The last command arrived at the tick before the silence: zero torque 20 ms after it, at most
  // one tick late (the watchdog is checked every plant substep).
  EXPECT_GE(stopped_after, 19);
  EXPECT_LE(stopped_after, 21);
  EXPECT_FALSE(path.rig().drive(0).armed());
  EXPECT_FALSE(path.rig().drive(1).armed());
}

// After the burst the operator recovers (the drives' watchdog fault, then Enable) and the run
// restarts on the arm that fell for 0.37 s at zero torque. The restart begins in the arm's state,
// so the law tracks again without chatter. Measured before that fix: 179 of the last 500 ticks at
// the torque limit, k 97, link error 0.35 rad; after: none, k 0.00, 0.042 rad.
TEST(ResumeAfterLoss, TheRestartAfterTheBurstTracksAgainWithoutChatter) {
  const RunResult r = simulate(burst_scenario(2.5, true));
  const auto& fw = r.summary["firmware"];
  ASSERT_FALSE(r.summary["diverged"].get<bool>()) << r.summary["diverged_reason"];
  EXPECT_EQ(fw["final_state"].get<std::string>(), "Run");
  EXPECT_EQ(fw["latched_fault"].get<int>(), 0);
  EXPECT_GE(fw["recoveries_requested"].get<int>(), 1);  // the burst did stop the run
  const std::size_t n = r.trace.rows();
  ASSERT_EQ(n, 2500u);
  const std::size_t tau1 = r.trace.column("tau_1"), tau2 = r.trace.column("tau_2");
  const std::size_t el1 = r.trace.column("el_1"), el2 = r.trace.column("el_2");
  // The arm was stopped for a while: the run did restart on a fallen arm.
  double worst_el_rad = 0;
  for (std::size_t i = 1000; i < 1500; ++i)
    worst_el_rad = std::max({worst_el_rad, std::fabs(r.trace.at(i, el1)), std::fabs(r.trace.at(i, el2))});
  EXPECT_GT(worst_el_rad, 0.3);
  int at_limit = 0;
  double last_el_rad = 0;
  for (std::size_t i = n - 500; i < n; ++i) {
    if (std::max(std::fabs(r.trace.at(i, tau1)), std::fabs(r.trace.at(i, tau2))) >= 50.0 - 1e-9) ++at_limit;
    last_el_rad = std::max({last_el_rad, std::fabs(r.trace.at(i, el1)), std::fabs(r.trace.at(i, el2))});
  }
  std::printf("last 0.5 s: %d ticks at the torque limit, max |e_l| %.3g rad, k %.3g\n", at_limit, last_el_rad,
              r.summary["k_final"].get<double>());
  EXPECT_EQ(at_limit, 0);
  EXPECT_LT(last_el_rad, 0.1);
  EXPECT_LT(r.summary["k_final"].get<double>(), 1.0);
}

}  // namespace
}  // namespace fj::sim
