// hardware.cia402_boot_bus: the scenario names a CANopen bus file, and the drives boot from the
// tables of its drives' EDS files (checked as fj-canopen-config checks them), in place of the
// default tables; a defect, a count or node order that does not fit the arm, or a rated torque
// the loop does not scale by is a ScenarioError naming the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
namespace {

namespace co = protocol::canopen;

const std::string kDrives = FJ_DRIVES_DIR;

std::string scenario_with(const std::string& hardware) {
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
hardware: {drive_protocol: cia402, cia402_rated_torque_mNm: 500, )" +
         hardware + "}\n";
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "t.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// This process's own directory: the presets' test runs may overlap.
std::filesystem::path work_dir() {
  const auto dir = std::filesystem::temp_directory_path() / ("fj_cia402_boot_bus_test." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A bus file in work_dir(), its nodes on the shipped EDS.
std::string bus_file(const std::string& name, const std::string& nodes) {
  const auto dir = work_dir();
  const std::string path = (dir / name).string();
  std::ofstream(path) << "nodes:\n" << nodes;
  return path;
}

std::string node(int id, int rated_mNm = 500) {
  return "  - {node_id: " + std::to_string(id) + ", eds: " + kDrives + "/flexjoint_cia402_sim.eds, rated_torque_mNm: " +
         std::to_string(rated_mNm) + ", heartbeat_ms: 50, rpdo_timeout_ms: 20}\n";
}

TEST(Cia402BootBus, TheDrivesBootFromTheBusFilesTables) {
  // The shipped bus of paper-case1-cia402 (RPDO timeout 20 ms, heartbeat 100 ms), by its name
  // in host_sim/drives/: its EDS-derived tables are the default ones, write for write.
  const Scenario sc = parse_scenario(scenario_with("cia402_boot: sdo, cia402_boot_bus: paper-case1-cia402.bus.yaml"), "t.yaml");
  ASSERT_EQ(sc.hardware.cia402_boot_tables.size(), 2u);
  const auto c = build_firmware_path_config<2>(sc);
  ASSERT_TRUE(c.rig.cia402_sdo_boot);
  for (std::size_t j = 0; j < 2; ++j) {
    const auto want = protocol::cia402::to_bus_boot_table(co::default_boot_table(
        static_cast<std::uint8_t>(j + 1), {0x464A5349u, 0x402u, 0x10000u}, co::DefaultBootOptions{500, 100, 20}));
    const auto& got = c.rig.cia402_boot_tables[j];
    EXPECT_EQ(got.node_id, want.node_id);
    EXPECT_EQ(got.identity, want.identity);
    ASSERT_EQ(got.n_writes, want.n_writes);
    for (std::size_t i = 0; i < got.n_writes; ++i) EXPECT_EQ(got.writes[i], want.writes[i]) << "write " << i;
  }
  // A drives' watchdog other than the file's RPDO timeout: refused, the drive's timeout being
  // what its boot writes.
  Scenario other = sc;
  other.hardware.watchdog_timeout_us = 50'000;
  try {
    build_firmware_path_config<2>(other);
    ADD_FAILURE() << "a watchdog of 50 ms against the file's 20 ms was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("node 1's rpdo_timeout_ms is 20, but the drives' watchdog (hardware.watchdog_timeout_us) is 50000 us"),
              std::string::npos)
        << e.what();
  }
}

TEST(Cia402BootBus, ItsOwnBusFileGivesItsOwnHeartbeat) {
  const std::string bus = bus_file("own.yaml", node(1) + node(2));
  const auto c = build_firmware_path_config<2>(parse_scenario(scenario_with("cia402_boot: sdo, cia402_boot_bus: " + bus), "t.yaml"));
  bool heartbeat_written = false;
  for (std::size_t i = 0; i < c.rig.cia402_boot_tables[1].n_writes; ++i) {
    const auto& e = c.rig.cia402_boot_tables[1].writes[i];
    if (e.index == co::kIndexHeartbeatProducer) heartbeat_written = e.value == 50;
  }
  EXPECT_TRUE(heartbeat_written);
}

TEST(Cia402BootBus, WhatDoesNotFitIsRefusedNamingTheKey) {
  const std::string key = "hardware.cia402_boot_bus";
  // Needs the boot by SDO.
  EXPECT_NE(error_of(scenario_with("cia402_boot: none, cia402_boot_bus: paper-case1-cia402.bus.yaml")).find(key + ": needs cia402_boot: sdo"),
            std::string::npos);
  // A missing file.
  EXPECT_NE(error_of(scenario_with("cia402_boot: sdo, cia402_boot_bus: no-such.bus.yaml")).find(key + ": no-such.bus.yaml"),
            std::string::npos);
  // One drive for two joints.
  EXPECT_NE(error_of(scenario_with("cia402_boot: sdo, cia402_boot_bus: " + bus_file("one.yaml", node(1))))
                .find("has 1 drives; the arm has 2 joints"),
            std::string::npos);
  // Nodes out of joint order.
  EXPECT_NE(error_of(scenario_with("cia402_boot: sdo, cia402_boot_bus: " + bus_file("order.yaml", node(2) + node(1))))
                .find("nodes[0].node_id: 2; joint 1's drive is node 1"),
            std::string::npos);
  // A rated torque the loop does not scale by.
  EXPECT_NE(error_of(scenario_with("cia402_boot: sdo, cia402_boot_bus: " + bus_file("rated.yaml", node(1) + node(2, 1000))))
                .find("nodes[1].rated_torque_mNm: 1000 (0x6076), but hardware.cia402_rated_torque_mNm is 500"),
            std::string::npos);
  // An EDS without an object the boot writes: named, as fj-canopen-config names it.
  const auto dir = work_dir();
  {
    std::ifstream in(kDrives + "/flexjoint_cia402_sim.eds");
    std::ofstream out(dir / "ro.eds");
    std::string line;
    bool in_6060 = false;
    while (std::getline(in, line)) {
      if (line.rfind("[", 0) == 0) in_6060 = line == "[6060]";
      if (in_6060 && line == "AccessType=rw") line = "AccessType=ro";
      out << line << "\n";
    }
  }
  const std::string ro_node = "  - {node_id: 1, eds: " + (dir / "ro.eds").string() + ", rated_torque_mNm: 500}\n";
  EXPECT_NE(error_of(scenario_with("cia402_boot: sdo, cia402_boot_bus: " + bus_file("ro.yaml", ro_node + node(2))))
                .find("node 1: " + (dir / "ro.eds").string() + ": EDS object 0x6060: AccessType=ro"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fj::sim
