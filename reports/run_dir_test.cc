#include "reports/run_dir.h"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "train/metrics_columns.h"
#include "train/run_dir.h"

namespace carnet::reports {
namespace {

std::string MakeRunDir(const std::string& name, const std::string& result, const std::string& metrics) {
  const std::string dir = TestTempDir(name);
  EXPECT_TRUE(MakeDirs(dir).ok());
  if (!result.empty()) {
    EXPECT_TRUE(WriteFileAtomically(dir + "/result.json", result).ok());
  }
  if (!metrics.empty()) {
    EXPECT_TRUE(WriteFileAtomically(dir + "/metrics.csv", metrics).ok());
  }
  return dir;
}

constexpr char kResult[] = R"({"run": "r", "spec_hash": "ab", "seed": 7, "status": "finished",
  "stages": [{"name": "joint", "kind": "carnet_joint", "best_epoch": 2, "epochs_run": 3,
              "best": {"val_loss": 0.25}, "test": {"loss": 0.27}},
             {"name": "imitation", "kind": "imitation", "best_epoch": 1, "epochs_run": 2,
              "best": {"val_loss": 1.1, "val_accuracy": 61.5}, "test": {"loss": 1.2, "accuracy": 60.25}}],
  "metrics": {"val_accuracy": 61.5, "test_accuracy": 60.25}})";

constexpr char kMetrics[] =
    "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds,ms_ssim\n"
    "joint,1,0.5,0.6,0.6,1e-4,3.5,0.4\n"
    "joint,3,0.2,0.35,0.35,5e-5,3.4,0.7\n"
    "joint,2,0.3,0.25,0.25,1e-4,3.6,\n"
    "imitation,1,1.0,1.1,61.5,1e-3,1.0,nan\n";

TEST(RunDirTest, ReadsAFinishedRun) {
  const std::string dir = MakeRunDir("finished", kResult, kMetrics);
  EXPECT_TRUE(RunFinished(dir));
  auto run = LoadRun(dir);
  ASSERT_TRUE(run.ok()) << run.status();
  ASSERT_EQ(run->metrics.size(), 4u);
  EXPECT_EQ(run->metrics[1].stage, "joint");
  EXPECT_EQ(run->metrics[1].epoch, 3);
  EXPECT_DOUBLE_EQ(run->metrics[1].lr, 5e-5);
  EXPECT_DOUBLE_EQ(run->metrics[1].extra.at("ms_ssim"), 0.7);
  EXPECT_TRUE(std::isnan(run->metrics[2].extra.at("ms_ssim")));

  std::vector<EpochRow> joint = StageRows(run->metrics, "joint");
  ASSERT_EQ(joint.size(), 3u);
  EXPECT_EQ(joint[0].epoch, 1);
  EXPECT_EQ(joint[2].epoch, 3);
  EXPECT_DOUBLE_EQ(*RowValue(joint[2], "ms_ssim"), 0.7);
  EXPECT_DOUBLE_EQ(*RowValue(joint[2], "val_loss"), 0.35);
  EXPECT_FALSE(RowValue(joint[2], "nope").ok());
  // Differences of two columns: the over-fitting gap a curve figure plots.
  EXPECT_NEAR(*RowValue(joint[2], "val_loss-train_loss"), 0.35 - 0.2, 1e-15);
  EXPECT_NEAR(*RowValue(joint[0], "val_loss-train_loss"), 0.6 - 0.5, 1e-15);
  EXPECT_NEAR(*RowValue(joint[2], "ms_ssim-epoch"), 0.7 - 3, 1e-15);
  EXPECT_NEAR(*RowValue(joint[2], "1-val_loss-train_loss"), 1 - (0.35 - 0.2), 1e-15);
  EXPECT_TRUE(std::isnan(*RowValue(joint[1], "ms_ssim-val_loss")));  // an empty cell stays NaN
  auto unknown = RowValue(joint[2], "val_loss-nope");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("no column 'nope'"), std::string::npos) << unknown.status();
  for (const char* bad : {"val_loss-", "-train_loss", "val_loss-train_loss-lr"}) {
    auto malformed = RowValue(joint[2], bad);
    ASSERT_FALSE(malformed.ok()) << bad;
    EXPECT_EQ(malformed.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(malformed.status().message().find(bad), std::string::npos) << malformed.status();
  }
}

// The writer's side of the contract: what train/run_dir.cc writes for a
// training run (extra columns, one missing) and a DQN run (null losses) reads
// back here cell for cell.
TEST(RunDirTest, ReadsWhatTheTrainingRunDirectoryWrites) {
  using train::Json;
  const std::vector<Json> rows = {
      Json{{"stage", "joint"}, {"epoch", 1}, {"train_loss", 0.5}, {"val_loss", 0.25}, {"val_metric", 0.25},
           {"lr", 1e-4}, {"epoch_seconds", 2.5}, {"val_ms_ssim", 0.75}},
      Json{{"stage", "imitation"}, {"epoch", 2}, {"train_loss", 1.5}, {"val_loss", 1.0}, {"val_metric", 61.5},
           {"lr", 1e-3}, {"epoch_seconds", 1.0}, {"val_accuracy", 61.5}},
      Json{{"stage", "dqn"}, {"epoch", 2000}, {"train_loss", nullptr}, {"val_loss", nullptr}, {"val_metric", -12.5},
           {"lr", 5e-3}, {"epoch_seconds", nullptr}, {"reward_total", -12.5}}};
  const std::string dir = TestTempDir("written");
  auto written = train::RunDirectory::Open(dir);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_TRUE((*written)->WriteMetrics(rows).ok());

  auto read = ReadMetricsCsv(dir + "/metrics.csv");
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const EpochRow& row = (*read)[i];
    EXPECT_EQ(row.stage, rows[i].at("stage").get<std::string>());
    for (const char* column : train::kMetricsColumns) {
      if (std::string(column) == "stage") continue;
      const Json& cell = rows[i].at(column);
      const double value = *RowValue(row, column);
      if (cell.is_null()) {
        EXPECT_TRUE(std::isnan(value)) << i << " " << column;
      } else {
        EXPECT_EQ(value, cell.get<double>()) << i << " " << column;
      }
    }
    for (const char* extra : {"val_ms_ssim", "val_accuracy", "reward_total"}) {
      const double value = row.extra.at(extra);  // every row has every column
      if (rows[i].contains(extra)) {
        EXPECT_EQ(value, rows[i].at(extra).get<double>()) << i << " " << extra;
      } else {
        EXPECT_TRUE(std::isnan(value)) << i << " " << extra;
      }
    }
  }
}

TEST(RunDirTest, ExtractsMetricsByName) {
  auto run = LoadRun(MakeRunDir("extract", kResult, kMetrics));
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_DOUBLE_EQ(*ExtractMetric(*run, "metrics.val_accuracy"), 61.5);
  EXPECT_DOUBLE_EQ(*ExtractMetric(*run, "stages.imitation.test.accuracy"), 60.25);
  EXPECT_DOUBLE_EQ(*ExtractMetric(*run, "stages.joint.best.val_loss"), 0.25);
  // Last joint epoch is 3: 0.35 - 0.2.
  EXPECT_NEAR(*ExtractMetric(*run, "gap:joint"), 0.15, 1e-12);
  // Gaps by epoch: 0.1, -0.05, 0.15 (the rows are out of order in the file).
  EXPECT_NEAR(*ExtractMetric(*run, "mean_gap:joint:1"), 0.15, 1e-12);
  EXPECT_NEAR(*ExtractMetric(*run, "mean_gap:joint:2"), (-0.05 + 0.15) / 2, 1e-12);
  EXPECT_NEAR(*ExtractMetric(*run, "mean_gap:joint:3"), (0.1 - 0.05 + 0.15) / 3, 1e-12);
  EXPECT_NEAR(*ExtractMetric(*run, "mean_gap:joint:10"), (0.1 - 0.05 + 0.15) / 3, 1e-12);  // all it ran
  for (const char* bad : {"mean_gap:joint", "mean_gap:joint:0", "mean_gap:joint:x", "mean_gap::3", "mean_gap:"}) {
    auto malformed = ExtractMetric(*run, bad);
    ASSERT_FALSE(malformed.ok()) << bad;
    EXPECT_EQ(malformed.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(malformed.status().message().find("mean_gap:<stage>:<K>"), std::string::npos) << malformed.status();
  }
  auto no_rows = ExtractMetric(*run, "mean_gap:dqn:3");
  ASSERT_FALSE(no_rows.ok());
  EXPECT_NE(no_rows.status().message().find("no rows for stage 'dqn'"), std::string::npos) << no_rows.status();

  auto missing = ExtractMetric(*run, "metrics.val_ms_ssim");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no key 'metrics.val_ms_ssim'"), std::string::npos) << missing.status();
  auto no_stage = ExtractMetric(*run, "stages.dqn.best.val_loss");
  ASSERT_FALSE(no_stage.ok());
  EXPECT_NE(no_stage.status().message().find("no stage named 'dqn'"), std::string::npos);
  EXPECT_FALSE(ExtractMetric(*run, "gap:dqn").ok());
  EXPECT_FALSE(ExtractMetric(*run, "stages.joint.best").ok());  // an object, not a number
}

TEST(RunDirTest, NamesTheFailedHealthChecksOfAllStages) {
  const nlohmann::json result = nlohmann::json::parse(R"({"stages": [
      {"name": "vae", "health": {"kl_per_dim": {"value": 0.0001, "bound": 0.05, "at_least": true, "ok": false},
                                 "reconstruction_spread": {"value": 0.8, "bound": 0.1, "at_least": true, "ok": true}}},
      {"name": "mdnrnn", "health": {"nll_over_prior_entropy": {"value": 1.001, "bound": 0.95, "at_least": false,
                                                               "ok": false}}},
      {"name": "imitation"}]})");
  EXPECT_EQ(FailedHealthChecks(result), "vae kl_per_dim 0.0001 < 0.05; mdnrnn nll_over_prior_entropy 1.001 > 0.95");
  EXPECT_EQ(FailedHealthChecks(nlohmann::json::parse(R"({"stages": [{"name": "ae"}]})")), "");
  EXPECT_EQ(FailedHealthChecks(nlohmann::json::object()), "");
}

TEST(RunDirTest, UnfinishedAndMalformedRunsAreErrors) {
  const std::string running = MakeRunDir("running", "", "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds\n");
  EXPECT_FALSE(RunFinished(running));
  EXPECT_FALSE(LoadRun(running).ok());

  const std::string failed = MakeRunDir("failed", R"({"status": "failed"})", "");
  EXPECT_FALSE(RunFinished(failed));
  EXPECT_EQ(LoadRun(failed).status().code(), absl::StatusCode::kFailedPrecondition);

  auto bad_header = ParseMetricsCsv("stage,epoch,loss\n", "m.csv");
  ASSERT_FALSE(bad_header.ok());
  EXPECT_NE(bad_header.status().message().find("m.csv: header column 3 should be 'train_loss', got 'loss'"),
            std::string::npos)
      << bad_header.status();
  auto bad_cell = ParseMetricsCsv("stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds\nj,1,x,1,1,1,1\n", "m.csv");
  ASSERT_FALSE(bad_cell.ok());
  EXPECT_NE(bad_cell.status().message().find("m.csv:2: column 'train_loss': not a number: 'x'"), std::string::npos)
      << bad_cell.status();
}

}  // namespace
}  // namespace carnet::reports
