#include "reports/published.h"

#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

TEST(PublishedTest, LoadsTheSharedSpecFromRunfiles) {
  auto published = LoadPublished(kDefaultPublishedPath);
  ASSERT_TRUE(published.ok()) << published.status();
  auto carla = published->Table("imitation_carla");
  ASSERT_TRUE(carla.ok()) << carla.status();
  const PublishedRow* wm = (*carla)->Find("World Models");
  ASSERT_NE(wm, nullptr);
  EXPECT_DOUBLE_EQ(wm->mean, 71.37);
  EXPECT_DOUBLE_EQ(wm->std, 0.52);
  const PublishedRow* c256 = (*carla)->Find("CARNet (latent size = 256)");
  ASSERT_NE(c256, nullptr);
  EXPECT_DOUBLE_EQ(c256->mean, 77.30);
  auto udacity = published->Table("imitation_udacity");
  ASSERT_TRUE(udacity.ok());
  EXPECT_DOUBLE_EQ((*udacity)->Find("CARNet (latent size = 128), simulation to real")->mean, 57.02);
  EXPECT_EQ((*carla)->paper_table, "VI");
  EXPECT_EQ((*udacity)->paper_table, "VII");
  EXPECT_EQ((*published->Table("rl_reward"))->paper_table, "VIII");  // Table V holds the DQN hyperparameters
  EXPECT_EQ(published->claims.size(), 9u);
  EXPECT_TRUE(published->HasClaim("convolutional self-attention gives no noticeable gain"));
  EXPECT_EQ(published->parameter_counts.at("carnet_gru_128"), 395847);
  EXPECT_EQ(published->parameter_counts.at("autoencoder_latent_256"), 1183227);
}

TEST(PublishedTest, ErrorsNameTheFileAndField) {
  auto missing = LoadPublished("/nonexistent/published.json");
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/published.json"), std::string::npos);

  auto bad_row = ParsePublished(R"({"tables": {"t": {"rows": [{"model": "A", "mean": "x", "std": 1}]}}})", "p.json");
  ASSERT_FALSE(bad_row.ok());
  EXPECT_NE(bad_row.status().message().find("p.json.tables.t.rows[0].mean"), std::string::npos)
      << bad_row.status();

  auto not_json = ParsePublished("{", "q.json");
  ASSERT_FALSE(not_json.ok());
  EXPECT_NE(not_json.status().message().find("q.json"), std::string::npos);

  auto ok = ParsePublished(R"({"tables": {"t": {"rows": []}}})", "r.json");
  ASSERT_TRUE(ok.ok());
  auto absent = ok->Table("u");
  ASSERT_FALSE(absent.ok());
  EXPECT_NE(absent.status().message().find("there are: t"), std::string::npos);
}

TEST(PublishedTest, UnknownKeysAreRefusedWithTheirPath) {
  // One misspelt key at each level: the top, a table, a row.
  const std::pair<const char*, const char*> cases[] = {
      {R"({"tables": {}, "claim": []})", "p.json.claim: unknown key"},
      {R"({"tables": {"t": {"rows": [], "captoin": "x"}}})", "p.json.tables.t.captoin: unknown key"},
      {R"({"tables": {"t": {"rows": [{"model": "A", "mean": 1, "std": 0, "n": 5}]}}})",
       "p.json.tables.t.rows[0].n: unknown key"},
  };
  for (const auto& [text, expected] : cases) {
    auto parsed = ParsePublished(text, "p.json");
    ASSERT_FALSE(parsed.ok()) << text;
    EXPECT_NE(parsed.status().message().find(expected), std::string::npos) << parsed.status();
  }
  auto no_tables = ParsePublished(R"({"claims": []})", "p.json");
  ASSERT_FALSE(no_tables.ok());
  EXPECT_NE(no_tables.status().message().find("p.json.tables: missing"), std::string::npos) << no_tables.status();
}

}  // namespace
}  // namespace carnet::reports
