// EDS (CiA 306) files read with libinih into ObjectEntry tables, and the boot-sequence check
// of fj/sim/eds.hpp.
#include "fj/sim/eds.hpp"

#include <ini.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>

namespace fj::sim::canopen {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

// An integer as CiA 306 writes them: decimal, 0x hex, or octal with a leading 0; a sign.
std::optional<std::int64_t> parse_integer(const std::string& raw) {
  const std::string s = trim(raw);
  if (s.empty()) return std::nullopt;
  std::size_t i = 0;
  const bool negative = s[0] == '-';
  if (s[0] == '-' || s[0] == '+') i = 1;
  if (i >= s.size()) return std::nullopt;
  int base = 10;
  if (s.size() > i + 1 && s[i] == '0' && (s[i + 1] == 'x' || s[i + 1] == 'X')) {
    base = 16;
    i += 2;
  } else if (s.size() > i + 1 && s[i] == '0') {
    base = 8;
    i += 1;
  }
  if (i >= s.size()) return std::nullopt;
  const std::string digits = s.substr(i);
  for (char c : digits)
    if (!(base == 16 ? std::isxdigit(static_cast<unsigned char>(c)) : (c >= '0' && c < '0' + base)))
      return std::nullopt;
  errno = 0;
  const unsigned long long v = std::strtoull(digits.c_str(), nullptr, base);
  if (errno != 0 || v > 0xFFFF'FFFF'FFFFull) return std::nullopt;
  const auto mag = static_cast<std::int64_t>(v);
  return negative ? -mag : mag;
}

// The INI as sections (lower-case names) of keys (lower-case) in file order of first sight.
struct IniData {
  std::map<std::string, std::map<std::string, std::string>> sections;
  std::string duplicate;  // the first "[section] key" given twice
};

int on_ini_value(void* user, const char* section, const char* name, const char* value) {
  auto* d = static_cast<IniData*>(user);
  auto& keys = d->sections[lower(section)];
  const std::string key = lower(name);
  if (keys.count(key) != 0 && d->duplicate.empty()) d->duplicate = "[" + std::string(section) + "] " + name;
  keys[key] = value;
  return 1;
}

struct Builder {
  Eds& eds;
  IniData& ini;
  std::string error;

  const std::map<std::string, std::string>* section(const std::string& name) const {
    const auto it = ini.sections.find(lower(name));
    return it == ini.sections.end() ? nullptr : &it->second;
  }
  static const std::string* key(const std::map<std::string, std::string>& s, const char* k) {
    const auto it = s.find(k);
    return it == s.end() ? nullptr : &it->second;
  }
  bool fail(const std::string& what) {
    if (error.empty()) error = eds.origin + ": " + what;
    return false;
  }

  // A value for entry `e` (DefaultValue / LowLimit / HighLimit), within the type's range.
  bool value(const std::string& obj, const char* field, const std::string& raw, DataType t,
             std::int64_t& out, bool* plus_node_id) {
    std::string s = trim(raw);
    if (plus_node_id != nullptr) {
      *plus_node_id = false;
      const std::string l = lower(s);
      const auto at = l.find("$nodeid");
      if (at != std::string::npos) {
        std::string rest = l.substr(0, at) + l.substr(at + 7);
        rest = trim(rest);
        if (!rest.empty() && rest.front() == '+') rest = trim(rest.substr(1));
        else if (!rest.empty() && rest.back() == '+') rest = trim(rest.substr(0, rest.size() - 1));
        else if (!rest.empty()) return fail("EDS object " + obj + ": " + field + "=" + raw + " is not $NODEID+number");
        if (rest.empty()) rest = "0";
        s = rest;
        *plus_node_id = true;
      }
    }
    if (s.empty()) {
      out = 0;
      return true;
    }
    const auto v = parse_integer(s);
    if (!v) return fail("EDS object " + obj + ": " + field + "=" + raw + " is not a number");
    std::int64_t lo = 0, hi = 0;
    switch (t) {
      case DataType::kBoolean: lo = 0; hi = 1; break;
      case DataType::kInteger8: lo = -128; hi = 255; break;  // a hex bit pattern is accepted
      case DataType::kInteger16: lo = -32768; hi = 0xFFFF; break;
      case DataType::kInteger32: lo = std::numeric_limits<std::int32_t>::min(); hi = 0xFFFF'FFFFll; break;
      case DataType::kUnsigned8: lo = 0; hi = 0xFF; break;
      case DataType::kUnsigned16: lo = 0; hi = 0xFFFF; break;
      default: lo = 0; hi = 0xFFFF'FFFFll; break;
    }
    if (*v < lo || *v > hi)
      return fail("EDS object " + obj + ": " + field + "=" + raw + " is outside the range of " + describe(t));
    out = *v;
    return true;
  }

  // One entry (a VAR's or a sub-index's section).
  bool entry(const std::map<std::string, std::string>& s, std::uint16_t index, std::uint8_t sub,
             const std::string& obj) {
    const std::string* dt = key(s, "datatype");
    if (dt == nullptr) return fail("EDS object " + obj + ": DataType missing");
    const auto type_raw = parse_integer(*dt);
    if (!type_raw || *type_raw <= 0 || *type_raw > 0xFFFF) return fail("EDS object " + obj + ": DataType=" + *dt + " is not a type index");
    const std::string* at = key(s, "accesstype");
    if (at == nullptr) return fail("EDS object " + obj + ": AccessType missing");
    const std::string a = lower(trim(*at));
    Access access;
    if (a == "ro") access = Access::kRo;
    else if (a == "wo") access = Access::kWo;
    else if (a == "rw") access = Access::kRw;
    else if (a == "rwr") access = Access::kRwr;
    else if (a == "rww") access = Access::kRww;
    else if (a == "const") access = Access::kConst;
    else return fail("EDS object " + obj + ": AccessType=" + *at + " (expected ro, wo, rw, rwr, rww or const)");
    if (!is_known_type(static_cast<std::uint32_t>(*type_raw))) {
      eds.unsupported.push_back({index, sub, static_cast<std::uint16_t>(*type_raw)});
      return true;
    }
    ObjectEntry e;
    e.index = index;
    e.subindex = sub;
    e.type = static_cast<DataType>(*type_raw);
    e.access = access;
    const std::string* name = key(s, "parametername");
    e.name = eds.keep(name != nullptr ? trim(*name) : "");
    if (const std::string* pm = key(s, "pdomapping")) {
      const auto v = parse_integer(*pm);
      if (!v || (*v != 0 && *v != 1)) return fail("EDS object " + obj + ": PDOMapping=" + *pm + " (expected 0 or 1)");
      e.pdo_mappable = *v == 1;
    }
    const std::string* dv = key(s, "defaultvalue");
    if (e.type == DataType::kVisibleString) {
      e.text = eds.keep(dv != nullptr ? *dv : "");
    } else {
      std::int64_t v = 0;
      if (dv != nullptr && !value(obj, "DefaultValue", *dv, e.type, v, &e.default_plus_node_id)) return false;
      // Raw bits of the type's size (two's complement for a negative default).
      const std::uint8_t bytes = size_of(e.type);
      e.default_value = static_cast<std::uint32_t>(v) & (bytes >= 4 ? 0xFFFF'FFFFu : (1u << (8 * bytes)) - 1u);
      for (const char* f : {"lowlimit", "highlimit"}) {
        const std::string* lim = key(s, f);
        if (lim == nullptr || trim(*lim).empty()) continue;
        std::int64_t l = 0;
        if (!value(obj, f[0] == 'l' ? "LowLimit" : "HighLimit", *lim, e.type, l, nullptr)) return false;
        l = as_number(e.type, static_cast<std::uint32_t>(l));  // 0xFF of an INTEGER8 is -1
        if (f[0] == 'l') {
          e.has_low = true;
          e.low = l;
        } else {
          e.has_high = true;
          e.high = l;
        }
      }
      if (e.has_low && e.has_high && e.low > e.high)
        return fail("EDS object " + obj + ": LowLimit is above HighLimit");
      if (!e.default_plus_node_id && range_abort(e, e.default_value) != 0)
        return fail("EDS object " + obj + ": DefaultValue outside LowLimit..HighLimit");
    }
    eds.entries.push_back(e);
    return true;
  }

  bool object(std::uint16_t index, const char* list) {
    const std::string sec = hex(index, 4).substr(2);
    const auto* s = section(sec);
    const std::string obj = hex(index, 4);
    if (s == nullptr) return fail("EDS object " + obj + ": listed in [" + list + "] but has no section [" + sec + "]");
    std::int64_t ot = 7;
    if (const std::string* o = key(*s, "objecttype")) {
      const auto v = parse_integer(*o);
      if (!v) return fail("EDS object " + obj + ": ObjectType=" + *o + " is not a number");
      ot = *v;
    }
    if (ot == 0x7) {
      eds.var_objects.push_back(index);
      return entry(*s, index, 0, obj);
    }
    if (ot == 0x2) {  // DOMAIN
      eds.unsupported.push_back({index, 0, 0});
      return true;
    }
    if (ot != 0x8 && ot != 0x9)
      return fail("EDS object " + obj + ": ObjectType=" + std::to_string(ot) + " (expected 0x2, 0x7, 0x8 or 0x9)");
    if (const std::string* cs = key(*s, "compactsubobj")) {
      // CiA 306 compact storage: sub 0 (UNSIGNED8, ro, the count) and subs 1..N with the
      // object's own DataType, AccessType, PDOMapping and DefaultValue.
      const auto n = parse_integer(*cs);
      if (!n || *n < 1 || *n > 254) return fail("EDS object " + obj + ": CompactSubObj=" + *cs + " (expected 1..254)");
      std::map<std::string, std::string> count = {{"parametername", "Highest sub-index supported"},
                                                  {"datatype", "0x0005"},
                                                  {"accesstype", "ro"},
                                                  {"defaultvalue", std::to_string(*n)}};
      if (!entry(count, index, 0, object_name(index, 0))) return false;
      for (std::int64_t k = 1; k <= *n; ++k)
        if (!entry(*s, index, static_cast<std::uint8_t>(k), object_name(index, static_cast<std::uint8_t>(k))))
          return false;
      return true;
    }
    const std::string* sn = key(*s, "subnumber");
    if (sn == nullptr) return fail("EDS object " + obj + ": SubNumber (or CompactSubObj) missing (an ARRAY or RECORD)");
    const auto n = parse_integer(*sn);
    if (!n || *n < 1 || *n > 255) return fail("EDS object " + obj + ": SubNumber=" + *sn + " (expected 1..255)");
    std::int64_t found = 0;
    const std::size_t first = eds.entries.size();
    const std::string prefix = lower(sec) + "sub";
    for (const auto& [name, keys] : ini.sections) {
      if (name.rfind(prefix, 0) != 0) continue;
      const auto sub = parse_integer("0x" + name.substr(prefix.size()));
      if (!sub || *sub > 0xFF) return fail("EDS section [" + name + "]: not a sub-index of " + obj);
      ++found;
      if (!entry(keys, index, static_cast<std::uint8_t>(*sub), object_name(index, static_cast<std::uint8_t>(*sub))))
        return false;
    }
    std::sort(eds.entries.begin() + static_cast<std::ptrdiff_t>(first), eds.entries.end(),
              [](const ObjectEntry& x, const ObjectEntry& y) { return x.subindex < y.subindex; });
    if (found != *n)
      return fail("EDS object " + obj + ": SubNumber=" + std::to_string(*n) + " but " + std::to_string(found) +
                  " [" + sec + "subN] sections");
    return true;
  }

  bool list(const char* name, bool required) {
    const auto* s = section(name);
    if (s == nullptr) return required ? fail(std::string("EDS: section [") + name + "] missing") : true;
    const std::string* so = key(*s, "supportedobjects");
    if (so == nullptr) return fail(std::string("EDS [") + name + "]: SupportedObjects missing");
    const auto n = parse_integer(*so);
    if (!n || *n < 0 || *n > 0xFFFF) return fail(std::string("EDS [") + name + "]: SupportedObjects=" + *so);
    for (std::int64_t k = 1; k <= *n; ++k) {
      const std::string* v = key(*s, std::to_string(k).c_str());
      if (v == nullptr) return fail(std::string("EDS [") + name + "]: entry " + std::to_string(k) + " of " + std::to_string(*n) + " missing");
      const auto idx = parse_integer(*v);
      if (!idx || *idx < 1 || *idx > 0xFFFF) return fail(std::string("EDS [") + name + "]: " + std::to_string(k) + "=" + *v + " is not an object index");
      if (eds.has_index(static_cast<std::uint16_t>(*idx)) || eds.find_unsupported(static_cast<std::uint16_t>(*idx), 0) != nullptr)
        return fail("EDS object " + hex(static_cast<std::uint32_t>(*idx), 4) + ": listed twice");
      if (!object(static_cast<std::uint16_t>(*idx), name)) return false;
    }
    return true;
  }

  void device_info() {
    const auto* s = section("DeviceInfo");
    if (s == nullptr) return;
    auto number = [&](const char* k, bool& has, std::uint32_t& out) {
      if (const std::string* v = key(*s, k)) {
        const auto n = parse_integer(*v);
        if (n && *n >= 0 && *n <= 0xFFFF'FFFFll) {
          has = true;
          out = static_cast<std::uint32_t>(*n);
        } else {
          fail(std::string("EDS [DeviceInfo]: ") + k + "=" + *v + " is not a number");
        }
      }
    };
    if (const std::string* v = key(*s, "vendorname")) eds.device.vendor_name = trim(*v);
    if (const std::string* v = key(*s, "productname")) eds.device.product_name = trim(*v);
    number("vendornumber", eds.device.has_vendor_number, eds.device.vendor_number);
    number("productnumber", eds.device.has_product_number, eds.device.product_number);
    number("revisionnumber", eds.device.has_revision_number, eds.device.revision_number);
  }
};

EdsLoad build(IniData& ini, int rc, const std::string& origin) {
  EdsLoad out;
  if (rc < 0) {
    out.error = origin + ": cannot open";
    return out;
  }
  if (rc > 0) {
    out.error = origin + ": line " + std::to_string(rc) + " is not INI (a [section] or key=value line)";
    return out;
  }
  if (!ini.duplicate.empty()) {
    out.error = origin + ": " + ini.duplicate + " given twice";
    return out;
  }
  auto eds = std::make_unique<Eds>();
  eds->origin = origin;
  Builder b{*eds, ini, {}};
  b.device_info();
  if (b.error.empty() && b.list("MandatoryObjects", true) && b.list("OptionalObjects", false))
    b.list("ManufacturerObjects", false);
  if (!b.error.empty()) {
    out.error = b.error;
    return out;
  }
  for (std::uint16_t mandatory : {std::uint16_t{0x1000}, std::uint16_t{0x1001}, std::uint16_t{0x1018}})
    if (!eds->has_index(mandatory)) {
      out.error = origin + ": EDS object " + hex(mandatory, 4) + ": mandatory (CiA 301) but not described";
      return out;
    }
  out.eds = std::move(eds);
  return out;
}

}  // namespace

std::string object_name(std::uint16_t index, std::uint8_t sub, bool var) {
  std::string s = hex(index, 4);
  if (!var) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "sub%X", sub);
    s += buf;
  }
  return s;
}

const ObjectEntry* Eds::find(std::uint16_t index, std::uint8_t sub) const {
  for (const ObjectEntry& e : entries)
    if (e.index == index && e.subindex == sub) return &e;
  return nullptr;
}
const EdsUnsupportedEntry* Eds::find_unsupported(std::uint16_t index, std::uint8_t sub) const {
  for (const EdsUnsupportedEntry& e : unsupported)
    if (e.index == index && e.subindex == sub) return &e;
  return nullptr;
}
bool Eds::has_index(std::uint16_t index) const {
  return std::any_of(entries.begin(), entries.end(), [&](const ObjectEntry& e) { return e.index == index; });
}
bool Eds::is_var(std::uint16_t index) const {
  return std::find(var_objects.begin(), var_objects.end(), index) != var_objects.end();
}
const char* Eds::keep(std::string s) {
  strings_.push_back(std::move(s));
  return strings_.back().c_str();
}

EdsLoad load_eds_file(const std::string& path) {
  IniData ini;
  const int rc = ini_parse(path.c_str(), on_ini_value, &ini);
  return build(ini, rc, path);
}

EdsLoad parse_eds(const std::string& text, const std::string& origin) {
  IniData ini;
  const int rc = ini_parse_string(text.c_str(), on_ini_value, &ini);
  return build(ini, rc, origin);
}

std::vector<std::string> check_boot_objects(const Eds& eds,
                                            std::span<const protocol::canopen::SdoWriteEntry> writes) {
  std::vector<std::string> out;
  // A VAR, or an absent object's sub-index 0, is named without "sub0".
  auto name = [&](std::uint16_t i, std::uint8_t s) {
    return "EDS object " + object_name(i, s, eds.is_var(i) || (s == 0 && !eds.has_index(i)));
  };
  auto present = [&](std::uint16_t i, std::uint8_t s, const char* why) -> const ObjectEntry* {
    if (const ObjectEntry* e = eds.find(i, s)) return e;
    if (const EdsUnsupportedEntry* u = eds.find_unsupported(i, s))
      out.push_back(name(i, s) + ": DataType " + hex(u->data_type, 4) + " is not one " + why + " can use");
    else
      out.push_back(name(i, s) + ": missing (" + why + ")");
    return nullptr;
  };
  for (std::uint8_t s = 1; s <= 3; ++s) {
    const ObjectEntry* e = present(0x1018, s, "the boot sequence reads the identity");
    if (e == nullptr) continue;
    if (!readable(e->access) || e->type != DataType::kUnsigned32)
      out.push_back(name(0x1018, s) + ": must be a readable UNSIGNED32 (it is " + describe(e->type) + ", " +
                    describe(e->access) + ")");
  }
  for (const auto& w : writes) {
    const ObjectEntry* e = present(w.index, w.subindex, "the boot sequence writes it");
    if (e == nullptr) continue;
    if (!writable(e->access)) {
      out.push_back(name(w.index, w.subindex) + ": AccessType=" + describe(e->access) +
                    ", but the boot sequence writes it");
      continue;
    }
    if (size_of(e->type) != w.size_bytes) {
      out.push_back(name(w.index, w.subindex) + ": DataType " + describe(e->type) + ", but the boot sequence writes " +
                    std::to_string(w.size_bytes) + " bytes");
      continue;
    }
    if (range_abort(*e, w.value) != 0)
      out.push_back(name(w.index, w.subindex) + ": the value " + std::to_string(as_number(e->type, w.value)) +
                    " the boot sequence writes is outside its LowLimit..HighLimit");
    // A mapping entry: the mapped object must be mappable in that direction, with that length.
    const bool rpdo_map = w.index >= 0x1600 && w.index < 0x1800;
    const bool tpdo_map = w.index >= 0x1A00 && w.index < 0x1C00;
    if ((rpdo_map || tpdo_map) && w.subindex != 0 && w.value != 0) {
      const auto mi = static_cast<std::uint16_t>(w.value >> 16);
      const auto ms = static_cast<std::uint8_t>(w.value >> 8);
      const ObjectEntry* m = present(mi, ms, rpdo_map ? "an RPDO maps it" : "a TPDO maps it");
      if (m == nullptr) continue;
      const Access a = m->access;
      const bool dir = rpdo_map ? (a == Access::kWo || a == Access::kRw || a == Access::kRww)
                                : (a == Access::kRo || a == Access::kConst || a == Access::kRw || a == Access::kRwr);
      if (!m->pdo_mappable)
        out.push_back(name(mi, ms) + ": PDOMapping=0, but " + (rpdo_map ? "an RPDO" : "a TPDO") + " maps it");
      else if (!dir)
        out.push_back(name(mi, ms) + ": AccessType=" + describe(a) + " cannot be mapped to " +
                      (rpdo_map ? "an RPDO" : "a TPDO"));
      else if (8u * size_of(m->type) != (w.value & 0xFFu))
        out.push_back(name(mi, ms) + ": DataType " + describe(m->type) + ", but the mapping gives it " +
                      std::to_string(w.value & 0xFFu) + " bits");
    }
  }
  // One message per object (a mapped object named by several entries is reported once).
  std::vector<std::string> unique;
  for (auto& m : out)
    if (std::find(unique.begin(), unique.end(), m) == unique.end()) unique.push_back(std::move(m));
  return unique;
}

}  // namespace fj::sim::canopen
