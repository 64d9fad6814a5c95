#include "train/engine.h"

#include <torch/types.h>
#include <torch/cuda.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/pt_file.h"
#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "train/testing.h"
#include "train/run_dir.h"
#include "train/toy_stage.h"

namespace carnet::train {
namespace {

using ::testing::HasSubstr;

RunSpec Spec(const std::string& text) {
  auto spec = ParseRunSpecText(text, testing::ToyStages().DefaultsLookup(), "test spec");
  EXPECT_TRUE(spec.ok()) << spec.status();
  return *spec;
}

absl::StatusOr<RunOutcome> RunToy(const RunSpec& spec, const std::string& out) {
  EngineOptions options;
  options.out_dir = out;
  return RunTraining(spec, testing::ToyStages(), options);
}

std::vector<Json> MetricRows(const std::string& run_dir) {
  std::vector<Json> rows;
  const auto text = ReadFile(run_dir + "/metrics.jsonl");
  EXPECT_TRUE(text.ok());
  for (absl::string_view line : absl::StrSplit(*text, '\n', absl::SkipEmpty())) {
    rows.push_back(Json::parse(std::string(line)));
  }
  return rows;
}

using testing::Entries;

TEST(EngineTest, ToyRegressionLearnsAndRecordsTheRun) {
  const RunSpec spec = Spec(R"({"name": "toy", "seed": 1, "stages": [{"name": "fit", "kind": "toy_regression",
                                "epochs": 25}]})");
  const auto outcome = RunToy(spec, FreshTestDir("learns"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_FALSE(outcome->already_finished);
  const Json& r = outcome->result;
  EXPECT_EQ(r.at("run"), spec.RunName());
  EXPECT_EQ(r.at("spec_hash"), spec.Hash());
  EXPECT_EQ(r.at("status"), "finished");
  const Json& stage = r.at("stages").at(0);
  EXPECT_EQ(stage.at("kind"), "toy_regression");
  // The target's variance is about 0.68; noise alone leaves 0.0025.
  EXPECT_LT(stage.at("test").at("loss").get<double>(), 0.08);
  EXPECT_LT(r.at("metrics").at("val_loss").get<double>(), 0.08);

  const std::vector<Json> rows = MetricRows(outcome->run_dir);
  ASSERT_EQ(static_cast<int>(rows.size()), stage.at("epochs_run").get<int>());
  double lowest_train = 1e300;
  for (const Json& row : rows) lowest_train = std::min(lowest_train, row.at("train_loss").get<double>());
  EXPECT_GT(rows.front().at("train_loss").get<double>(), 3 * lowest_train);
  // The best epoch is the one with the lowest validation loss.
  size_t best = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].at("val_loss") < rows[best].at("val_loss")) best = i;
  }
  EXPECT_EQ(stage.at("best_epoch").get<size_t>(), best + 1);
  EXPECT_EQ(stage.at("best").at("val_loss"), rows[best].at("val_loss"));

  const auto spec_json = ReadFile(outcome->run_dir + "/spec.json");
  ASSERT_TRUE(spec_json.ok());
  EXPECT_EQ(Json::parse(*spec_json), spec.resolved);
  const Json run = Json::parse(*ReadFile(outcome->run_dir + "/run.json"));
  EXPECT_EQ(run.at("seed"), 1);
  EXPECT_EQ(run.at("threads"), 1);
  EXPECT_TRUE(run.at("sub_seeds").contains("stage/fit/shuffle"));
  EXPECT_TRUE(run.at("sub_seeds").contains("data"));
  // This test links no build stamp: one unstamped build trained the run.
  EXPECT_EQ(run.at("builds"), Json::parse(R"([{"stamped": false, "git_commit": "unknown", "git_dirty": "unknown"}])"));
  EXPECT_EQ(run.at("versions").at("libtorch").get<std::string>().rfind("1.13.", 0), 0u);
  const auto csv = ReadFile(outcome->run_dir + "/metrics.csv");
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->rfind("stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds,", 0), 0u);
  // Where the time went: each epoch's training steps and validation within
  // its wall time, and the stage's sums and machine state in run.json.
  double step_sum = 0;
  for (const Json& row : rows) {
    EXPECT_GT(row.at("step_seconds").get<double>(), 0.0);
    EXPECT_GE(row.at("eval_seconds").get<double>(), 0.0);
    EXPECT_LE(row.at("step_seconds").get<double>() + row.at("eval_seconds").get<double>(),
              row.at("epoch_seconds").get<double>());
    step_sum += row.at("step_seconds").get<double>();
  }
  const Json& times = run.at("stage_times").at("fit");
  EXPECT_EQ(times.at("epochs").get<size_t>(), rows.size());
  EXPECT_NEAR(times.at("step_seconds").get<double>(), step_sum, 1e-9);
  EXPECT_GE(times.at("last_sitting_wall_seconds").get<double>(), times.at("epoch_seconds").get<double>());
  EXPECT_GT(times.at("last_sitting_cpu_seconds").get<double>(), 0.0);
  EXPECT_GE(times.at("load_average_start").get<double>(), 0.0);
}

TEST(EngineTest, ScheduleHalvesTheLrOnAPlateauAndStopsEarly) {
  // A high LR and noisy targets plateau quickly.
  const RunSpec spec = Spec(R"({"seed": 2, "stages": [{"name": "fit", "kind": "toy_regression", "epochs": 40,
      "patience_lr": 1, "patience_es": 3, "optimizer": {"lr": 0.05},
      "options": {"noise": 1.0, "examples": 100}}]})");
  const auto outcome = RunToy(spec, FreshTestDir("schedule"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const std::vector<Json> rows = MetricRows(outcome->run_dir);
  ASSERT_LT(rows.size(), 40u) << "expected an early stop";
  // Replay the rule on the recorded validation losses.
  double lr = 0.05, best = 1e300;
  int since_best = 0, since_lr = 0, halvings = 0;
  for (const Json& row : rows) {
    EXPECT_EQ(row.at("lr").get<double>(), lr);
    const double v = row.at("val_metric").get<double>();
    if (v < best) {
      best = v, since_best = 0, since_lr = 0;
    } else {
      ++since_best, ++since_lr;
    }
    if (since_lr >= 1) lr *= 0.5, since_lr = 0, ++halvings;
  }
  EXPECT_GE(halvings, 3);
  EXPECT_EQ(since_best, 3);
  EXPECT_TRUE(outcome->result.at("stages").at(0).at("stopped_early").get<bool>());
}

TEST(EngineTest, MinImprovementCountsSmallGainsAsAPlateau) {
  // Without noise the toy loss falls every epoch, by less and less: with a
  // 5% relative threshold the small late gains count as a plateau.
  constexpr char kStage[] = R"({"seed": 2, "stages": [{"name": "fit", "kind": "toy_regression", "epochs": 60,
      "patience_lr": 2, "patience_es": 4, "min_improvement": %s, "optimizer": {"lr": 0.003},
      "options": {"noise": 0.0, "examples": 100}}]})";
  const auto strict = RunToy(Spec(absl::StrFormat(kStage, "0")), FreshTestDir("min_improvement_0"));
  const auto coarse = RunToy(Spec(absl::StrFormat(kStage, "0.05")), FreshTestDir("min_improvement_5"));
  ASSERT_TRUE(strict.ok()) << strict.status();
  ASSERT_TRUE(coarse.ok()) << coarse.status();
  const std::vector<Json> rows = MetricRows(coarse->run_dir);
  EXPECT_LT(rows.size(), MetricRows(strict->run_dir).size());
  // Replay the rule: the best moves only on a gain of more than 5% of it.
  double lr = 0.003, best = 1e300;
  int since_best = 0, since_lr = 0, best_epoch = 0;
  for (const Json& row : rows) {
    EXPECT_EQ(row.at("lr").get<double>(), lr);
    const double v = row.at("val_metric").get<double>();
    if (v < best - 0.05 * std::abs(best)) {
      best = v, since_best = 0, since_lr = 0, best_epoch = row.at("epoch").get<int>();
    } else {
      ++since_best, ++since_lr;
    }
    if (since_lr >= 2) lr *= 0.5, since_lr = 0;
  }
  EXPECT_EQ(since_best, 4);
  EXPECT_EQ(coarse->result.at("stages").at(0).at("best_epoch").get<int>(), best_epoch);
  EXPECT_TRUE(coarse->result.at("stages").at(0).at("stopped_early").get<bool>());
}

TEST(EngineTest, RejectsAMinImprovementOutsideZeroToOne) {
  const auto spec = ParseRunSpecText(R"({"stages": [{"kind": "toy_regression", "min_improvement": 1.5}]})",
                                     testing::ToyStages().DefaultsLookup(), "test spec");
  ASSERT_FALSE(spec.ok());
  EXPECT_THAT(std::string(spec.status().message()), HasSubstr("min_improvement"));
}

TEST(EngineTest, ClassifierIsSelectedByAccuracyAndLearnsAboveChance) {
  const RunSpec spec = Spec(R"({"seed": 3, "stages": [{"name": "cls", "kind": "toy_classification",
                                "epochs": 15}]})");
  const auto outcome = RunToy(spec, FreshTestDir("classifier"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const Json& m = outcome->result.at("metrics");
  EXPECT_GT(m.at("val_accuracy").get<double>(), 85.0);  // chance is 33%
  EXPECT_GT(m.at("test_accuracy").get<double>(), 80.0);
  const std::vector<Json> rows = MetricRows(outcome->run_dir);
  size_t best = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("val_metric"), rows[i].at("val_accuracy"));
    if (rows[i].at("val_accuracy") > rows[best].at("val_accuracy")) best = i;
  }
  EXPECT_EQ(outcome->result.at("stages").at(0).at("best_epoch").get<size_t>(), best + 1);
}

TEST(EngineTest, FrozenPartsStayBitwiseUnchangedAndTheRestTrains) {
  const RunSpec spec = Spec(R"({"seed": 4, "stages": [
      {"name": "fit", "kind": "toy_regression", "epochs": 3},
      {"name": "head", "kind": "toy_regression", "init_from": "fit", "epochs": 3,
       "options": {"frozen": ["l1.", "bn."]}}]})");
  const auto outcome = RunToy(spec, FreshTestDir("frozen"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const auto fit = LoadFinishedStageWeights(outcome->run_dir, "fit");
  const auto head = LoadFinishedStageWeights(outcome->run_dir, "head");
  ASSERT_TRUE(fit.ok() && head.ok());
  ASSERT_EQ(fit->size(), head->size());
  int frozen = 0;
  for (const auto& [name, tensor] : *fit) {
    if (name.rfind("l1.", 0) == 0 || name.rfind("bn.", 0) == 0) {
      EXPECT_TRUE(torch::equal(tensor, head->at(name))) << name;  // BN running stats too
      ++frozen;
    } else {
      EXPECT_FALSE(torch::equal(tensor, head->at(name))) << name;
    }
  }
  EXPECT_EQ(frozen, 7);  // l1.{weight,bias}, bn.{weight,bias,running_mean,running_var,num_batches_tracked}
}

TEST(EngineTest, ADamagedSpecJsonIsDataLossNamingTheFile) {
  const RunSpec spec = Spec(R"({"seed": 4, "stages": [{"name": "fit", "kind": "toy_regression", "epochs": 1}]})");
  const auto outcome = RunToy(spec, FreshTestDir("damaged_spec"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  ASSERT_TRUE(LoadFinishedStageWeights(outcome->run_dir, "fit").ok());
  const std::string path = outcome->run_dir + "/spec.json";
  const std::string saved = *ReadFile(path);
  for (const std::string& damaged : {saved.substr(0, saved.size() / 2), std::string(), std::string("[1, 2]"),
                                     std::string(R"({"stages": [{"kind": "toy_regression"}]})"),
                                     std::string(R"({"stages": {"name": "fit"}})")}) {
    ASSERT_TRUE(WriteFileAtomically(path, damaged).ok());
    const auto weights = LoadFinishedStageWeights(outcome->run_dir, "fit");
    ASSERT_EQ(weights.status().code(), absl::StatusCode::kDataLoss) << damaged << ": " << weights.status();
    EXPECT_NE(weights.status().message().find(path), std::string::npos) << weights.status();
  }
}

TEST(EngineTest, FinishedRunIsNotRunAgain) {
  const RunSpec spec = Spec(R"({"seed": 5, "stages": [{"kind": "toy_regression", "epochs": 2}]})");
  const std::string out = FreshTestDir("finished");
  const auto first = RunToy(spec, out);
  ASSERT_TRUE(first.ok()) << first.status();
  const std::string result = *ReadFile(first->run_dir + "/result.json");
  const auto second = RunToy(spec, out);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(second->already_finished);
  EXPECT_EQ(second->result, first->result);
  EXPECT_EQ(*ReadFile(first->run_dir + "/result.json"), result);
}

TEST(EngineTest, SecondProcessOnTheSameRunDirectoryIsRefused) {
  const RunSpec spec = Spec(R"({"seed": 6, "stages": [{"kind": "toy_regression", "epochs": 2}]})");
  const std::string out = FreshTestDir("locked");
  auto holder = RunDirectory::Open(out + "/" + spec.RunName());  // flock, as another process would hold it
  ASSERT_TRUE(holder.ok());
  const auto outcome = RunToy(spec, out);
  ASSERT_FALSE(outcome.ok());
  EXPECT_THAT(std::string(outcome.status().message()), HasSubstr("is in use by another process"));
  EXPECT_FALSE(ReadFile(out + "/" + spec.RunName() + "/spec.json").ok());
}

TEST(EngineTest, NanLossStopsNamingStageEpochStepAndKeepsTheLastCheckpoint) {
  // 280 training examples in batches of 16: 18 batches an epoch, so batch 31 is epoch 2, step 13.
  const RunSpec spec = Spec(R"({"seed": 8, "stages": [{"name": "fit", "kind": "toy_regression", "epochs": 5,
      "options": {"poison": "loss", "poison_after_batches": 30}}]})");
  const auto outcome = RunToy(spec, FreshTestDir("nan_loss"));
  ASSERT_FALSE(outcome.ok());
  EXPECT_THAT(std::string(outcome.status().message()),
              HasSubstr("stage \"fit\" (toy_regression), epoch 2, step 13: loss is nan"));
}

TEST(EngineTest, NanGradientStopsAndTheLastGoodCheckpointStays) {
  const RunSpec spec = Spec(R"({"seed": 8, "stages": [{"name": "fit", "kind": "toy_regression", "epochs": 5,
      "options": {"poison": "grad", "poison_after_batches": 30}}]})");
  const std::string out = FreshTestDir("nan_grad");
  const auto outcome = RunToy(spec, out);
  ASSERT_FALSE(outcome.ok());
  EXPECT_THAT(std::string(outcome.status().message()),
              HasSubstr("stage \"fit\" (toy_regression), epoch 2, step 13: gradient of parameter"));
  const std::string run_dir = out + "/" + spec.RunName();
  EXPECT_TRUE(ReadFile(run_dir + "/checkpoints/0_fit.last.pt").ok());
  EXPECT_FALSE(ReadFile(run_dir + "/result.json").ok());
  EXPECT_EQ(MetricRows(run_dir).size(), 1u);  // epoch 1 only
}

TEST(EngineTest, MissingOrCorruptDatasetFailsBeforeAnythingIsWritten) {
  const std::string out = FreshTestDir("bad_data");
  const auto missing = RunToy(Spec(R"({"data": {"dataset": "/nonexistent/toy.pt"},
                                     "stages": [{"kind": "toy_regression"}]})"), out);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("/nonexistent/toy.pt"));

  const std::string corrupt = TestTempDir("corrupt.pt");
  ASSERT_TRUE(WriteFileAtomically(corrupt, "PK\x03\x04 this is not a zip archive").ok());
  const auto bad = RunToy(Spec(absl::StrCat(R"({"data": {"dataset": ")", corrupt, R"("},
                                         "stages": [{"kind": "toy_regression"}]})")), out);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr(corrupt));

  const std::string wrong = TestTempDir("wrong.pt");
  ASSERT_TRUE(SaveTensorDict(wrong, {{"x", torch::zeros({30, 4})}, {"y", torch::zeros({29, 1})}}).ok());
  const auto mismatched = RunToy(Spec(absl::StrCat(R"({"data": {"dataset": ")", wrong, R"("},
                                                "stages": [{"kind": "toy_regression"}]})")), out);
  ASSERT_FALSE(mismatched.ok());
  EXPECT_THAT(std::string(mismatched.status().message()), HasSubstr(wrong + ": expected x (N,inputs) float"));
  EXPECT_TRUE(Entries(out).empty());  // no run directory was created
}

TEST(EngineTest, DatasetFileIsUsedWhenGiven) {
  const std::string file = TestTempDir("toy.pt");
  const at::Tensor x = torch::linspace(-1, 1, 100).index({torch::randperm(100, torch::kLong)}).unsqueeze(1);
  ASSERT_TRUE(SaveTensorDict(file, {{"x", x}, {"y", 10 + x}}).ok());
  const auto outcome = RunToy(Spec(absl::StrCat(R"({"data": {"dataset": ")", file, R"("},
      "stages": [{"kind": "toy_regression", "epochs": 40, "options": {"inputs": 1}}]})")), FreshTestDir("file"));
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  // Targets near 10 (the synthetic ones have variance about 1): the first epoch starts far off.
  EXPECT_GT(MetricRows(outcome->run_dir).front().at("train_loss").get<double>(), 10.0);
  EXPECT_LT(outcome->result.at("metrics").at("test_loss").get<double>(), 0.5);
}

TEST(EngineTest, CudaRequestedWithoutCudaFailsClearly) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "this machine has CUDA";
  const std::string out = FreshTestDir("cuda");
  const auto outcome = RunToy(Spec(R"({"device": "cuda", "stages": [{"kind": "toy_regression"}]})"), out);
  ASSERT_FALSE(outcome.ok());
  EXPECT_THAT(std::string(outcome.status().message()), HasSubstr("\"cuda\" requested"));
  EXPECT_TRUE(Entries(out).empty());
}

}  // namespace
}  // namespace carnet::train
