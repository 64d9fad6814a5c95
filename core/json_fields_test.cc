#include "core/json_fields.h"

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

}  // namespace
}  // namespace carnet
