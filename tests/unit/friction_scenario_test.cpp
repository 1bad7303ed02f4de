// The friction keys of a scenario (docs/friction.md): optional, zero by default, refused when
// negative with the key named, round-tripped through summary.json, and turned into the plant's
// and the law's friction.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fj/sim/builders.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
// Named: the unit tests build as one translation unit (CMake unity build).
namespace friction_scenario_test {

std::string paper_case1() {
  std::ifstream in(std::string(FJ_SCENARIO_DIR) + "/paper-case1.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = paper_case1();
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

std::string with_plant(const std::string& keys) {
  return with("plant:\n  torque_limit_Nm: null\n", "plant:\n  torque_limit_Nm: null\n" + keys);
}

std::string error_of(const std::string& text, const std::string& law = {}) {
  try {
    (void)parse_scenario(text, "test.yaml", law);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(FrictionScenario, AShippedScenarioHasNoFriction) {
  const Scenario s = parse_scenario(paper_case1(), "paper-case1.yaml");
  EXPECT_FALSE(s.plant.has_friction());
  const PlantOptions<double, 2> o = build_plant_options<2>(s.plant);
  EXPECT_FALSE(o.motor_friction.any());
  EXPECT_FALSE(o.link_friction.any());
  EXPECT_FALSE(s.controller.friction_compensation.enabled);
  EXPECT_FALSE(to_json(s).at("plant").contains("motor_coulomb_Nm"));
}

TEST(FrictionScenario, TheKeysReachThePlantAndRoundTripThroughTheResolvedJson) {
  const Scenario a = parse_scenario(
      with_plant("  motor_coulomb_Nm: [0.2, 0.1]\n  motor_stribeck_Nm: [0.05, 0.02]\n"
                 "  motor_stribeck_velocity_rad_s: [0.1, 0.1]\n  link_coulomb_Nm: [0.03, 0]\n"
                 "  friction_smoothing_velocity_rad_s: 0.002\n"),
      "friction.yaml");
  const PlantOptions<double, 2> o = build_plant_options<2>(a.plant);
  EXPECT_DOUBLE_EQ(o.motor_friction.coulomb_Nm(0), 0.2);
  EXPECT_DOUBLE_EQ(o.motor_friction.stribeck_Nm(1), 0.02);
  EXPECT_DOUBLE_EQ(o.motor_friction.stribeck_velocity_rad_s(0), 0.1);
  EXPECT_DOUBLE_EQ(o.link_friction.coulomb_Nm(0), 0.03);
  EXPECT_DOUBLE_EQ(o.motor_friction.smoothing_velocity_rad_s, 0.002);
  EXPECT_DOUBLE_EQ(o.link_friction.smoothing_velocity_rad_s, 0.002);
  const nlohmann::json summary = {{"summary_version", 1}, {"params", to_json(a)}};
  const Scenario b = parse_scenario(summary.dump(), "summary.json");
  EXPECT_EQ(to_json(a), to_json(b));
  EXPECT_EQ(b.plant.motor_stribeck_Nm, a.plant.motor_stribeck_Nm);
}

TEST(FrictionScenario, NegativeOrMissingValuesAreRefusedWithTheKeyNamed) {
  for (const char* key : {"motor_coulomb_Nm", "motor_stribeck_Nm", "motor_stribeck_velocity_rad_s",
                          "link_coulomb_Nm", "link_stribeck_Nm", "link_stribeck_velocity_rad_s",
                          "motor_viscous_Nms_per_rad", "link_viscous_Nms_per_rad"}) {
    const std::string e = error_of(with_plant(std::string("  ") + key + ": [0.1, -0.1]\n"));
    EXPECT_NE(e.find(std::string("plant.") + key + ": must be >= 0"), std::string::npos) << e;
  }
  EXPECT_NE(error_of(with_plant("  friction_smoothing_velocity_rad_s: -1\n"))
                .find("plant.friction_smoothing_velocity_rad_s: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of(with_plant("  motor_stribeck_Nm: [0.1, 0]\n")).find("plant.motor_stribeck_velocity_rad_s"),
            std::string::npos);
  // The tanh's slope must stay integrable: 1 N m over 1e-6 rad/s on J = 0.1 kg m^2 at 0.1 ms.
  EXPECT_NE(error_of(with_plant("  motor_coulomb_Nm: [1, 0]\n  friction_smoothing_velocity_rad_s: 1e-6\n"))
                .find("plant.friction_smoothing_velocity_rad_s: too small for joint 1"),
            std::string::npos);
}

TEST(FrictionScenario, FrictionCompensationIsALawKeyOfTheModelBasedLaws) {
  const std::string section =
      "  friction_compensation:\n    motor_coulomb_Nm: [0.19, 0.049]\n    motor_viscous_Nms_per_rad: [0.01, 0]\n";
  const std::string text = with("  k_integration: energy\n", "  k_integration: energy\n" + section);
  // paper-case1 declares nonadaptive, which has no feed-forward.
  EXPECT_NE(error_of(text).find("controller.friction_compensation: unknown key"), std::string::npos);
  const Scenario s = parse_scenario(text, "test.yaml", "passivity_based");
  ASSERT_TRUE(s.controller.friction_compensation.enabled);
  const JointFriction<double, 2> f = build_friction_compensation<double, 2>(s.controller);
  EXPECT_DOUBLE_EQ(f.coulomb_Nm(1), 0.049);
  EXPECT_DOUBLE_EQ(f.viscous_Nms_per_rad(0), 0.01);
  const nlohmann::json summary = {{"summary_version", 1}, {"params", to_json(s)}};
  EXPECT_EQ(to_json(parse_scenario(summary.dump(), "summary.json")), to_json(s));
  EXPECT_NE(error_of(with("  k_integration: energy\n",
                          "  k_integration: energy\n  friction_compensation:\n    motor_coulomb_Nm: [-1, 0]\n"),
                     "torque_feedback")
                .find("controller.friction_compensation.motor_coulomb_Nm: must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of(with("  k_integration: energy\n", "  k_integration: energy\n  friction_observer_rad_s: [-1, 0]\n"),
                     "torque_feedback")
                .find("controller.friction_observer_rad_s: must be >= 0"),
            std::string::npos);
}

}  // namespace friction_scenario_test
}  // namespace fj::sim
