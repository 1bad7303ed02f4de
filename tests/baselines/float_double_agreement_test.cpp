// The float build of each baseline (what the Cortex-M4F runs) against the double one on the same
// plant: 1 s of the move run (which starts on the trajectory, so any difference is rounding
// amplified by the loop). Measured max |q_l(float) - q_l(double)| and |tau| difference: rigid CT
// (0.5 s, before its instability grows) 2.6e-8 rad / 7.5e-6 N m; Tomei 1.7e-8 rad / 1.1e-5 N m;
// singular perturbation 1.4e-8 rad / 4.1e-5 N m; feedback linearisation 6.4e-6 rad / 3.1e-5 N m
// (its gains up to 1e4 amplify float rounding of the computed jerk); passivity-based 2.5e-8 rad /
// 4.6e-4 N m; torque feedback 2.6e-8 rad / 3.0e-4 N m. Asserted: 1e-6 rad for all but feedback
// linearisation, 5e-5 rad for it (about 8x its measured value).
#include <gtest/gtest.h>

#include <cstdio>

#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/control/singular_perturbation_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/sim/builders.hpp"
#include "standard_runs.hpp"

namespace fj::test {
namespace {

template <template <class> class Controller>
double max_link_difference(const char* name, double duration_s) {
  const Arm2 arm = section5_arm();
  const TwoLinkPlanarArm<float> arm_f = sim::cast_model<TwoLinkPlanarArm, float>(arm);
  const StandardRun run = move_run(duration_s);
  Controller<Arm2> cd(arm, run.desired, {}, 1e-3);
  Controller<TwoLinkPlanarArm<float>> cf(arm_f, standard_move<float>(), {}, 1e-3f);
  const RunResult<2> rd = run_standard(cd, run);
  const RunResult<2> rf = run_standard(cf, run);
  EXPECT_TRUE(rd.finite && rf.finite) << name;
  double diff = 0, tau_diff = 0;
  for (std::size_t k = 0; k < rd.ticks.size(); ++k) {
    diff = std::max(diff, (rd.ticks[k].x.ql_rad - rf.ticks[k].x.ql_rad).cwiseAbs().maxCoeff());
    tau_diff = std::max(tau_diff, (rd.ticks[k].tau_Nm - rf.ticks[k].tau_Nm).cwiseAbs().maxCoeff());
  }
  std::printf("%-24s over %.1f s: max |dq_l| %.3g rad, max |dtau| %.3g N m (max tau %.3g N m)\n",
              name, duration_s, diff, tau_diff, rd.max_torque_Nm);
  return diff;
}

TEST(FloatAndDouble, AgreeOnAShortRunForEveryBaseline) {
  EXPECT_LT(max_link_difference<RigidComputedTorqueController>("rigid computed torque", 0.5), 1e-6);
  EXPECT_LT(max_link_difference<MotorPdGravityController>("motor PD (Tomei)", 1.0), 1e-6);
  EXPECT_LT(max_link_difference<SingularPerturbationController>("singular perturbation", 1.0),
            1e-6);
  EXPECT_LT(max_link_difference<FeedbackLinearizationController>("feedback linearisation", 1.0),
            5e-5);
  EXPECT_LT(max_link_difference<PassivityBasedController>("passivity-based", 1.0), 1e-6);
  EXPECT_LT(max_link_difference<TorqueFeedbackController>("torque feedback", 1.0), 1e-6);
  EXPECT_LT(max_link_difference<AdaptivePassivityController>("adaptive passivity", 1.0), 1e-6);
}

}  // namespace
}  // namespace fj::test
