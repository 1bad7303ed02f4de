// The bus file read and each drive's EDS checked against the boot sequence
// (fj/sim/canopen_bus_config.hpp).
#include "fj/sim/canopen_bus_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <span>

#include "fj/sim/eds.hpp"

namespace fj::sim::canopen {

namespace {

namespace co = protocol::canopen;

struct BadInput {
  std::string what;
};

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%X", v);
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

std::vector<BusNode> read_bus(const std::string& path, const std::string& default_eds) {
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
  std::vector<BusNode> out;
  std::set<std::uint32_t> ids;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string w = path + ": nodes[" + std::to_string(i) + "]";
    const YAML::Node n = nodes[i];
    check_keys(n, w, {"node_id", "eds", "identity", "rated_torque_mNm", "heartbeat_ms", "rpdo_timeout_ms"});
    BusNode d;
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

ConfiguredDrive configure_drive(const BusNode& n) {
  const EdsLoad load = load_eds_file(n.eds_path);
  if (!load.eds) throw BadInput{load.error};
  const Eds& eds = *load.eds;
  const std::string node = "node " + std::to_string(n.node_id) + ": ";
  std::vector<std::string> defects;
  co::DriveIdentity id{eds.device.vendor_number, eds.device.product_number, eds.device.revision_number};
  if (n.identity) {
    const co::DriveIdentity& want = *n.identity;
    auto differs = [&](const char* field, std::uint32_t bus_v, bool has, std::uint32_t eds_v, const char* key) {
      if (bus_v != 0 && has && bus_v != eds_v)
        defects.push_back(node + "identity." + field + " " + hex(bus_v) + " differs from " + n.eds_path +
                          "'s [DeviceInfo] " + key + " " + hex(eds_v));
    };
    differs("vendor_id", want.vendor_id, eds.device.has_vendor_number, eds.device.vendor_number, "VendorNumber");
    differs("product_code", want.product_code, eds.device.has_product_number, eds.device.product_number, "ProductNumber");
    differs("revision", want.revision, eds.device.has_revision_number, eds.device.revision_number, "RevisionNumber");
    id = want;
  }
  ConfiguredDrive c{n, co::default_boot_table(n.node_id, id, n.boot), {}, {}};
  if (const ConfigStatus s = c.table.validate(); !s.ok()) throw BadInput{node + s.field};
  for (const auto& p : check_boot_objects(eds, std::span<const co::SdoWriteEntry>(c.table.writes.data(), c.table.n_writes)))
    defects.push_back(node + n.eds_path + ": " + p);
  for (std::size_t i = 0; i < c.table.n_writes; ++i) {
    const ObjectEntry* e = eds.find(c.table.writes[i].index, c.table.writes[i].subindex);
    c.names.push_back(e != nullptr ? e->name : "");
  }
  c.defects = std::move(defects);
  return c;
}

}  // namespace

std::size_t BusConfig::defect_count() const {
  std::size_t n = 0;
  for (const auto& d : drives) n += d.defects.size();
  return n;
}

std::string BusConfig::describe() const {
  if (!error.empty()) return error;
  std::string s;
  for (const auto& d : drives)
    for (const auto& m : d.defects) s += (s.empty() ? "" : "\n") + m;
  return s;
}

BusConfig configure_bus(const std::string& bus_path, const std::string& default_eds) {
  BusConfig out;
  try {
    for (const BusNode& n : read_bus(bus_path, default_eds)) out.drives.push_back(configure_drive(n));
  } catch (const BadInput& e) {
    out.error = e.what;
  } catch (const YAML::Exception& e) {
    out.error = bus_path + ": " + e.what();
  }
  return out;
}

bool eds_support() { return true; }

}  // namespace fj::sim::canopen
