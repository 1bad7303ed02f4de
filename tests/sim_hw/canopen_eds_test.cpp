// EDS files (fj/sim/eds.hpp): the shipped EDS of the simulated drive loads to the drive's own
// table and fits the boot sequence; a missing object, a wrong access or type, a non-mappable
// object, and text that is not INI are refused with a message naming the object or the line.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/sim/eds.hpp"
#include "fj/sim/sim_cia402_od.hpp"

namespace fj::sim::canopen {
namespace {

const std::string kShippedEds = std::string(FJ_DRIVES_DIR) + "/flexjoint_cia402_sim.eds";

std::string shipped_text() {
  std::ifstream f(kShippedEds);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// `text` with the first `from` after the first `after` replaced by `to`.
std::string edited(std::string text, const std::string& after, const std::string& from, const std::string& to) {
  const auto a = text.find(after);
  EXPECT_NE(a, std::string::npos) << after;
  const auto p = text.find(from, a);
  EXPECT_NE(p, std::string::npos) << from;
  return text.replace(p, from.size(), to);
}

std::vector<std::string> boot_problems(const std::string& text) {
  const EdsLoad l = parse_eds(text, "test.eds");
  EXPECT_TRUE(l.eds) << l.error;
  if (!l.eds) return {"not loaded"};
  const auto t = protocol::canopen::default_boot_table(1, {kSimVendorId, kSimProductCode, kSimRevision},
                                                       {500, 100, 20});
  return check_boot_objects(*l.eds, std::span<const protocol::canopen::SdoWriteEntry>(t.writes.data(), t.n_writes));
}

TEST(CanopenEds, TheShippedEdsIsTheSimulatedDrivesTableEntryByEntry) {
  const EdsLoad l = load_eds_file(kShippedEds);
  ASSERT_TRUE(l.eds) << l.error;
  const Eds& eds = *l.eds;
  EXPECT_TRUE(eds.unsupported.empty());
  EXPECT_EQ(eds.device.vendor_number, kSimVendorId);
  EXPECT_EQ(eds.device.product_number, kSimProductCode);
  EXPECT_EQ(eds.device.revision_number, kSimRevision);
  ASSERT_EQ(eds.entries.size(), kSimCia402Objects.size());
  for (std::size_t i = 0; i < eds.entries.size(); ++i) {
    const ObjectEntry& a = eds.entries[i];
    const ObjectEntry& b = kSimCia402Objects[i];
    SCOPED_TRACE(object_name(b.index, b.subindex));
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.subindex, b.subindex);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.access, b.access);
    EXPECT_EQ(a.pdo_mappable, b.pdo_mappable);
    EXPECT_EQ(a.default_value, b.default_value);
    EXPECT_EQ(a.default_plus_node_id, b.default_plus_node_id);
    EXPECT_EQ(a.has_low, b.has_low);
    EXPECT_EQ(a.has_high, b.has_high);
    EXPECT_EQ(a.low, b.low);
    EXPECT_EQ(a.high, b.high);
    EXPECT_STREQ(a.name, b.name);
    EXPECT_EQ(a.text == nullptr ? std::string() : std::string(a.text), b.text == nullptr ? std::string() : std::string(b.text));
  }
}

TEST(CanopenEds, TheShippedEdsFitsTheBootSequence) {
  EXPECT_TRUE(boot_problems(shipped_text()).empty());
}

TEST(CanopenEds, AnIncompleteOrMisdescribedEdsIsRefusedNamingTheObject) {
  const std::string text = shipped_text();
  // 0x6060 renumbered to 0x2060: the boot sequence's object is missing.
  std::string no_mode = edited(text, "[OptionalObjects]", "=0x6060", "=0x2060");
  no_mode = edited(no_mode, "[6060]", "[6060]", "[2060]");
  auto p = boot_problems(no_mode);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "EDS object 0x6060: missing (the boot sequence writes it)");

  p = boot_problems(edited(text, "[6060]", "AccessType=rw", "AccessType=ro"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "EDS object 0x6060: AccessType=ro, but the boot sequence writes it");

  p = boot_problems(edited(text, "[1017]", "DataType=0x0006", "DataType=0x0005"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "EDS object 0x1017: DataType UNSIGNED8, but the boot sequence writes 2 bytes");

  p = boot_problems(edited(text, "[6071]", "PDOMapping=1", "PDOMapping=0"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "EDS object 0x6071: PDOMapping=0, but an RPDO maps it");

  p = boot_problems(edited(text, "[1400sub5]", "DataType=0x0006", "DataType=0x0008"));  // REAL32
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "EDS object 0x1400sub5: DataType 0x0008 is not one the boot sequence writes it can use");
}

TEST(CanopenEds, MalformedTextIsRefusedWithTheObjectOrTheLine) {
  const std::string text = shipped_text();
  auto error_of = [](const std::string& t) {
    const EdsLoad l = parse_eds(t, "test.eds");
    EXPECT_FALSE(l.eds);
    return l.error;
  };
  const std::string unclosed = edited(text, "[FileInfo]", "[FileInfo]", "[FileInfo");
  EXPECT_EQ(error_of(unclosed), "test.eds: line 6 is not INI (a [section] or key=value line)");
  EXPECT_EQ(error_of(edited(text, "[6076]", "DataType=0x0007\n", "")), "test.eds: EDS object 0x6076: DataType missing");
  EXPECT_EQ(error_of(edited(text, "[6076]", "DefaultValue=1000", "DefaultValue=1000x")),
            "test.eds: EDS object 0x6076: DefaultValue=1000x is not a number");
  EXPECT_EQ(error_of(edited(text, "[1018sub1]", "AccessType=ro", "AccessType=read")),
            "test.eds: EDS object 0x1018sub1: AccessType=read (expected ro, wo, rw, rwr, rww or const)");
  EXPECT_EQ(error_of(edited(text, "[1018]", "SubNumber=5", "SubNumber=6")),
            "test.eds: EDS object 0x1018: SubNumber=6 but 5 [1018subN] sections");
  EXPECT_EQ(error_of(edited(text, "[6060]", "[6060]", "[6O60]")),
            "test.eds: EDS object 0x6060: listed in [OptionalObjects] but has no section [6060]");
  EXPECT_EQ(error_of(edited(text, "[6060]", "DefaultValue=0", "DefaultValue=11")),
            "test.eds: EDS object 0x6060: DefaultValue outside LowLimit..HighLimit");
  EXPECT_EQ(load_eds_file("/nonexistent/drive.eds").error, "/nonexistent/drive.eds: cannot open");
}

}  // namespace
}  // namespace fj::sim::canopen
