// Every core controller on the 7-joint KUKA LBR iiwa 14 from its URDF, with elastic joints
// (harmonic-drive-like stiffness, reflected rotor inertia below), on a C^4 rest-to-rest move
// through the workspace: 1 kHz, torque held over 10 RK4 substeps, exact model. The laws with
// convergence proofs must track; the paper's laws must at least run without fault or
// divergence. The measured errors are printed.
#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop_run.hpp"
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace fj::test {
namespace {

using Iiwa = SerialChain<double, 7>;

Iiwa iiwa() {
  Iiwa c = sim::make_chain<7>(sim::load_urdf_chain(std::string(FJ_ROBOT_DIR "/lbr_iiwa14.urdf")));
  // Joint stiffness of the order of the iiwa's harmonic drives [N m/rad]; rotor inertia reflected
  // through a 1:100 gear [kg m^2]. Test values, not KUKA data.
  c.stiffness_Nm_per_rad << 5000, 5000, 3000, 3000, 1500, 1000, 1000;
  c.motor_inertia_kgm2 << 0.6, 0.6, 0.3, 0.3, 0.1, 0.05, 0.05;
  return c;
}

DesiredTrajectory<double, 7> workspace_move() {
  DesiredTrajectory<double, 7> d;
  d.kind = TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad << 0.0, 0.3, 0.0, -1.2, 0.0, 0.6, 0.0;
  d.rest_to_rest.goal_rad << 0.8, -0.2, 0.5, -0.6, 0.7, -0.3, 0.9;
  d.rest_to_rest.start_s = 0.0;
  d.rest_to_rest.duration_s = 3.0;
  return d;
}

template <class Controller>
RunResult<7> run(Controller& c, const char* name) {
  const sim::Plant<Iiwa> plant(iiwa(), {});
  const auto d = workspace_move();
  const RunResult<7> r = run_closed_loop(c, plant, d, at_rest_on(plant, d.sample(0.0).q_rad), 4.0);
  std::printf("iiwa14 %-16s rms %.3e rad, max %.3e rad, final %.3e rad, max |tau| %.1f N m\n", name,
              r.rms_error_rad, r.max_error_rad, r.final_error_rad, r.max_torque_Nm);
  EXPECT_TRUE(r.finite) << name;
  EXPECT_FALSE(r.fault) << name;
  return r;
}

// The tuning rule of docs/derivation_passivity.md ("Gains"): the decay rates Kv_l / M_ii,
// Kv_m / J_i and Lambda all 20 rad/s. The paper arm's defaults (Kv_l = 10 N m s/rad) are far
// too stiff for the iiwa's light wrist (M_77 ~ 0.01 kg m^2: a 1000 rad/s loop, which a 1 kHz
// hold does not sustain; measured: the run diverges within 10 ms, while at 10 kHz it tracks).
PassivityBasedGains<double, 7> iiwa_pbc_gains() {
  const Iiwa arm = iiwa();
  const SquareMat<double, 7> M0 = arm.inertia(workspace_move().sample(0.0).q_rad);
  PassivityBasedGains<double, 7> g;
  g.Lambda_per_s.setConstant(20.0);
  g.Kv_link_Nms_per_rad = 20.0 * M0.diagonal();
  g.Kv_motor_Nms_per_rad = 20.0 * arm.motor_inertia_kgm2;
  return g;
}

TEST(SevenJointIiwa, PassivityBasedTracksTheMove) {
  const PassivityBasedGains<double, 7> g = iiwa_pbc_gains();
  PassivityBasedController<Iiwa> c(iiwa(), workspace_move(), g, 1e-3);
  ASSERT_TRUE(c.config_status().ok()) << c.config_status().field;
  // Measured: rms 1.5e-5 rad, max 2.8e-5 rad during the move, 3e-11 rad after 1 s at rest.
  const auto r = run(c, "passivity_based");
  EXPECT_LT(r.max_error_rad, 1e-4);
  EXPECT_LT(r.final_error_rad, 1e-8);
}

TEST(SevenJointIiwa, TorqueFeedbackTracksTheMove) {
  TorqueFeedbackGains<double, 7> g;
  TorqueFeedbackController<Iiwa> c(iiwa(), workspace_move(), g, 1e-3);
  ASSERT_TRUE(c.config_status().ok()) << c.config_status().field;
  // Default gains. Measured: rms 2.8e-5 rad, max 5.7e-5 rad, 1.2e-5 rad after 1 s at rest (a
  // regulation law: the error decays at the rate of its PD, with no tracking guarantee).
  const auto r = run(c, "torque_feedback");
  EXPECT_LT(r.max_error_rad, 1e-4);
  EXPECT_LT(r.final_error_rad, 1e-4);
}

// The adaptive law with K and J known, from no knowledge of theta (theta^ = 0, all 70
// parameters adapted) and the chain default Gamma (0.3 per parameter); its other gains are the
// two-link arm's defaults. Not a tracking-accuracy result: it checks that the chain default
// adapts without diverging on a 70-parameter arm (at 2 per parameter it diverges within 0.5 s).
TEST(SevenJointIiwa, AdaptivePassivityTracksTheMoveFromNoKnowledge) {
  AdaptivePassivityGains<double, 7, Iiwa::kParams> g;
  g.adaptation_gain = adaptive_passivity_default_gamma<Iiwa>();
  AdaptivePassivityController<Iiwa> c(iiwa(), workspace_move(), g, 1e-3);
  ASSERT_TRUE(c.config_status().ok()) << c.config_status().field;
  // Measured: rms 1.6e-2 rad, max 2.1e-2 rad, 5.4e-3 rad after 1 s at rest, |tau| <= 64 N m.
  const auto r = run(c, "adaptive_passivity");
  EXPECT_LT(r.max_error_rad, 5e-2);
  EXPECT_LT(r.final_error_rad, 1e-2);
}

TEST(SevenJointIiwa, PaperNonadaptiveLawRuns) {
  NonadaptiveController<Iiwa> c(iiwa(), workspace_move(), {}, 1e-3);
  ASSERT_TRUE(c.config_status().ok()) << c.config_status().field;
  // Measured with the paper's default gains: rms 3.3e-4 rad, max 7.2e-4 rad.
  const auto r = run(c, "nonadaptive");
  EXPECT_LT(r.max_error_rad, 1e-2);
}

TEST(SevenJointIiwa, PaperAdaptiveLawRunsFromExactEstimates) {
  const Iiwa arm = iiwa();
  InitialEstimates<double, 7, Iiwa::kParams> est;
  est.theta_hat = arm.theta;
  est.J_hat = arm.motor_inertia_kgm2;
  est.K_hat = arm.stiffness_Nm_per_rad;
  AdaptationGains<double, 7, Iiwa::kParams> adapt;
  adapt.r = 3000;  // of the order of the joint stiffness it stands in for
  AdaptiveController<Iiwa> c(arm, workspace_move(), {}, adapt, est, 1e-3);
  ASSERT_TRUE(c.config_status().ok()) << c.config_status().field;
  // Measured: rms 2.4e-3 rad, max 4.4e-3 rad (70 adapted parameters, r = 3000).
  const auto r = run(c, "adaptive");
  EXPECT_LT(r.max_error_rad, 5e-2);
}

}  // namespace
}  // namespace fj::test
