#pragma once
// CANopen electronic data sheets (EDS, CiA 306) read with libinih, and the check that an EDS has
// what flexjoint's boot sequence needs. Host only (heap, strings).
//
// load_eds: the objects listed in [MandatoryObjects], [OptionalObjects] and
// [ManufacturerObjects] (SupportedObjects=N, 1=0x1000, ...), each from its section [XXXX] (a VAR,
// ObjectType 0x7) or [XXXXsubY] sections (ARRAY 0x8 / RECORD 0x9, SubNumber of them). Every
// entry needs DataType and AccessType; DefaultValue (decimal, 0x hex, octal with a leading 0,
// optionally $NODEID+ before or after it), LowLimit, HighLimit and PDOMapping are optional.
// CompactSubObj=N (compact storage) gives sub 0 and subs 1..N of the object's type. DOMAIN objects (ObjectType 0x2) and entries of the data types ObjectEntry has no room for
// (REAL32, 64-bit, OCTET_STRING, ...) are listed in `unsupported`, not in `entries`. Any other
// defect is an error naming the object (e.g. "EDS object 0x1400sub1: DataType missing"), or
// the line for text that is not INI.
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/sim/canopen_od.hpp"

namespace fj::sim::canopen {

// "0x6060" for a VAR's entry (sub-index 0 of an object without sub-sections), else "0x1400sub1".
std::string object_name(std::uint16_t index, std::uint8_t sub, bool var = false);

struct EdsUnsupportedEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint16_t data_type = 0;  // CiA 301 type index; 0 for a DOMAIN object
};

struct EdsDeviceInfo {
  std::string vendor_name, product_name;
  bool has_vendor_number = false, has_product_number = false, has_revision_number = false;
  std::uint32_t vendor_number = 0, product_number = 0, revision_number = 0;
};

class Eds {
 public:
  Eds() = default;
  Eds(const Eds&) = delete;  // entries point into strings_
  Eds& operator=(const Eds&) = delete;

  std::string origin;  // the file, for messages
  EdsDeviceInfo device;
  std::vector<ObjectEntry> entries;
  std::vector<EdsUnsupportedEntry> unsupported;
  std::vector<std::uint16_t> var_objects;  // indices given as VAR (named without "sub0")

  const ObjectEntry* find(std::uint16_t index, std::uint8_t sub) const;
  const EdsUnsupportedEntry* find_unsupported(std::uint16_t index, std::uint8_t sub) const;
  bool has_index(std::uint16_t index) const;
  bool is_var(std::uint16_t index) const;
  const char* keep(std::string s);  // a stable copy for ObjectEntry::name / text

 private:
  std::deque<std::string> strings_;
};

struct EdsLoad {
  std::unique_ptr<Eds> eds;  // null on error
  std::string error;
};

EdsLoad load_eds_file(const std::string& path);
EdsLoad parse_eds(const std::string& text, const std::string& origin);

// What flexjoint's boot sequence does to a drive, as objects the EDS must describe: the writes
// of a boot table (each: present, writable, of size size_bytes, its value within the EDS's
// limits), the identity 0x1018 sub 1..3 it reads (present, readable, UNSIGNED32), and the
// objects its PDO mapping entries name (present, PDO-mappable, of the mapped length, RPDO ones
// writable, TPDO ones readable). One message per defect, each naming the object; empty: fit.
std::vector<std::string> check_boot_objects(const Eds& eds,
                                            std::span<const protocol::canopen::SdoWriteEntry> writes);

}  // namespace fj::sim::canopen
