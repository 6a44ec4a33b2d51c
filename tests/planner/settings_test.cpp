#include "planner/settings.h"

#include <gtest/gtest.h>

#include "grid/errors.h"

namespace hcpp::planner {
namespace {

class SettingsTree : public ::testing::Test {
 protected:
  void SetUp() override { registerPlannerSettings(registry_, settings_); }
  PlannerSettings settings_;
  grid::SettingsRegistry registry_;
};

TEST_F(SettingsTree, JsonAndOverridesSetFields) {
  registry_.applyJson({{"reward", {{"cover", 12.5}}}, {"env", {{"distance", "geodesic"}}}}, "c.json");
  EXPECT_DOUBLE_EQ(settings_.reward.cover, 12.5);
  EXPECT_EQ(settings_.env.distance, "geodesic");
  registry_.applyOverride("ga.population=80", "--set");
  registry_.applyOverride("env.recharge=agent", "--set");
  EXPECT_EQ(settings_.ga.population, 80);
  EXPECT_EQ(settings_.env.recharge, "agent");
}

// One setting read by its key from the registry (hcpp sensitivity's --param), not by walking the
// JSON tree by hand.
TEST_F(SettingsTree, OneValueByItsKey) {
  registry_.applyOverride("reward.cover=12.5", "--set");
  EXPECT_EQ(registry_.value("reward.cover"), nlohmann::json(12.5));
  EXPECT_EQ(registry_.value("env.distance"), nlohmann::json(settings_.env.distance));
  EXPECT_TRUE(registry_.value("reward").is_null());  // a section is no setting
  EXPECT_TRUE(registry_.value("reward.cuver").is_null());
}

TEST_F(SettingsTree, UnknownKeysAndBadValuesAreNamed) {
  auto message = [&](const nlohmann::json& j) {
    try {
      registry_.applyJson(j, "c.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // A typo gets the one known key within two edits of it; a key near none gets no guess.
  EXPECT_EQ(message({{"reward", {{"cuver", 1}}}}),
            "c.json: unknown setting 'reward.cuver'; did you mean 'reward.cover'?; `hcpp config "
            "dump` lists the known ones");
  EXPECT_EQ(message({{"uav", {{"batery_wh", 100}}}}).find("did you mean 'uav.battery_wh'?") !=
                std::string::npos,
            true);
  EXPECT_EQ(message({{"reward", {{"nothing_like_it", 1}}}}),
            "c.json: unknown setting 'reward.nothing_like_it'; `hcpp config dump` lists the known "
            "ones");
  // A section given a value is named as a section, not as an unknown setting.
  EXPECT_NE(message({{"reward", 5}})
                .find("c.json: 'reward' is a section of settings, so it takes "
                      "an object"),
            std::string::npos)
      << message({{"reward", 5}});
  EXPECT_NE(message({{"ga", {{"population", 2}}}}).find("setting 'ga.population' is 2"),
            std::string::npos);
  EXPECT_NE(message({{"env", {{"distance", "manhattan"}}}}).find("must be one of euclidean|geodesic"),
            std::string::npos);
  EXPECT_NE(message({{"ga", {{"population", 2.5}}}}).find("whole number"), std::string::npos);
  EXPECT_THROW(registry_.applyOverride("reward.cover", "--set"), InputError);
}

TEST_F(SettingsTree, ABadFileChangesNothing) {
  EXPECT_THROW(registry_.applyJson({{"reward", {{"cover", 3}, {"nope", 1}}}}, "c.json"), InputError);
  EXPECT_DOUBLE_EQ(settings_.reward.cover, RewardSettings{}.cover);
}

TEST_F(SettingsTree, DumpReadsBackAndCoversEveryKey) {
  settings_.reward.cover = 7;
  const nlohmann::json dumped = registry_.dump();
  PlannerSettings other;
  grid::SettingsRegistry again;
  registerPlannerSettings(again, other);
  again.applyJson(dumped, "dump.json");
  EXPECT_DOUBLE_EQ(other.reward.cover, 7);
  EXPECT_EQ(again.toJson(), registry_.toJson());
  EXPECT_TRUE(dumped["reward"]["_doc"].contains("cover"));
  EXPECT_GT(registry_.keys().size(), 30u);
}

}  // namespace
}  // namespace hcpp::planner
