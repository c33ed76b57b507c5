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
  EXPECT_NE(ErrorOf("a,b,c,d,action\n0,0,0,0,0\n").find("expected 'obs_0'"), std::string::npos);
  EXPECT_NE(ErrorOf("obs_0,obs_1,action\n0,0,1\n").find("column 3"), std::string::npos);
  EXPECT_NE(ErrorOf(h + "0,0,0,0,1\n", "Nope-v0").find("unknown environment"), std::string::npos);
  EXPECT_NE(ErrorOf("obs_0,obs_1,action,colour\n0,0,1,3\n", "MountainCar-v0")
                .find("unknown column 'colour'"),
            std::string::npos);
}

TEST(DatasetIoTest, AcceptsWindowsLineEndingsAndSpaces) {
  auto d = ParseCsv("obs_0,obs_1,action\r\n -0.5 , 0.01,2\r\n", "MountainCar-v0");
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->actions, std::vector<int>{2});
  EXPECT_EQ(d->obs[0], -0.5f);
}

}  // namespace
}  // namespace xrl::data
