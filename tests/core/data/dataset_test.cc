#include "core/data/dataset.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace xrl::data {
namespace {

Dataset Cars() {
  Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  d.obs = {-0.5f, 0.f, -0.4f, 0.01f, -0.3f, 0.02f};
  d.actions = {2, 0, 2};
  d.episode_ids = {0, 0, 1};
  d.probs = {0.1, 0.2, 0.7, 0.8, 0.1, 0.1, 0.0, 0.0, 1.0};
  d.values = {-1.0, -2.0, -3.0};
  return d;
}

ContinuousDataset Pendulums() {
  ContinuousDataset d;
  d.env_id = "Pendulum-v1";
  d.obs_dim = 3;
  d.action_dim = 1;
  d.obs = {1.f, 0.f, 0.f, 0.f, 1.f, 0.5f, -1.f, 0.f, -2.f};
  d.actions = {0.5f, -2.f, 2.f};
  d.episode_ids = {0, 1, 1};
  return d;
}

std::string ErrorOf(const auto& d) { return std::string(d.Validate().message()); }

TEST(DatasetTest, ValidDatasetsOfBothKinds) {
  EXPECT_TRUE(Cars().Validate().ok());
  EXPECT_EQ(Cars().size(), 3);
  EXPECT_EQ(Cars().ClassCounts(), (std::vector<int>{1, 0, 2}));
  EXPECT_TRUE(Pendulums().Validate().ok());
  EXPECT_EQ(Pendulums().size(), 3);
  EXPECT_EQ(Pendulums().action(1)[0], -2.f);
  EXPECT_EQ(Pendulums().row(2)[2], -2.f);
}

TEST(DatasetTest, ValidateNamesWhatIsWrong) {
  Dataset d = Cars();
  d.env_id = "Pendulum-v1";
  EXPECT_EQ(ErrorOf(d), "Pendulum-v1 has continuous actions: its datasets are ContinuousDatasets");
  d = Cars();
  d.num_actions = 2;
  EXPECT_EQ(ErrorOf(d), "dataset dimensions (2 obs, 2 actions) do not match MountainCar-v0");
  d = Cars();
  d.actions[1] = 3;
  EXPECT_EQ(ErrorOf(d), "dataset row 1: action 3 out of range 0..2");
  d = Cars();
  d.obs[3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(ErrorOf(d), "dataset row 1: obs_1 is not finite");
  d = Cars();
  d.probs.pop_back();
  EXPECT_EQ(ErrorOf(d), "dataset: probs length differs from rows x actions");
  d = Cars();
  d.values.pop_back();
  EXPECT_EQ(ErrorOf(d), "dataset: values length differs from rows");

  ContinuousDataset c = Pendulums();
  c.env_id = "CartPole-v1";
  EXPECT_EQ(ErrorOf(c), "CartPole-v1 has discrete actions: its datasets hold action ids");
  c = Pendulums();
  c.obs_dim = 2;
  EXPECT_EQ(ErrorOf(c), "dataset dimensions (2 obs, 1 action values) do not match Pendulum-v1");
  c = Pendulums();
  c.actions[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(ErrorOf(c), "dataset row 2: the action is not finite");
  c = Pendulums();
  c.obs.pop_back();
  EXPECT_EQ(ErrorOf(c), "dataset: observation count does not match action count");
  c = Pendulums();
  c.episode_ids = {0};
  EXPECT_EQ(ErrorOf(c), "dataset: episode_ids length differs from rows");
}

TEST(DatasetTest, WeightsAreEmptyOrOneFiniteNonNegativePerRow) {
  EXPECT_TRUE(ValidateWeights(Cars(), {}).ok());
  EXPECT_TRUE(ValidateWeights(Pendulums(), std::vector<double>{0.0, 1.0, 2.5}).ok());
  EXPECT_EQ(ValidateWeights(Pendulums(), std::vector<double>{1.0}).message(),
            "weights has 1 entries; the dataset has 3 rows");
  EXPECT_EQ(ValidateWeights(Cars(), std::vector<double>{1.0, -1.0, 1.0}).message(),
            "the weight of row 1 is -1: weights must be finite and >= 0");
}

TEST(DatasetTest, SliceKeepsTheRowsAndTheirExtras) {
  const Dataset d = Slice(Cars(), 1, 3);
  EXPECT_TRUE(d.Validate().ok());
  EXPECT_EQ(d.obs, (std::vector<float>{-0.4f, 0.01f, -0.3f, 0.02f}));
  EXPECT_EQ(d.actions, (std::vector<int>{0, 2}));
  EXPECT_EQ(d.episode_ids, (std::vector<int>{0, 1}));
  EXPECT_EQ(d.probs, (std::vector<double>{0.8, 0.1, 0.1, 0.0, 0.0, 1.0}));
  EXPECT_EQ(d.values, (std::vector<double>{-2.0, -3.0}));
  const ContinuousDataset c = Slice(Pendulums(), 0, 1);
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.obs, (std::vector<float>{1.f, 0.f, 0.f}));
  EXPECT_EQ(c.actions, std::vector<float>{0.5f});
  EXPECT_EQ(c.episode_ids, std::vector<int>{0});
  EXPECT_TRUE(c.values.empty());
  EXPECT_EQ(Slice(Pendulums(), 2, 2).size(), 0);
}

}  // namespace
}  // namespace xrl::data
