// The boot table type and the default table (flexjoint's fixed mapping written by SDO).
#include "fj/protocol/canopen_boot_table.hpp"

#include <gtest/gtest.h>

#include "fj/protocol/cia402.hpp"

namespace fj::protocol::canopen {
namespace {

constexpr DriveIdentity kBootTableTestIdentity{0x0000'00FB, 0x0040'2000, 0x0001'0000};

// The index of the first entry at (index, sub) from `from`, or n_writes.
std::size_t find_entry(const DefaultBootTable& t, std::uint16_t index, std::uint8_t sub,
                       std::size_t from = 0) {
  for (std::size_t i = from; i < t.n_writes; ++i)
    if (t.writes[i].index == index && t.writes[i].subindex == sub) return i;
  return t.n_writes;
}

TEST(CanopenBootTable, DefaultTableIsValidAndConstexpr) {
  constexpr DefaultBootTable t = default_boot_table(3, kBootTableTestIdentity, {500, 100, 10});
  static_assert(t.validate().ok());
  static_assert(t.n_writes == kDefaultBootWrites);
  EXPECT_EQ(t.node_id, 3);
  EXPECT_EQ(t.identity, kBootTableTestIdentity);
  // Without an RPDO timeout the entry is left out.
  constexpr DefaultBootTable u = default_boot_table(3, kBootTableTestIdentity, {500, 100, 0});
  static_assert(u.validate().ok());
  EXPECT_EQ(u.n_writes, kDefaultBootWrites - 1);
  EXPECT_EQ(find_entry(u, kIndexRpdoCommBase, kPdoSubEventTimer), u.n_writes);
}

TEST(CanopenBootTable, DefaultTableWritesTheFixedMapping) {
  const std::uint8_t n = 5;
  const DefaultBootTable t = default_boot_table(n, kBootTableTestIdentity, {500, 100, 10});
  const auto value_of = [&](int index, std::uint8_t sub) {
    const std::size_t i = find_entry(t, static_cast<std::uint16_t>(index), sub);
    EXPECT_LT(i, t.n_writes) << std::hex << index << ":" << int(sub);
    return i < t.n_writes ? t.writes[i].value : 0xFFFF'FFFFu;
  };
  EXPECT_EQ(value_of(0x6060, 0), 10u);
  EXPECT_EQ(value_of(0x6076, 0), 500u);
  EXPECT_EQ(value_of(0x1017, 0), 100u);
  EXPECT_EQ(value_of(0x1400, 5), 10u);
  EXPECT_EQ(value_of(0x1600, 1), 0x6040'0010u);
  EXPECT_EQ(value_of(0x1600, 2), 0x6071'0010u);
  EXPECT_EQ(value_of(0x1A00, 1), 0x6041'0010u);
  EXPECT_EQ(value_of(0x1A00, 2), 0x6077'0010u);
  EXPECT_EQ(value_of(0x1A01, 1), 0x6064'0020u);
  EXPECT_EQ(value_of(0x1A01, 2), 0x606C'0020u);
  for (int comm : {0x1400, 0x1800, 0x1801}) EXPECT_EQ(value_of(comm, 2), 1u);
  for (int comm : {0x1401, 0x1402, 0x1403, 0x1802, 0x1803})
    EXPECT_NE(value_of(comm, 1) & kPdoCobIdInvalid, 0u) << std::hex << comm;
  // The final COB-IDs are the codec's.
  const auto last_cob = [&](std::uint16_t comm) {
    std::size_t last = t.n_writes;
    for (std::size_t i = find_entry(t, comm, 1); i < t.n_writes; i = find_entry(t, comm, 1, i + 1))
      last = i;
    return t.writes[last].value;
  };
  EXPECT_EQ(last_cob(0x1400), cia402::cob_id_rpdo1(n));
  EXPECT_EQ(last_cob(0x1800), cia402::cob_id_tpdo1(n));
  EXPECT_EQ(last_cob(0x1801), cia402::cob_id_tpdo2(n));
}

// CiA 301: a PDO is made invalid before its parameters and mapping change, its mapping count
// is 0 while entries are written, and it is made valid last.
TEST(CanopenBootTable, DefaultTableRemapsInTheOrderCia301Requires) {
  const DefaultBootTable t = default_boot_table(1, kBootTableTestIdentity, {1000, 100, 10});
  for (const auto& [comm, map] : {std::pair<std::uint16_t, std::uint16_t>{0x1400, 0x1600},
                                 {0x1800, 0x1A00}, {0x1801, 0x1A01}}) {
    const std::size_t invalid = find_entry(t, comm, 1);
    ASSERT_LT(invalid, t.n_writes);
    EXPECT_NE(t.writes[invalid].value & kPdoCobIdInvalid, 0u);
    const std::size_t valid = find_entry(t, comm, 1, invalid + 1);
    ASSERT_LT(valid, t.n_writes);
    EXPECT_EQ(t.writes[valid].value & kPdoCobIdInvalid, 0u);
    const std::size_t clear = find_entry(t, map, 0);
    ASSERT_LT(clear, t.n_writes);
    EXPECT_EQ(t.writes[clear].value, 0u);
    const std::size_t count = find_entry(t, map, 0, clear + 1);
    ASSERT_LT(count, t.n_writes);
    EXPECT_EQ(t.writes[count].value, 2u);
    EXPECT_LT(invalid, clear);
    EXPECT_LT(count, valid);
    for (std::uint8_t sub = 1; sub <= 2; ++sub) {
      const std::size_t e = find_entry(t, map, sub);
      EXPECT_GT(e, clear);
      EXPECT_LT(e, count);
    }
    for (std::uint8_t sub : {std::uint8_t{2}, std::uint8_t{5}}) {
      const std::size_t e = find_entry(t, comm, sub);
      if (e == t.n_writes) continue;  // TPDOs have no event timer here
      EXPECT_GT(e, invalid);
      EXPECT_LT(e, valid);
    }
  }
}

TEST(CanopenBootTable, ValidateNamesTheBadField) {
  DefaultBootTable t = default_boot_table(1, kBootTableTestIdentity);
  EXPECT_TRUE(t.validate().ok());
  DefaultBootTable bad = t;
  bad.node_id = 0;
  EXPECT_STREQ(bad.validate().field, "boot_table.node_id (1..127)");
  bad = t;
  bad.writes[0].size_bytes = 3;
  EXPECT_STREQ(bad.validate().field, "boot_table.writes.size_bytes (1, 2 or 4)");
  bad = t;
  bad.writes[0].value = 0x100;  // 0x6060 is one byte
  EXPECT_STREQ(bad.validate().field, "boot_table.writes.value (wider than size_bytes)");
  bad = t;
  bad.writes[0].index = 0x1018;
  EXPECT_STREQ(bad.validate().field, "boot_table.writes.index (0 or 0x1018)");
  bad = t;
  bad.n_writes = bad.kMaxWrites + 1;
  EXPECT_FALSE(bad.validate().ok());
  BootTable<1> one{1, kBootTableTestIdentity, {}, 0};
  EXPECT_TRUE(one.push({0x6060, 0, 1, 10}));
  EXPECT_FALSE(one.push({0x6060, 0, 1, 10}));
  EXPECT_EQ(one.n_writes, 1u);
}

}  // namespace
}  // namespace fj::protocol::canopen
