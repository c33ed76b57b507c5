#include "client/region_query.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace xrl::client {
namespace {

const std::vector<std::string> kCartPole = {"Cart Position", "Cart Velocity", "Pole Angle",
                                            "Pole Angular Velocity"};

TEST(RegionQueryTest, IndexNamesBecomeFeatureNames) {
  EXPECT_EQ(*WhereByFeatureName("x3>0,obs_0<=1.5", kCartPole),
            "Pole Angular Velocity>0,Cart Position<=1.5");
  EXPECT_EQ(*WhereByFeatureName("Pole Angle>0.1, x1 = 0", kCartPole),
            "Pole Angle>0.1,Cart Velocity= 0");
  EXPECT_EQ(*WhereByFeatureName("", kCartPole), "");
  // Names that merely start like one are left to the server.
  EXPECT_EQ(*WhereByFeatureName("xylophone>1", kCartPole), "xylophone>1");
  const absl::StatusOr<std::string> past = WhereByFeatureName("x4>0", kCartPole);
  EXPECT_EQ(past.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(past.status().message().find("Pole Angular Velocity"), std::string::npos);
}

TEST(RegionQueryTest, ActionsByNameOrIndex) {
  const std::vector<std::string> actions = {"Push Left", "Push Right"};
  EXPECT_EQ(*ActionIndex("1", actions), 1);
  EXPECT_EQ(*ActionIndex("push right", actions), 1);
  EXPECT_EQ(*ActionIndex("Push Left", actions), 0);
  for (const std::string bad : {"2", "-1", "jump", ""}) {
    const absl::StatusOr<int> r = ActionIndex(bad, actions);
    ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(r.status().message().find("0 Push Left, 1 Push Right"), std::string::npos);
  }
}

}  // namespace
}  // namespace xrl::client
