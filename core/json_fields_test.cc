#include "core/json_fields.h"

#include <array>
#include <string>

#include "gtest/gtest.h"

namespace carnet {
namespace {

using nlohmann::json;

TEST(JsonFieldsTest, ReadsTypedFieldsWithDefaults) {
  const json j = json::parse(R"({"name": "t", "n": 3, "seed": 18446744073709551615, "on": true, "ids": ["a", "b"],
                                 "list": [1, 2], "obj": {"k": 1}})");
  JsonFields f(j, "x.json: tables[0]");
  EXPECT_TRUE(f.Check({"name", "n", "seed", "on", "ids", "list", "obj"}).ok());
  EXPECT_EQ(*f.String("name"), "t");
  EXPECT_EQ(*f.String("title", "fallback"), "fallback");
  EXPECT_EQ(*f.Int("n", 0), 3);
  EXPECT_EQ(*f.Int("m", 7), 7);
  EXPECT_EQ(*f.Double("n"), 3.0);
  EXPECT_EQ(f.Double("name").status().message(), "x.json: tables[0].name: expected a number, got \"t\"");
  EXPECT_EQ(*f.Uint("seed"), 18446744073709551615ull);
  EXPECT_TRUE(*f.Bool("on", false));
  EXPECT_EQ(*f.Strings("ids"), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(f.Strings("none")->empty());
  auto list = f.Array("list");
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[1].second, "x.json: tables[0].list[1]");
  EXPECT_EQ((*f.Object("obj"))["k"], 1);
  EXPECT_TRUE(f.Object("none")->empty());
}

TEST(JsonFieldsTest, ErrorsNameTheKeyPath) {
  const json j = json::parse(R"({"name": 3, "extra": 1})");
  JsonFields f(j, "x.json: tables[0]");
  EXPECT_EQ(f.Check({"name"}).message(), "x.json: tables[0].extra: unknown key (known: name)");
  EXPECT_EQ(f.String("name").status().message(), "x.json: tables[0].name: expected a string, got 3");
  EXPECT_EQ(f.String("title").status().message(), "x.json: tables[0].title: missing");
  EXPECT_EQ(*f.Int("extra", 0), 1);
  EXPECT_FALSE(f.Bool("name", false).ok());
  EXPECT_FALSE(f.Uint("missing").ok());
  EXPECT_EQ(*f.Double("extra"), 1.0);
  EXPECT_EQ(f.Double("margin").status().message(), "x.json: tables[0].margin: missing");
  EXPECT_FALSE(JsonFields(json::array(), "y").Check({}).ok());
}

TEST(JsonFieldsTest, ReadConvertsToAnyTypeAndKeepsTheDefaultWhenAbsent) {
  const json j = json::parse(R"({"rgb": [0.5, 0.25, 1], "n": 4, "name": 3})");
  JsonFields f(j, "a.json");
  std::array<float, 3> rgb{};
  ASSERT_TRUE(f.Read("rgb", &rgb, /*required=*/true).ok());
  EXPECT_EQ(rgb, (std::array<float, 3>{0.5f, 0.25f, 1.0f}));
  int n = 0, absent = 9;
  ASSERT_TRUE(f.Read("n", &n).ok());
  EXPECT_EQ(n, 4);
  ASSERT_TRUE(f.Read("m", &absent).ok());
  EXPECT_EQ(absent, 9);
  EXPECT_EQ(f.Read("m", &absent, /*required=*/true).message(), "a.json.m: missing");
  std::string name;
  const absl::Status wrong = f.Read("name", &name);
  EXPECT_EQ(wrong.message().substr(0, 32), "a.json.name: 3 has the wrong typ");
}

// nlohmann casts a float to an integer type without a word, and an
// out-of-range one is undefined behaviour (UBSan's float-cast-overflow
// found 1e300 in a fuzzed town spec's std::array<int, 4>).
TEST(JsonFieldsTest, ReadIntoIntegersWantsIntegersInRange) {
  const json j = json::parse(R"({"box": [1, 2, 3, 4], "half": [1, 2.5, 3, 4], "huge": [1e300, 0, 0, 0],
                                 "big": 3000000000, "neg": -1, "nested": [[1, 2], [3, 4.5]]})");
  JsonFields f(j, "t.json");
  std::array<int, 4> box{};
  ASSERT_TRUE(f.Read("box", &box).ok());
  EXPECT_EQ(box, (std::array<int, 4>{1, 2, 3, 4}));
  EXPECT_EQ(f.Read("half", &box).message(), "t.json.half: expected integers in range, got [1,2.5,3,4]");
  EXPECT_FALSE(f.Read("huge", &box).ok());
  EXPECT_EQ(box, (std::array<int, 4>{1, 2, 3, 4}));  // untouched by the refused reads
  int small = 0;
  EXPECT_FALSE(f.Read("big", &small).ok());
  int64_t wide = 0;
  ASSERT_TRUE(f.Read("big", &wide).ok());
  EXPECT_EQ(wide, 3000000000);
  uint32_t unsigned_value = 0;
  EXPECT_FALSE(f.Read("neg", &unsigned_value).ok());
  std::vector<std::vector<int>> nested;
  EXPECT_FALSE(f.Read("nested", &nested).ok());
  std::vector<std::vector<double>> nested_doubles;
  ASSERT_TRUE(f.Read("nested", &nested_doubles).ok());  // doubles take any number
  EXPECT_EQ(nested_doubles[1][1], 4.5);
}

}  // namespace
}  // namespace carnet
