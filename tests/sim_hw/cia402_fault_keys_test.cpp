// The scenario's faults.cia402_* keys: parsed with their checks and handed to the simulated
// drives of the named joints (build_firmware_path_config, which fj-sim, fj-plant and
// fj-controller share).
#include <gtest/gtest.h>

#include <string>

#include "fj/sim/firmware_path.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
namespace {

std::string cia402_scenario_with(const std::string& faults, const std::string& protocol = "cia402") {
  return R"(name: t
duration_s: 1
control: {period_s: 0.001, plant_substeps: 10}
model:
  type: two_link_planar_arm
  links: [{mass_kg: 1.0, length_m: 0.5}, {mass_kg: 0.8, length_m: 0.4}]
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.1, 0.05]
  stiffness_Nm_per_rad: [100, 80]
trajectory: {type: sinusoid, offset_rad: [1.0, 1.2], amplitude_rad: [-0.5, -0.4], frequency_rad_s: [1, 1]}
controller: {type: motor_pd}
path: firmware
initial_state: {ql_rad: [1.1, 1.1], dql_rad_s: [0, 0], qm_rad: static, dqm_rad_s: [0, 0]}
hardware: {drive_protocol: )" +
         protocol + R"(, cia402_boot: )" + (protocol == "cia402" ? "sdo" : "none") + R"(}
faults:
)" + faults;
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "t.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Cia402FaultKeys, EachFaultReachesTheDriveOfItsJoint) {
  const Scenario sc = parse_scenario(
      cia402_scenario_with("  cia402_wrong_identity: 1\n  cia402_sdo_silent: 0\n"
                           "  cia402_read_only: {joint: 1, index: 0x6076, subindex: 0}\n"),
      "t.yaml");
  const auto c = build_firmware_path_config<2>(sc);
  EXPECT_FALSE(c.rig.cia402_faults[0].wrong_identity);
  EXPECT_TRUE(c.rig.cia402_faults[1].wrong_identity);
  EXPECT_TRUE(c.rig.cia402_faults[0].sdo_silent);
  EXPECT_FALSE(c.rig.cia402_faults[1].sdo_silent);
  EXPECT_EQ(c.rig.cia402_faults[0].read_only_index, 0);
  EXPECT_EQ(c.rig.cia402_faults[1].read_only_index, 0x6076);
  EXPECT_EQ(c.rig.cia402_faults[1].read_only_subindex, 0);
}

TEST(Cia402FaultKeys, BadValuesAreRefusedNamingTheKey) {
  EXPECT_NE(error_of(cia402_scenario_with("  cia402_sdo_silent: 2\n")).find("faults.cia402_sdo_silent"), std::string::npos);
  EXPECT_NE(error_of(cia402_scenario_with("  cia402_read_only: {joint: 0, index: 0x1G}\n"))
                .find("faults.cia402_read_only.index"),
            std::string::npos);
  EXPECT_NE(error_of(cia402_scenario_with("  cia402_read_only: {joint: 0, index: 0x6060, sub: 1}\n"))
                .find("faults.cia402_read_only.sub"),
            std::string::npos);
  EXPECT_NE(error_of(cia402_scenario_with("  cia402_wrong_identity: 0\n", "odrive")).find("drive_protocol: cia402"),
            std::string::npos);
}

}  // namespace
}  // namespace fj::sim
