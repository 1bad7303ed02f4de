// fj-canopen-config: checks that each drive's EDS (CiA 306) has every object flexjoint's boot
// sequence reads and writes, with the right type, access and limits, and writes the boot
// tables (fj/protocol/canopen_boot_table.hpp): a JSON file for fj-controller, or a C++ header
// for a target image. docs/drives.md has the bus file and an example.
//
// Exit status: 0 every drive fits; 2 bad input (an unreadable or malformed EDS or bus file, a
// drive whose EDS lacks an object or describes it otherwise; every message names the object);
// 1 an output file cannot be written.
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/sim/eds.hpp"

namespace {

namespace co = fj::protocol::canopen;
namespace od = fj::sim::canopen;

struct BadInput {
  std::string what;
};

std::string hex(std::uint32_t v, int digits = 0) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

// A YAML scalar as an unsigned integer: decimal or 0x hex, within [lo, hi].
std::uint32_t number(const YAML::Node& n, const std::string& where, std::uint64_t lo, std::uint64_t hi) {
  if (!n.IsScalar()) throw BadInput{where + ": expected a number"};
  const std::string s = n.Scalar();
  const bool is_hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  const std::string digits = is_hex ? s.substr(2) : s;
  bool ok = !digits.empty();
  for (char c : digits) ok = ok && (is_hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0 : (c >= '0' && c <= '9'));
  errno = 0;
  const unsigned long long v = ok ? std::strtoull(digits.c_str(), nullptr, is_hex ? 16 : 10) : 0;
  if (!ok || errno != 0 || v < lo || v > hi)
    throw BadInput{where + ": '" + s + "' is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi)};
  return static_cast<std::uint32_t>(v);
}

void check_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) {
  if (!map.IsMap()) throw BadInput{where + ": expected a mapping"};
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (allowed.count(k) == 0) throw BadInput{where + "." + k + ": unknown key"};
  }
}

struct Node {
  std::uint8_t node_id = 0;
  std::string eds_path;
  std::optional<co::DriveIdentity> identity;
  co::DefaultBootOptions boot;
};

std::vector<Node> read_bus(const std::string& path, const std::string& default_eds) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw BadInput{path + ": " + e.what()};
  }
  check_keys(root, path, {"nodes"});
  const YAML::Node nodes = root["nodes"];
  if (!nodes || !nodes.IsSequence() || nodes.size() == 0) throw BadInput{path + ": nodes: expected a non-empty list"};
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<Node> out;
  std::set<std::uint32_t> ids;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string w = path + ": nodes[" + std::to_string(i) + "]";
    const YAML::Node n = nodes[i];
    check_keys(n, w, {"node_id", "eds", "identity", "rated_torque_mNm", "heartbeat_ms", "rpdo_timeout_ms"});
    Node d;
    if (!n["node_id"]) throw BadInput{w + ".node_id: missing"};
    d.node_id = static_cast<std::uint8_t>(number(n["node_id"], w + ".node_id", 1, 127));
    if (!ids.insert(d.node_id).second) throw BadInput{w + ".node_id: " + std::to_string(d.node_id) + " given twice"};
    if (n["eds"]) {
      const std::filesystem::path p = n["eds"].as<std::string>();
      d.eds_path = (p.is_absolute() ? p : dir / p).string();
    } else if (!default_eds.empty()) {
      d.eds_path = default_eds;
    } else {
      throw BadInput{w + ".eds: missing (and no --eds given)"};
    }
    if (const YAML::Node id = n["identity"]) {
      check_keys(id, w + ".identity", {"vendor_id", "product_code", "revision"});
      co::DriveIdentity v{0, 0, 0};
      if (id["vendor_id"]) v.vendor_id = number(id["vendor_id"], w + ".identity.vendor_id", 0, 0xFFFFFFFF);
      if (id["product_code"]) v.product_code = number(id["product_code"], w + ".identity.product_code", 0, 0xFFFFFFFF);
      if (id["revision"]) v.revision = number(id["revision"], w + ".identity.revision", 0, 0xFFFFFFFF);
      d.identity = v;
    }
    if (n["rated_torque_mNm"]) d.boot.rated_torque_mNm = number(n["rated_torque_mNm"], w + ".rated_torque_mNm", 1, 0xFFFFFFFF);
    if (n["heartbeat_ms"]) d.boot.heartbeat_ms = static_cast<std::uint16_t>(number(n["heartbeat_ms"], w + ".heartbeat_ms", 0, 0xFFFF));
    if (n["rpdo_timeout_ms"])
      d.boot.rpdo_timeout_ms = static_cast<std::uint16_t>(number(n["rpdo_timeout_ms"], w + ".rpdo_timeout_ms", 0, 0xFFFF));
    out.push_back(d);
  }
  return out;
}

struct Configured {
  Node node;
  co::DefaultBootTable table;
  std::vector<std::string> names;  // ParameterName of each write
};

void write_json(const std::string& path, const std::string& bus, const std::vector<Configured>& all) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& c : all) {
    nlohmann::json writes = nlohmann::json::array();
    for (std::size_t i = 0; i < c.table.n_writes; ++i) {
      const auto& e = c.table.writes[i];
      writes.push_back({{"index", e.index}, {"subindex", e.subindex}, {"size_bytes", e.size_bytes},
                        {"value", e.value}, {"name", c.names[i]}});
    }
    nodes.push_back({{"node_id", c.node.node_id},
                     {"eds", c.node.eds_path},
                     {"identity",
                      {{"vendor_id", c.table.identity.vendor_id},
                       {"product_code", c.table.identity.product_code},
                       {"revision", c.table.identity.revision}}},
                     {"writes", writes}});
  }
  const nlohmann::json doc = {{"format", "flexjoint-canopen-boot-table"}, {"version", 1}, {"bus", bus}, {"nodes", nodes}};
  std::ofstream f(path);
  f << doc.dump(2) << "\n";
  if (!f) throw std::runtime_error("cannot write " + path);
}

void write_header(const std::string& path, const std::string& bus, const std::vector<Configured>& all) {
  std::ofstream f(path);
  f << "#pragma once\n"
    << "// Generated by fj-canopen-config from " << std::filesystem::path(bus).filename().string()
    << ": the CANopen boot tables of " << all.size() << " drive(s), in bus-file order. Do not edit;\n"
    << "// regenerate with fj-canopen-config --bus ... --header ....\n"
    << "#include <array>\n\n#include \"fj/protocol/canopen_boot_table.hpp\"\n\n"
    << "namespace fj::generated {\n\n"
    << "inline constexpr std::array<fj::protocol::canopen::DefaultBootTable, " << all.size()
    << "> kCanopenBootTables{{\n";
  for (const auto& c : all) {
    const auto& id = c.table.identity;
    f << "    {" << int{c.node.node_id} << ", {" << hex(id.vendor_id) << "u, " << hex(id.product_code) << "u, "
      << hex(id.revision) << "u},\n     {{\n";
    for (std::size_t i = 0; i < c.table.kMaxWrites; ++i) {
      const auto& e = c.table.writes[i];
      f << "         {" << hex(e.index, 4) << ", " << int{e.subindex} << ", " << int{e.size_bytes} << ", "
        << hex(e.value) << "u},";
      if (i < c.table.n_writes) f << "  // " << c.names[i];
      f << "\n";
    }
     f << "     }},\n     " << c.table.n_writes << "},\n";
  }
  f << "}};\n\n}  // namespace fj::generated\n";
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-canopen-config: check CiA 402 drives' EDS files against flexjoint's boot sequence and write the boot tables"};
  std::string eds_path, bus_path, out_path, header_path;
  app.add_option("--eds", eds_path, "EDS (CiA 306) of the drives whose bus-file entry names none");
  app.add_option("--bus", bus_path, "bus file (YAML): nodes with node_id, eds, identity, rated_torque_mNm, heartbeat_ms, rpdo_timeout_ms")
      ->required();
  app.add_option("--out", out_path, "write the boot tables as JSON (for fj-controller)");
  app.add_option("--header", header_path, "write the boot tables as a C++ header (for a target image)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Configured> all;
  int defects = 0;
  try {
    for (const Node& n : read_bus(bus_path, eds_path)) {
      const od::EdsLoad load = od::load_eds_file(n.eds_path);
      if (!load.eds) throw BadInput{load.error};
      const od::Eds& eds = *load.eds;
      co::DriveIdentity id{eds.device.vendor_number, eds.device.product_number, eds.device.revision_number};
      if (n.identity) {
        const co::DriveIdentity& want = *n.identity;
        auto differs = [&](const char* field, std::uint32_t bus_v, bool has, std::uint32_t eds_v, const char* key) {
          if (bus_v != 0 && has && bus_v != eds_v) {
            std::cerr << "fj-canopen-config: node " << int{n.node_id} << ": identity." << field << " " << hex(bus_v)
                      << " differs from " << n.eds_path << "'s [DeviceInfo] " << key << " " << hex(eds_v) << "\n";
            ++defects;
          }
        };
        differs("vendor_id", want.vendor_id, eds.device.has_vendor_number, eds.device.vendor_number, "VendorNumber");
        differs("product_code", want.product_code, eds.device.has_product_number, eds.device.product_number, "ProductNumber");
        differs("revision", want.revision, eds.device.has_revision_number, eds.device.revision_number, "RevisionNumber");
        id = want;
      }
      Configured c{n, co::default_boot_table(n.node_id, id, n.boot), {}};
      if (const fj::ConfigStatus s = c.table.validate(); !s.ok())
        throw BadInput{"node " + std::to_string(n.node_id) + ": " + s.field};
      const auto problems = od::check_boot_objects(
          eds, std::span<const co::SdoWriteEntry>(c.table.writes.data(), c.table.n_writes));
      for (const auto& p : problems) std::cerr << "fj-canopen-config: node " << int{n.node_id} << ": " << n.eds_path << ": " << p << "\n";
      defects += static_cast<int>(problems.size());
      for (std::size_t i = 0; i < c.table.n_writes; ++i) {
        const od::ObjectEntry* e = eds.find(c.table.writes[i].index, c.table.writes[i].subindex);
        c.names.push_back(e != nullptr ? e->name : "");
      }
      if (problems.empty())
        std::cout << "node " << int{n.node_id} << ": " << n.eds_path << ": fits the boot sequence ("
                  << c.table.n_writes << " SDO writes, identity " << hex(id.vendor_id) << " / " << hex(id.product_code)
                  << " / " << hex(id.revision) << ")\n";
      all.push_back(std::move(c));
    }
  } catch (const BadInput& e) {
    std::cerr << "fj-canopen-config: " << e.what << "\n";
    return 2;
  } catch (const YAML::Exception& e) {
    std::cerr << "fj-canopen-config: " << bus_path << ": " << e.what() << "\n";
    return 2;
  }
  if (defects > 0) {
    std::cerr << "fj-canopen-config: " << defects << " defect(s); no boot table written\n";
    return 2;
  }
  try {
    if (!out_path.empty()) write_json(out_path, bus_path, all);
    if (!header_path.empty()) write_header(header_path, bus_path, all);
  } catch (const std::exception& e) {
    std::cerr << "fj-canopen-config: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
