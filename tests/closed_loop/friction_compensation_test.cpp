// Motor friction compensation on paper-case1 (direct path, 4 s, rms link error over the last 2 s,
// the worse joint), started on the reference (torque_feedback's start transient from the file's
// 0.1 rad offset lasts about 15 s): motor Coulomb friction at 3 % of the peak torque
// (tools/friction/friction_table.py's 0.19 / 0.049 N m). The model's feed-forward (at the motor reference's
// velocity) and torque_feedback's friction observer each bring the error back near the
// frictionless run's; the measured numbers are printed, the bounds keep a margin of about 2x on
// them (docs/friction.md has the 20 s table).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
namespace {

struct Case {
  bool friction = false;
  double compensation_scale = 0;  // 0: no feed-forward
  double observer_rad_s = 0;
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

double rms_of(const std::string& law, const Case& c) {
  const std::string path = resolve_scenario_path("paper-case1");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  // On the reference at t = 0: q_ld(0) = [1, 1.2], q_ld'(0) = [-0.5, -0.4].
  std::string on_reference = replaced(text.str(), "  ql_rad: [1.1, 1.1]\n  dql_rad_s: [0, 0]",
                                      "  ql_rad: [1.0, 1.2]\n  dql_rad_s: [-0.5, -0.4]");
  on_reference = replaced(on_reference, "  dqm_rad_s: [0, 0]", "  dqm_rad_s: [-0.5, -0.4]");
  Scenario s = parse_scenario(on_reference, path, law);
  s.path = "direct";
  s.duration_s = 4.0;
  if (c.friction) s.plant.motor_coulomb_Nm = {0.19, 0.049};
  if (c.compensation_scale > 0) {
    s.controller.friction_compensation.enabled = true;
    s.controller.friction_compensation.motor_coulomb_Nm = {0.19 * c.compensation_scale,
                                                           0.049 * c.compensation_scale};
  }
  if (c.observer_rad_s > 0) s.controller.friction_observer_rad_s = {c.observer_rad_s, c.observer_rad_s};
  const RunResult r = simulate(s);
  EXPECT_FALSE(r.summary.at("diverged").get<bool>()) << law;
  const TrackingMetrics m = tracking_metrics(r.trace, 2, s.period_s, 2.0);
  return std::max(m.rms_error_rad[0], m.rms_error_rad[1]);
}

TEST(FrictionCompensation, TheModelFeedForwardRemovesMostOfTheCoulombErrorOfPassivityBased) {
  const double none = rms_of("passivity_based", {});
  const double friction = rms_of("passivity_based", {.friction = true});
  const double exact = rms_of("passivity_based", {.friction = true, .compensation_scale = 1.0});
  const double off = rms_of("passivity_based", {.friction = true, .compensation_scale = 0.7});
  std::printf("passivity_based rms [rad]: no friction %.3g, friction %.3g, feed-forward %.3g, x0.7 %.3g\n",
              none, friction, exact, off);
  EXPECT_GT(friction, 20 * none) << "the friction should matter";
  EXPECT_LT(exact, 2 * none);
  EXPECT_LT(off, 0.5 * friction);  // 30 % off still removes most of it
}

TEST(FrictionCompensation, TheObserverOfTorqueFeedbackNeedsNoFrictionModel) {
  const double none = rms_of("torque_feedback", {});
  const double friction = rms_of("torque_feedback", {.friction = true});
  const double observer = rms_of("torque_feedback", {.friction = true, .observer_rad_s = 200});
  const double observer_off =
      rms_of("torque_feedback", {.friction = true, .compensation_scale = 1.3, .observer_rad_s = 200});
  std::printf("torque_feedback rms [rad]: no friction %.3g, friction %.3g, observer %.3g, "
              "observer + feed-forward x1.3 %.3g\n",
              none, friction, observer, observer_off);
  EXPECT_GT(friction, 10 * none);
  EXPECT_LT(observer, 2 * none);
  EXPECT_LT(observer_off, 2 * none);
}

}  // namespace
}  // namespace fj::sim
