#include "core/data/dataset_io.h"

#include <gtest/gtest.h>

#include "tests/testdata_path.h"

namespace xrl::data {
namespace {

std::string ErrorOf(const std::string& csv, const std::string& env = "CartPole-v1") {
  auto d = ParseCsv(csv, env);
  EXPECT_FALSE(d.ok());
  return std::string(d.status().message());
}

constexpr char kHeader[] = "obs_0,obs_1,obs_2,obs_3,action\n";

TEST(DatasetIoTest, ReadsTheReferenceDataset) {
  auto d = ReadCsv(xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"), "CartPole-v1");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->size(), 10000);
  EXPECT_EQ(d->ClassCounts(), (std::vector<int>{5000, 5000}));
  EXPECT_EQ(d->row(0)[0], static_cast<float>(0.002678942633792758));
  EXPECT_TRUE(d->Validate().ok());
}

TEST(DatasetIoTest, CsvRoundTripKeepsEveryBit) {
  Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  d.obs = {-0.5234567f, 0.0012345678f, 0.6f, -1e-9f};
  d.actions = {2, 0};
  d.episode_ids = {0, 1};
  d.values = {-12.5, 3.0000000000000004};
  d.probs = {0.1, 0.2, 0.7, 1.0, 0.0, 0.0};
  auto back = ParseCsv(FormatCsv(d), "MountainCar-v0");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  EXPECT_EQ(back->values, d.values);
  EXPECT_EQ(back->probs, d.probs);
}

TEST(DatasetIoTest, JsonRoundTripAndVersionCheck) {
  Dataset d = *ParseCsv(std::string(kHeader) + "0.1,0.2,0.3,0.4,1\n-0.1,0,0,0,0\n", "CartPole-v1");
  auto back = DatasetFromJson(nlohmann::json::parse(DatasetToJson(d).dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  nlohmann::json j = DatasetToJson(d);
  j["version"] = 5;
  EXPECT_NE(DatasetFromJson(j).status().message().find("version 5"), std::string::npos);
  j = DatasetToJson(d);
  j["actions"][0] = 9;
  EXPECT_NE(DatasetFromJson(j).status().message().find("out of range"), std::string::npos);
}

TEST(DatasetIoTest, JsonRoundTripKeepsEveryField) {
  Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  d.obs = {-0.5234567f, 0.0012345678f, 0.6f, -1e-9f};
  d.actions = {2, 0};
  d.episode_ids = {0, 1};
  d.values = {-12.5, 3.0000000000000004};
  d.probs = {0.1, 0.2, 0.7, 1.0, 0.0, 0.0};
  const std::string text = DatasetToJson(d).dump();
  auto back = DatasetFromJson(nlohmann::json::parse(text));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->env_id, d.env_id);
  EXPECT_EQ(back->obs_dim, d.obs_dim);
  EXPECT_EQ(back->num_actions, d.num_actions);
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  EXPECT_EQ(back->values, d.values);
  EXPECT_EQ(back->probs, d.probs);
  EXPECT_EQ(DatasetToJson(*back).dump(), text);
}

TEST(DatasetIoTest, JsonErrorsNameTheKey) {
  const Dataset d = *ParseCsv(std::string(kHeader) + "0.1,0.2,0.3,0.4,1\n", "CartPole-v1");
  auto error = [](const nlohmann::json& j) {
    return std::string(DatasetFromJson(j).status().message());
  };
  nlohmann::json j = DatasetToJson(d);
  j.erase("values");  // every saved dataset has the (maybe empty) extras
  EXPECT_EQ(error(j), "values: required key is missing");
  j = DatasetToJson(d);
  j["obs"][2] = 1e300;
  EXPECT_EQ(error(j), "obs[2]: must be a number within float32 range, got 1e+300");
  j = DatasetToJson(d);
  j["actions"][0] = 1.0;
  EXPECT_EQ(error(j), "actions[0]: must be an integer, got 1.0");
  j = DatasetToJson(d);
  j["episode_ids"] = {int64_t{1} << 40};
  EXPECT_EQ(error(j),
            "episode_ids[0]: must be an integer in -2147483648..2147483647, got "
            "1099511627776");
  j = DatasetToJson(d);
  j["format"] = nullptr;
  EXPECT_EQ(error(j), "format: must be a string, got null");
  EXPECT_EQ(error(nlohmann::json::array()), "must be a JSON object, got []");
}

TEST(DatasetIoTest, RejectsBadCsvNamingLineAndColumn) {
  const std::string h = kHeader;
  EXPECT_EQ(ErrorOf(h + "0,0,0,0,1\n0,0,0,1\n"),
            "CSV line 3, column 5: expected 5 columns, found 4");
  EXPECT_EQ(ErrorOf(h + "0,0,abc,0,1\n"), "CSV line 2, column 3: 'abc' is not a number");
  EXPECT_EQ(ErrorOf(h + "0,nan,0,0,1\n"), "CSV line 2, column 2: NaN and infinity are not allowed");
  EXPECT_EQ(ErrorOf(h + "0,0,0,inf,1\n"), "CSV line 2, column 4: NaN and infinity are not allowed");
  // Beyond float32 (issue 15: 1e300 used to be stored as infinity, then as JSON null).
  EXPECT_EQ(ErrorOf(h + "0,1e300,0,0,1\n"),
            "CSV line 2, column 2: '1e300' is outside the float32 range (|x| <= 3.40282e+38)");
  EXPECT_EQ(ErrorOf(h + "0,0,-3.5e38,0,1\n").substr(0, 36), "CSV line 2, column 3: '-3.5e38' is o");
  EXPECT_TRUE(ParseCsv(h + "0,0,0,3.4028234e38,1\n", "CartPole-v1").ok());
  // A huge cell is quoted in part, with its size.
  const std::string error = ErrorOf(h + "0," + std::string(1 << 20, 'x') + ",0,0,1\n");
  EXPECT_LT(error.size(), 200u);
  EXPECT_NE(error.find("... (1048576 bytes) is not a number"), std::string::npos);
  EXPECT_NE(ErrorOf(h + "0,0,0,0,2\n").find("CSV line 2, column 5: action 2 is not one of 0..1"),
            std::string::npos);
  EXPECT_NE(ErrorOf(h + "0,0,0,0,0.5\n").find("column 5"), std::string::npos);
  EXPECT_EQ(ErrorOf(h), "CSV line 2, column 1: no data rows");
  EXPECT_NE(ErrorOf("").find("empty file"), std::string::npos);
  EXPECT_NE(ErrorOf("a,b,c,d,action\n0,0,0,0,0\n").find("'a' is not an observation"),
            std::string::npos);
  EXPECT_NE(ErrorOf("obs_0,obs_1,action\n0,0,1\n").find("column 3"), std::string::npos);
  EXPECT_NE(ErrorOf(h + "0,0,0,0,1\n", "Nope-v0").find("unknown environment"), std::string::npos);
  EXPECT_NE(ErrorOf("obs_0,obs_1,action,colour\n0,0,1,3\n", "MountainCar-v0")
                .find("unknown column 'colour'"),
            std::string::npos);
}

// Issue 26: the environment's feature names (as `envs list` prints them) head a CSV as well as
// obs_0.., in any order, mapped to the observation they name.
TEST(DatasetIoTest, FeatureNameHeadersMapToTheirObservations) {
  auto d = ParseCsv("Pole Angle,cart position, Cart Velocity ,obs_3,action\n0.25,1.5,-2,0.125,1\n",
                    "CartPole-v1");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->obs, (std::vector<float>{1.5f, -2.0f, 0.25f, 0.125f}));
  EXPECT_EQ(d->actions, std::vector<int>{1});
  // The same data headed obs_0.. gives the same dataset.
  auto plain = ParseCsv("obs_0,obs_1,obs_2,obs_3,action\n1.5,-2,0.25,0.125,1\n", "CartPole-v1");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->obs, d->obs);
  // Neither name: refused, naming what is allowed.
  const std::string unknown =
      ErrorOf("Cart Position,Cart Speed,Pole Angle,obs_3,action\n0,0,0,0,1\n");
  EXPECT_NE(unknown.find("column 2: 'Cart Speed' is not an observation"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("obs_0..obs_3 or by name (Cart Position, Cart Velocity, Pole Angle, "
                         "Pole Angular Velocity)"),
            std::string::npos)
      << unknown;
  // One observation named twice (by both of its names).
  EXPECT_NE(ErrorOf("obs_0,Cart Position,Pole Angle,obs_3,action\n0,0,0,0,1\n")
                .find("column 2: 'Cart Position' names observation 0 again (column 1)"),
            std::string::npos);
}

TEST(DatasetIoTest, AcceptsWindowsLineEndingsAndSpaces) {
  auto d = ParseCsv("obs_0,obs_1,action\r\n -0.5 , 0.01,2\r\n", "MountainCar-v0");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->actions, std::vector<int>{2});
  EXPECT_EQ(d->obs[0], -0.5f);
}

// Issue 25 item 9: an episode id beyond int32 is refused naming the field and the allowed range.
TEST(DatasetIoTest, EpisodeIdBeyondInt32IsRefusedNamingTheRange) {
  const std::string h = "obs_0,obs_1,obs_2,obs_3,action,episode\n";
  EXPECT_TRUE(ParseCsv(h + "0,0,0,0,1,2147483647\n", "CartPole-v1").ok());
  EXPECT_EQ(ErrorOf(h + "0,0,0,0,1,0\n0,0,0,0,1,2147483648\n"),
            "CSV line 3, column 6: episode '2147483648' is out of range: allowed whole numbers "
            "0..2147483647");
  EXPECT_EQ(ErrorOf(h + "0,0,0,0,1,-1\n"),
            "CSV line 2, column 6: episode '-1' is out of range: allowed whole numbers "
            "0..2147483647");
  EXPECT_EQ(ErrorOf(h + "0,0,0,0,1,1.5\n"),
            "CSV line 2, column 6: episode '1.5' is out of range: allowed whole numbers "
            "0..2147483647");
  // The continuous parser shares the rule.
  auto pendulum =
      ParseCsv<rl::Box>("obs_0,obs_1,obs_2,action,episode\n1,0,0,0,2147483648\n", "Pendulum-v1");
  EXPECT_EQ(pendulum.status().message(),
            "CSV line 2, column 5: episode '2147483648' is out of range: allowed whole numbers "
            "0..2147483647");
}

// Issue 25 item 9: a UTF-8 byte order mark (as spreadsheet programs write) is not part of obs_0.
TEST(DatasetIoTest, AcceptsAUtf8ByteOrderMark) {
  auto d = ParseCsv("\xEF\xBB\xBFobs_0,obs_1,action\n0.25,0,1\n", "MountainCar-v0");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->obs, (std::vector<float>{0.25f, 0.f}));
  EXPECT_EQ(d->actions, std::vector<int>{1});
  auto c = ParseCsv<rl::Box>("\xEF\xBB\xBFobs_0,obs_1,action\r\n0.25,0,-1\r\n",
                             "MountainCarContinuous-v0");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->actions, std::vector<float>{-1.f});
  // Only at the very start: elsewhere it is a cell that is not a number.
  EXPECT_EQ(ErrorOf("obs_0,obs_1,action\n\xEF\xBB\xBF"
                    "0,0,1\n",
                    "MountainCar-v0"),
            "CSV line 2, column 1: '\\xef\\xbb\\xbf0' is not a number");
}

// Issue 25 item 9: a continuous action outside the environment's action space is refused (not
// clipped), naming line, column and the allowed interval.
TEST(DatasetIoTest, ContinuousActionOutsideTheActionSpaceIsRefused) {
  const std::string h = "obs_0,obs_1,obs_2,action\n";
  auto error = [](const std::string& csv, const std::string& env) {
    return std::string(ParseCsv<rl::Box>(csv, env).status().message());
  };
  EXPECT_EQ(error(h + "1,0,0,0.5\n1,0,0,1e30\n", "Pendulum-v1"),
            "CSV line 3, column 4: action '1e30' is outside Pendulum-v1's action space: allowed "
            "[-2, 2]");
  EXPECT_EQ(error(h + "1,0,0,-2.5\n", "Pendulum-v1"),
            "CSV line 2, column 4: action '-2.5' is outside Pendulum-v1's action space: allowed "
            "[-2, 2]");
  EXPECT_EQ(error(h + "1,0,0,1e300\n", "Pendulum-v1"),
            "CSV line 2, column 4: action '1e300' is outside Pendulum-v1's action space: allowed "
            "[-2, 2]");
  EXPECT_EQ(error("obs_0,obs_1,action\n0,0,1.0001\n", "MountainCarContinuous-v0"),
            "CSV line 2, column 3: action '1.0001' is outside MountainCarContinuous-v0's action "
            "space: allowed [-1, 1]");
  // The bounds themselves belong to the space.
  auto d = ParseCsv<rl::Box>(h + "1,0,0,-2\n1,0,0,2\n", "Pendulum-v1");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->actions, (std::vector<float>{-2.f, 2.f}));
}

TEST(DatasetIoTest, ContinuousCsvRoundTripKeepsEveryBit) {
  ContinuousDataset d;
  d.env_id = "Pendulum-v1";
  d.obs_dim = 3;
  d.action_dim = 1;
  d.obs = {0.1234567f, -0.99999994f, 7.5f, 1e-9f, 0.f, -8.f};
  d.actions = {1.9999999f, -0.3333333f};
  d.episode_ids = {0, 0};
  d.values = {-1234.5, 0.1};
  auto back = ParseCsv<rl::Box>(FormatCsv(d), "Pendulum-v1");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  EXPECT_EQ(back->values, d.values);
  EXPECT_EQ(FormatCsv(*back), FormatCsv(d));
}

TEST(DatasetIoTest, ContinuousJsonRoundTripKeepsEveryField) {
  const ContinuousDataset d = *ParseCsv<rl::Box>(
      "obs_0,obs_1,action,episode,value\n-0.5,0.01,0.75,0,3.5\n-0.4,0.02,-1,1,-2\n",
      "MountainCarContinuous-v0");
  const std::string text = DatasetToJson(d).dump();
  auto back = DatasetFromJson<rl::Box>(nlohmann::json::parse(text));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->action_dim, 1);
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  EXPECT_EQ(back->values, d.values);
  EXPECT_EQ(DatasetToJson(*back).dump(), text);
  // Each kind reads only its own format.
  EXPECT_FALSE(DatasetFromJson(nlohmann::json::parse(text)).ok());
  EXPECT_FALSE(DatasetFromJson<rl::Box>(
                   DatasetToJson(*ParseCsv("obs_0,obs_1,action\n0,0,1\n", "MountainCar-v0")))
                   .ok());
}

}  // namespace
}  // namespace xrl::data
