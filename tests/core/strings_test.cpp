#include "fog/core/strings.hpp"

#include <gtest/gtest.h>

namespace fog {
namespace {

TEST(Strings, EditDistanceAndSuggestion) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(did_you_mean("widht_m", {"width_m", "height_m"}).value_or(""), "width_m");
  EXPECT_FALSE(did_you_mean("completely_else", {"width_m"}).has_value());
}

TEST(Strings, NumberLists) {
  auto v = parse_number_list("0.1, -2,3e1");
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->size(), 3u);
  EXPECT_DOUBLE_EQ((*v)[2], 30.0);
  EXPECT_FALSE(parse_number_list("1,,2").has_value());
  EXPECT_FALSE(parse_number_list("1,a").has_value());
}

}  // namespace
}  // namespace fog
