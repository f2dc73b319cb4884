// The emulated drive's object dictionary as a lookup structure: every entry found under its own
// index and sub-index whatever the order it was added in, misses reported with the CiA 301 abort
// codes, a second definition of an entry ignored (the first stays, as before the table was hashed).
#include "teleop/hal/sim/object_dictionary.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "teleop/hal/canopen/sdo.hpp"

namespace sim = teleop::hal::sim;
namespace abort_code = teleop::hal::canopen::sdo_abort;

TEST(ObjectDictionary, FindsEveryEntryAddedInAnyOrderAndNothingElse) {
  std::mt19937 rng(3);
  std::set<std::pair<std::uint16_t, std::uint8_t>> keys;
  while (keys.size() < 700) {  // several table growths; indices clustered like a real dictionary
    const auto index = static_cast<std::uint16_t>(0x1000 + (rng() % 3) * 0x5000 + rng() % 64);
    keys.emplace(index, static_cast<std::uint8_t>(rng() % 12));
  }
  std::vector<std::pair<std::uint16_t, std::uint8_t>> order(keys.begin(), keys.end());
  std::shuffle(order.begin(), order.end(), rng);
  sim::ObjectDictionary od;
  for (const auto& [index, sub] : order) {
    od.add(index, sub, 4, sim::Access::kReadWrite, (std::uint32_t{index} << 8U) | sub);
  }
  for (std::uint32_t index = 0x0FF0; index < 0xB100; ++index) {
    for (std::uint32_t sub = 0; sub < 14; ++sub) {
      const auto i = static_cast<std::uint16_t>(index);
      const auto s = static_cast<std::uint8_t>(sub);
      const bool present = keys.count({i, s}) != 0;
      const sim::OdEntry* e = od.find(i, s);
      ASSERT_EQ(e != nullptr, present) << std::hex << index << "sub" << sub;
      if (present) {
        EXPECT_EQ(e->index, i);
        EXPECT_EQ(e->sub, s);
        EXPECT_EQ(od.get(i, s), (index << 8U) | sub);
      }
    }
  }
}

TEST(ObjectDictionary, MissesCarryTheAbortCodeOfWhatIsMissing) {
  sim::ObjectDictionary od;
  od.add(0x6040, 0, 2, sim::Access::kReadWrite, 0);
  od.add(0x1600, 0, 1, sim::Access::kReadWrite, 1);
  od.add(0x1600, 1, 4, sim::Access::kReadWrite, 0x607A0020U);
  std::uint32_t value = 0;
  std::uint8_t size = 0;
  EXPECT_EQ(od.sdo_read(0x1600, 2, value, size), abort_code::kNoSubIndex);
  EXPECT_EQ(od.sdo_read(0x1601, 0, value, size), abort_code::kNoObject);
  EXPECT_EQ(od.sdo_read(0x6041, 0, value, size), abort_code::kNoObject);
  EXPECT_EQ(od.sdo_read(0x1600, 1, value, size), 0U);
  EXPECT_EQ(value, 0x607A0020U);
  EXPECT_TRUE(od.has_index(0x1600));
  EXPECT_FALSE(od.has_index(0x1601));
  EXPECT_EQ(od.get(0x2000, 0), 0U);
}

TEST(ObjectDictionary, ASecondDefinitionOfAnEntryIsIgnored) {
  sim::ObjectDictionary od;
  od.add(0x6065, 0, 4, sim::Access::kReadWrite, 1000);
  od.add(0x6065, 0, 2, sim::Access::kReadOnly, 7);
  ASSERT_NE(od.find(0x6065, 0), nullptr);
  EXPECT_EQ(od.find(0x6065, 0)->size, 4);
  EXPECT_EQ(od.get(0x6065, 0), 1000U);
  EXPECT_EQ(od.sdo_write(0x6065, 0, 5, 4), 0U);
  od.reset(false);
  EXPECT_EQ(od.get(0x6065, 0), 1000U);
}
