#pragma once
// The boot tables fj-canopen-config writes with --out (JSON: format
// "flexjoint-canopen-boot-table", version 1, nodes [{node_id, identity {vendor_id, product_code,
// revision}, writes [{index, subindex, size_bytes, value, name}]}]), read for the drives of a
// layout: table j is the file's entry for node_ids[j]. Host only (heap, exceptions): fj-controller
// reads it once before its loop starts. A malformed file, a missing node or an entry the bus
// cannot hold is a BootTableFileError naming the file and the key.
#include <array>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"

namespace fj::sim {

class BootTableFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::uint32_t boot_table_number(const nlohmann::json& j, const std::string& where, std::uint32_t max) {
  if (!j.is_number_unsigned() || j.get<std::uint64_t>() > max)
    throw BootTableFileError(where + ": must be an integer 0.." + std::to_string(max));
  return static_cast<std::uint32_t>(j.get<std::uint64_t>());
}
inline const nlohmann::json& boot_table_key(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw BootTableFileError(where + "." + key + ": missing");
  return j.at(key);
}
}  // namespace detail

template <std::size_t N>
std::array<protocol::cia402::BusBootTable, N> read_boot_table_file(const std::string& path,
                                                                   const std::array<std::uint8_t, N>& node_ids) {
  namespace co = protocol::canopen;
  std::ifstream in(path);
  if (!in) throw BootTableFileError(path + ": cannot open");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw BootTableFileError(path + ": not JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || doc.value("format", std::string()) != "flexjoint-canopen-boot-table" ||
      !doc.contains("version") || doc["version"] != 1)
    throw BootTableFileError(path + ": not a boot table of fj-canopen-config (format flexjoint-canopen-boot-table, version 1)");
  const nlohmann::json& nodes = detail::boot_table_key(doc, "nodes", path);
  if (!nodes.is_array()) throw BootTableFileError(path + ".nodes: must be a list");
  std::array<protocol::cia402::BusBootTable, N> tables{};
  std::array<bool, N> found{};
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string w = path + ".nodes[" + std::to_string(i) + "]";
    const nlohmann::json& n = nodes[i];
    const auto node = static_cast<std::uint8_t>(detail::boot_table_number(detail::boot_table_key(n, "node_id", w), w + ".node_id", 127));
    std::size_t j = 0;
    while (j < N && node_ids[j] != node) ++j;
    if (j == N) continue;  // a drive of another bus or controller
    if (found[j]) throw BootTableFileError(w + ".node_id: node " + std::to_string(node) + " given twice");
    found[j] = true;
    const nlohmann::json& id = detail::boot_table_key(n, "identity", w);
    protocol::cia402::BusBootTable t{node, {}, {}, 0};
    t.identity.vendor_id = detail::boot_table_number(detail::boot_table_key(id, "vendor_id", w + ".identity"), w + ".identity.vendor_id", 0xFFFFFFFFu);
    t.identity.product_code = detail::boot_table_number(detail::boot_table_key(id, "product_code", w + ".identity"), w + ".identity.product_code", 0xFFFFFFFFu);
    t.identity.revision = detail::boot_table_number(detail::boot_table_key(id, "revision", w + ".identity"), w + ".identity.revision", 0xFFFFFFFFu);
    const nlohmann::json& writes = detail::boot_table_key(n, "writes", w);
    if (!writes.is_array()) throw BootTableFileError(w + ".writes: must be a list");
    for (std::size_t k = 0; k < writes.size(); ++k) {
      const std::string we = w + ".writes[" + std::to_string(k) + "]";
      const nlohmann::json& e = writes[k];
      const co::SdoWriteEntry entry{
          static_cast<std::uint16_t>(detail::boot_table_number(detail::boot_table_key(e, "index", we), we + ".index", 0xFFFF)),
          static_cast<std::uint8_t>(detail::boot_table_number(detail::boot_table_key(e, "subindex", we), we + ".subindex", 0xFF)),
          static_cast<std::uint8_t>(detail::boot_table_number(detail::boot_table_key(e, "size_bytes", we), we + ".size_bytes", 4)),
          detail::boot_table_number(detail::boot_table_key(e, "value", we), we + ".value", 0xFFFFFFFFu)};
      if (!t.push(entry))
        throw BootTableFileError(w + ".writes: " + std::to_string(writes.size()) + " entries, the bus holds " +
                                 std::to_string(protocol::cia402::kMaxBootWrites));
    }
    if (const ConfigStatus st = t.validate(); !st.ok()) throw BootTableFileError(w + ": " + st.field);
    tables[j] = t;
  }
  for (std::size_t j = 0; j < N; ++j)
    if (!found[j])
      throw BootTableFileError(path + ": no table for node " + std::to_string(node_ids[j]) + " (joint " +
                               std::to_string(j + 1) + ")");
  return tables;
}

}  // namespace fj::sim
