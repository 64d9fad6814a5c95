#include "train/spec.h"

#include <dirent.h>

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "train/builtin_stages.h"

namespace carnet::train {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<RunSpec> Parse(const std::string& text) {
  return ParseRunSpecText(text, BuiltinStages().DefaultsLookup(), "x.json");
}

std::string ErrorOf(const std::string& text) {
  const auto spec = Parse(text);
  EXPECT_FALSE(spec.ok()) << text;
  return spec.ok() ? "" : std::string(spec.status().message());
}

TEST(SpecTest, LoadsEveryShippedSpec) {
  DIR* d = ::opendir("train/specs");
  ASSERT_NE(d, nullptr);
  std::vector<std::string> files;
  while (const dirent* e = ::readdir(d)) {
    if (absl::EndsWith(e->d_name, ".json")) files.push_back(std::string("train/specs/") + e->d_name);
  }
  ::closedir(d);
  ASSERT_FALSE(files.empty());
  for (const std::string& f : files) {
    const auto spec = LoadRunSpec(f, BuiltinStages().DefaultsLookup());
    ASSERT_TRUE(spec.ok()) << spec.status();
    EXPECT_EQ(spec->Hash().size(), 16u) << f;
    EXPECT_FALSE(spec->stages.empty()) << f;
  }
}

TEST(SpecTest, FillsDefaultsFromTheKindAndTheEngine) {
  const auto spec = Parse(R"({"stages": [{"kind": "toy_regression"}]})");
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_EQ(spec->stages.size(), 1u);
  const StageSpec& s = spec->stages[0];
  EXPECT_EQ(s.name, "toy_regression");  // the kind names an unnamed stage
  EXPECT_EQ(s.batch_size, 16);          // the toy kind's default
  EXPECT_DOUBLE_EQ(s.optimizer.lr, 1e-2);
  EXPECT_TRUE(s.optimizer.recreate_on_plateau);  // the engine's default
  EXPECT_EQ(s.options.at("hidden"), 16);
  EXPECT_EQ(spec->threads, 1);
  EXPECT_EQ(spec->device, "cpu");
  EXPECT_EQ(spec->resolved.at("model").at("rnn"), "gru");
  EXPECT_EQ(spec->resolved.at("data").at("cameras"), Json::array({"front"}));
  EXPECT_EQ(spec->RunName(), "run-" + spec->Hash());
}

TEST(SpecTest, HashDependsOnResolvedValuesOnly) {
  const auto a = Parse(R"({"seed": 3, "stages": [{"kind": "toy_regression"}]})");
  const auto same = Parse(R"({"stages": [{"batch_size": 16, "kind": "toy_regression"}], "seed": 3})");
  const auto other = Parse(R"({"seed": 4, "stages": [{"kind": "toy_regression"}]})");
  ASSERT_TRUE(a.ok() && same.ok() && other.ok());
  EXPECT_EQ(a->Hash(), same->Hash());
  EXPECT_NE(a->Hash(), other->Hash());
}

TEST(SpecTest, UnknownKeysAreErrorsNamingFileAndKeyPath) {
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "optimizer": {"lrr": 1}}]})"),
              HasSubstr("x.json: stages[0].optimizer.lrr: unknown key"));
  EXPECT_THAT(ErrorOf(R"({"sed": 1, "stages": [{"kind": "toy_regression"}]})"), HasSubstr("x.json: sed: unknown key"));
  EXPECT_THAT(ErrorOf(R"({"model": {"latnet": 64}, "stages": [{"kind": "toy_regression"}]})"),
              HasSubstr("x.json: model.latnet: unknown key"));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "options": {"hiden": 3}}]})"),
              HasSubstr("x.json: stages[0].options.hiden: unknown key"));
}

TEST(SpecTest, WrongTypesAreErrorsNamingTheKey) {
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "batch_size": "32"}]})"),
              HasSubstr("x.json: stages[0].batch_size: expected an integer, got string \"32\""));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "batch_size": 3.5}]})"),
              HasSubstr("stages[0].batch_size: expected an integer"));
  EXPECT_THAT(ErrorOf(R"({"threads": true, "stages": [{"kind": "toy_regression"}]})"),
              HasSubstr("x.json: threads: expected an integer, got boolean"));
  EXPECT_THAT(ErrorOf(R"({"data": {"cameras": ["front", 2]}, "stages": [{"kind": "toy_regression"}]})"),
              HasSubstr("x.json: data.cameras[1]: expected a string, got number"));
  EXPECT_THAT(ErrorOf(R"({"data": {"cameras": "front"}, "stages": [{"kind": "toy_regression"}]})"),
              HasSubstr("x.json: data.cameras: expected a list"));
  EXPECT_THAT(ErrorOf(R"({"model": 5, "stages": [{"kind": "toy_regression"}]})"),
              HasSubstr("x.json: model: expected an object"));
}

TEST(SpecTest, BadValuesAndStructureAreErrors) {
  EXPECT_THAT(ErrorOf(R"({"stages": []})"), HasSubstr("stages: expected a non-empty list"));
  EXPECT_THAT(ErrorOf(R"({"seed": 1})"), HasSubstr("missing key \"stages\""));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "warp_drive"}]})"),
              HasSubstr("stages[0].kind: unknown stage kind \"warp_drive\""));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"name": "a"}]})"), HasSubstr("stages[0]: missing key \"kind\""));
  EXPECT_THAT(ErrorOf(R"({"device": "tpu", "stages": [{"kind": "toy_regression"}]})"), HasSubstr("device"));
  EXPECT_THAT(ErrorOf(R"({"seed": -1, "stages": [{"kind": "toy_regression"}]})"), HasSubstr("seed"));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "epochs": 0}]})"), HasSubstr("stages[0].epochs"));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression"}, {"kind": "toy_regression"}]})"),
              HasSubstr("stages[1].name: duplicate stage name"));
  EXPECT_THAT(ErrorOf(R"({"stages": [{"kind": "toy_regression", "init_from": "later"},
                                     {"name": "later", "kind": "toy_regression"}]})"),
              HasSubstr("stages[0].init_from: \"later\" is not an earlier stage"));
  EXPECT_THAT(ErrorOf(R"({"stages": [)"), HasSubstr("x.json: not valid JSON"));
}

TEST(SpecTest, MissingFileIsAnErrorNamingIt) {
  const auto spec = LoadRunSpec("/nonexistent/spec.json", BuiltinStages().DefaultsLookup());
  ASSERT_FALSE(spec.ok());
  EXPECT_THAT(std::string(spec.status().message()), HasSubstr("/nonexistent/spec.json"));
}

}  // namespace
}  // namespace carnet::train
