#include <gtest/gtest.h>

#include <set>

#include "sim_world/catalog.hpp"

TEST(Catalog, HasFiveUniquelyNamedWorldsWithTheDefaultAmongThem) {
  const auto& worlds = sim_world::catalog();
  ASSERT_GE(worlds.size(), 5u);
  std::set<std::string> names;
  for (const auto& w : worlds) {
    EXPECT_FALSE(w.description.empty()) << w.name;
    EXPECT_EQ(w.name.find(' '), std::string::npos) << w.name;
    names.insert(w.name);
  }
  EXPECT_EQ(names.size(), worlds.size());
  EXPECT_EQ(names.count(sim_world::defaultWorldName()), 1u);
}
