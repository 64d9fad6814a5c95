#include "reports/experiment_record.h"

#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

json Minimal() {
  return json::parse(R"({"experiment": "e", "title": "T", "profile": "smoke",
    "variants": [{"id": "a", "model": "A"}, {"id": "b", "model": "B", "paper_model": "World Models"}],
    "runs": [{"variant": "a", "seed": 5, "dir": "runs/a/s0"}],
    "tables": [{"name": "t", "title": "T", "metric": "metrics.val_accuracy", "metric_label": "Acc",
                "claims": [{"claim": "c", "test": "no_gain", "a": "a", "b": "b", "margin": 2,
                            "margin_why": "a third of the gain the paper calls one"}]}],
    "figures": [{"kind": "curves", "name": "f", "title": "F", "stage": "s", "column": "val_loss"},
                {"kind": "strips", "name": "g", "title": "G", "samples": "samples/x", "max_images": 4}]})");
}

TEST(ExperimentRecordTest, ParsesAndRoundTrips) {
  auto r = ParseExperimentRecord(Minimal(), "experiment.json");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->variants[1].paper_model, "World Models");
  EXPECT_EQ(r->runs[0].seed, 5u);
  ASSERT_EQ(r->tables.size(), 1u);
  EXPECT_EQ(r->tables[0].layout.decimals, 2);
  EXPECT_EQ(r->tables[0].layout.claims[0].kind, ClaimTest::Kind::kNoGain);
  EXPECT_EQ(r->tables[0].layout.claims[0].margin, 2.0);
  EXPECT_EQ(r->tables[0].layout.claims[0].margin_why, "a third of the gain the paper calls one");
  EXPECT_EQ(r->figures[0].y_label, "val_loss");  // defaults to the column
  EXPECT_EQ(r->figures[0].x_label, "epoch");
  json with_x = Minimal();
  with_x["figures"][0]["x_label"] = "agent steps";
  EXPECT_EQ(ParseExperimentRecord(with_x, "x")->figures[0].x_label, "agent steps");
  EXPECT_FALSE(r->figures[0].y_fit_from.has_value());
  with_x["figures"][0]["y_fit_from"] = 10;
  EXPECT_EQ(ParseExperimentRecord(with_x, "x")->figures[0].y_fit_from, 10.0);
  with_x["figures"][0]["y_fit_from"] = "10";
  EXPECT_NE(ParseExperimentRecord(with_x, "x").status().message().find("figures[0].y_fit_from"), std::string::npos);
  EXPECT_EQ(r->figures[1].max_images, 4);
  const json again = ExperimentRecordJson(*r, Minimal()["tables"], Minimal()["figures"]);
  auto r2 = ParseExperimentRecord(again, "again");
  ASSERT_TRUE(r2.ok()) << r2.status();
  EXPECT_EQ(again, ExperimentRecordJson(*r2, Minimal()["tables"], Minimal()["figures"]));
}

TEST(ExperimentRecordTest, ReferenceRowsNotesAndRelativeClaims) {
  json j = Minimal();
  j["tables"][0]["reference_rows"] = "reference_policies.json";
  j["tables"][0]["note"] = "On another scale.";
  j["tables"][0]["claims"] = json::parse(R"([{"claim": "c", "test": "greater", "a": "a", "b": "b", "relative": true}])");
  j["figures"][0]["reference_rows"] = "reference_policies.json";
  j["figures"][0]["reference_metric"] = "metrics.mean_eval_reward";
  auto r = ParseExperimentRecord(j, "e.json");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->tables[0].reference_rows, "reference_policies.json");
  EXPECT_EQ(r->tables[0].layout.note, "On another scale.");
  EXPECT_TRUE(r->tables[0].layout.claims[0].relative);
  EXPECT_EQ(r->figures[0].reference_rows, "reference_policies.json");
  EXPECT_EQ(r->figures[0].reference_metric, "metrics.mean_eval_reward");
  // Defaults: none of them.
  auto plain = ParseExperimentRecord(Minimal(), "e.json");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->tables[0].reference_rows, "");
  EXPECT_EQ(plain->figures[0].reference_metric, "");
  // A figure's reference rows need the metric to draw, and the other way round.
  j["figures"][0].erase("reference_metric");
  EXPECT_EQ(ParseExperimentRecord(j, "e.json").status().message(),
            "e.json.figures[0].reference_rows: reference_rows and reference_metric go together");
  j = Minimal();
  j["tables"][0]["claims"][0]["relative"] = "yes";
  EXPECT_FALSE(ParseExperimentRecord(j, "e.json").ok());
}

TEST(ExperimentRecordTest, RejectsUnknownKeysKindsAndVariants) {
  json j = Minimal();
  j["tables"][0]["colour"] = "red";
  EXPECT_EQ(ParseExperimentRecord(j, "e.json").status().message().rfind("e.json.tables[0].colour: unknown key", 0), 0u);
  j = Minimal();
  j["figures"][0]["kind"] = "pie";
  EXPECT_NE(ParseExperimentRecord(j, "e.json").status().message().find("'pie' is not one of"), std::string::npos);
  j = Minimal();
  j["tables"][0]["claims"][0]["b"] = "zz";
  EXPECT_NE(ParseExperimentRecord(j, "e.json").status().message().find("unknown variant 'zz'"), std::string::npos);
  j = Minimal();
  j["tables"][0]["claims"][0]["test"] = "more";
  EXPECT_FALSE(ParseExperimentRecord(j, "e.json").ok());
  // An equivalence claim names its margin and why; the other kinds take none.
  j = Minimal();
  j["tables"][0]["claims"][0].erase("margin");
  EXPECT_EQ(ParseExperimentRecord(j, "e.json").status().message(), "e.json.tables[0].claims[0].margin: missing");
  j = Minimal();
  j["tables"][0]["claims"][0]["margin"] = -1;
  EXPECT_EQ(ParseExperimentRecord(j, "e.json").status().message(), "e.json.tables[0].claims[0].margin: -1 is not > 0");
  j = Minimal();
  j["tables"][0]["claims"][0].erase("margin_why");
  EXPECT_EQ(ParseExperimentRecord(j, "e.json").status().message(), "e.json.tables[0].claims[0].margin_why: missing");
  j = Minimal();
  j["tables"][0]["claims"][0]["test"] = "greater";
  EXPECT_NE(ParseExperimentRecord(j, "e.json").status().message().find("only no_gain claims"), std::string::npos);
  j = Minimal();
  j["variants"][1]["id"] = "a";
  EXPECT_NE(ParseExperimentRecord(j, "e.json").status().message().find("duplicate variant 'a'"), std::string::npos);
}

}  // namespace
}  // namespace carnet::reports
