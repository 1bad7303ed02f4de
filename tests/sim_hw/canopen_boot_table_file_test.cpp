// fj-canopen-config's boot table file read back for a layout (fj/sim/canopen_boot_table_file.hpp):
// the tables fj-controller --boot-table boots the drives with, and the errors that name the key.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/sim/canopen_boot_table_file.hpp"

namespace fj::sim {
namespace {

namespace co = protocol::canopen;

constexpr co::DriveIdentity kIdentity{0x12345678, 0x402, 0x00010002};

// The file as fj-canopen-config writes it (fj_canopen_config_main.cpp's write_json).
nlohmann::json file_of(const std::array<co::DefaultBootTable, 2>& tables) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& t : tables) {
    nlohmann::json writes = nlohmann::json::array();
    for (std::size_t i = 0; i < t.n_writes; ++i)
      writes.push_back({{"index", t.writes[i].index}, {"subindex", t.writes[i].subindex},
                        {"size_bytes", t.writes[i].size_bytes}, {"value", t.writes[i].value}, {"name", "x"}});
    nodes.push_back({{"node_id", t.node_id}, {"eds", "drive.eds"},
                     {"identity", {{"vendor_id", t.identity.vendor_id}, {"product_code", t.identity.product_code},
                                   {"revision", t.identity.revision}}},
                     {"writes", writes}});
  }
  return {{"format", "flexjoint-canopen-boot-table"}, {"version", 1}, {"bus", "bus.yaml"}, {"nodes", nodes}};
}

std::string write_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "fj_canopen_boot_table_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// The message of the error reading `text` for nodes {1, 2}; empty if it was read.
std::string error_of(const std::string& name, const std::string& text) {
  try {
    (void)read_boot_table_file<2>(write_file(name, text), {1, 2});
  } catch (const BootTableFileError& e) {
    return e.what();
  }
  return "";
}

std::array<co::DefaultBootTable, 2> two_tables() {
  co::DefaultBootOptions rpdo_timeout;
  rpdo_timeout.rpdo_timeout_ms = 20;
  return {co::default_boot_table(1, kIdentity), co::default_boot_table(2, kIdentity, rpdo_timeout)};
}

TEST(CanopenBootTableFile, EachDriveGetsItsNodesTableEntryForEntry) {
  const auto tables = two_tables();
  // The layout's joints in the other order than the file's nodes.
  const auto read = read_boot_table_file<2>(write_file("ok.json", file_of(tables).dump()), {2, 1});
  for (std::size_t j = 0; j < 2; ++j) {
    const co::DefaultBootTable& want = tables[1 - j];
    EXPECT_EQ(read[j].node_id, want.node_id);
    EXPECT_EQ(read[j].identity.vendor_id, want.identity.vendor_id);
    EXPECT_EQ(read[j].identity.product_code, want.identity.product_code);
    EXPECT_EQ(read[j].identity.revision, want.identity.revision);
    ASSERT_EQ(read[j].n_writes, want.n_writes);
    for (std::size_t i = 0; i < want.n_writes; ++i) EXPECT_EQ(read[j].writes[i], want.writes[i]) << "write " << i;
    EXPECT_TRUE(read[j].validate().ok());
  }
  EXPECT_EQ(read[0].n_writes, read[1].n_writes + 1);  // node 2's RPDO timeout 0x1400:05
}

TEST(CanopenBootTableFile, ABadFileIsRefusedNamingTheKey) {
  const auto tables = two_tables();
  EXPECT_NE(error_of("not_json.json", "{ nodes: ").find("not JSON"), std::string::npos);
  nlohmann::json f = file_of(tables);
  f["format"] = "other";
  EXPECT_NE(error_of("format.json", f.dump()).find("format flexjoint-canopen-boot-table"), std::string::npos);
  f = file_of(tables);
  f["nodes"].erase(1);
  EXPECT_NE(error_of("missing.json", f.dump()).find("no table for node 2 (joint 2)"), std::string::npos);
  f = file_of(tables);
  f["nodes"][0]["writes"][3]["size_bytes"] = 3;
  EXPECT_NE(error_of("size.json", f.dump()).find("nodes[0]: boot_table.writes.size_bytes"), std::string::npos);
  f = file_of(tables);
  f["nodes"][1]["writes"][0]["value"] = -1;
  EXPECT_NE(error_of("value.json", f.dump()).find("nodes[1].writes[0].value: must be an integer"), std::string::npos);
  f = file_of(tables);
  f["nodes"][0]["identity"].erase("revision");
  EXPECT_NE(error_of("identity.json", f.dump()).find("nodes[0].identity.revision: missing"), std::string::npos);
  f = file_of(tables);
  while (f["nodes"][0]["writes"].size() <= protocol::cia402::kMaxBootWrites) f["nodes"][0]["writes"].push_back(f["nodes"][0]["writes"][0]);
  EXPECT_NE(error_of("long.json", f.dump()).find("the bus holds 32"), std::string::npos);
  EXPECT_NE(error_of("dir_missing/x.json", "").find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace fj::sim
