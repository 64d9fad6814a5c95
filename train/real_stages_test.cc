// The real stage kinds end to end through the engine, in process: CARNet's
// pipeline (ae_pretrain -> carnet_joint -> imitation) and World Models'
// (wm_vae -> wm_mdnrnn -> wm_controller) on tiny datasets, frozen parts
// bitwise unchanged, samples written, an imitation run on simulator data
// above the majority-class rate, and bad specs or data failing with the key
// or the file named and nothing written.
#include <torch/types.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "data/synthetic.h"
#include "envs/recorder.h"
#include "gmock/gmock.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "train/builtin_stages.h"
#include "train/engine.h"
#include "train/testing.h"

namespace carnet::train {
namespace {

using ::testing::HasSubstr;

std::string SyntheticDataset() {
  static const std::string* dir = [] {
    auto* d = new std::string(TestTempDir("synthetic64"));
    data::SyntheticOptions o;
    o.num_logs = 6;
    o.steps_per_log = 40;
    o.width = o.height = 64;
    o.cameras = {"front", "left"};
    o.seed = 3;
    const absl::Status s = data::WriteSyntheticDataset(*d, o);
    if (!s.ok()) std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return d;
  }();
  return *dir;
}

absl::StatusOr<RunSpec> Spec(const std::string& text) {
  return ParseRunSpecText(text, BuiltinStages().DefaultsLookup(), "test.json");
}

absl::StatusOr<RunOutcome> Train(const std::string& text, const std::string& out) {
  ASSIGN_OR_RETURN(RunSpec spec, Spec(text));
  EngineOptions options;
  options.out_dir = out;
  return RunTraining(spec, BuiltinStages(), options);
}

// Spec text with $DATA replaced by `dataset`.
std::string WithData(const std::string& text, const std::string& dataset) {
  return absl::StrReplaceAll(text, {{"$DATA", dataset}});
}

constexpr char kCarnetSpec[] = R"({
  "name": "carnet_tiny", "seed": 11,
  "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3},
  "data": {"dataset": "$DATA"},
  "stages": [
    {"name": "ae", "kind": "ae_pretrain", "batch_size": 8, "epochs": 3, "max_train_batches": 6, "max_eval_batches": 2,
     "optimizer": {"lr": 3e-3}},
    {"name": "joint", "kind": "carnet_joint", "init_from": "ae", "batch_size": 4, "epochs": 2,
     "max_train_batches": 3, "max_eval_batches": 2},
    {"name": "imitation", "kind": "imitation", "init_from": "joint", "batch_size": 16, "epochs": 3}
  ]
})";

bool SameTensors(const TensorDict& a, const std::string& prefix, const TensorDict& b) {
  if (b.empty()) return false;
  for (const auto& [name, tensor] : b) {
    auto it = a.find(prefix + name);
    if (it == a.end() || !torch::equal(it->second, tensor)) return false;
  }
  return true;
}

TEST(RealStages, CarnetPipelineTrainsFreezesAndWritesSamples) {
  const std::string out = TestTempDir("carnet_pipeline");
  auto outcome = Train(WithData(kCarnetSpec, SyntheticDataset()), out);
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const Json& r = outcome->result;
  ASSERT_EQ(r.at("stages").size(), 3u);
  EXPECT_EQ(r.at("stages")[0].at("kind"), "ae_pretrain");
  EXPECT_EQ(r.at("stages")[2].at("kind"), "imitation");
  // The autoencoder learns: its training loss falls over three epochs.
  std::ifstream rows(outcome->run_dir + "/metrics.jsonl");
  std::vector<double> ae_train;
  for (std::string line; std::getline(rows, line);) {
    const Json row = Json::parse(line);
    if (row.at("stage") != "ae") continue;
    ae_train.push_back(row.at("train_loss").get<double>());
    // Evaluation also scores the reconstructions on batch statistics: a
    // different measure of the same weights, not the eval-mode one.
    const double batch_stats = row.at("val_ms_ssim_batch_stats").get<double>();
    EXPECT_GT(batch_stats, 0.0);
    EXPECT_LE(batch_stats, 1.0);
    EXPECT_NE(batch_stats, row.at("val_ms_ssim").get<double>());
  }
  ASSERT_EQ(ae_train.size(), 3u);
  EXPECT_LT(ae_train[2], ae_train[0] - 0.02);
  const Json& joint_test = r.at("stages")[1].at("test");
  EXPECT_GT(joint_test.at("ms_ssim").get<double>(), 0.0);
  EXPECT_LE(joint_test.at("ms_ssim").get<double>(), 1.0);
  const double accuracy = r.at("metrics").at("test_accuracy").get<double>();
  EXPECT_GE(accuracy, 0.0);
  EXPECT_LE(accuracy, 100.0);
  // Warm starts carried the weights, and the frozen backbone did not move.
  auto ae = LoadFinishedStageWeights(outcome->run_dir, "ae");
  auto joint = LoadFinishedStageWeights(outcome->run_dir, "joint");
  auto imitation = LoadFinishedStageWeights(outcome->run_dir, "imitation");
  ASSERT_TRUE(ae.ok() && joint.ok() && imitation.ok());
  EXPECT_TRUE(SameTensors(*imitation, "backbone.", *joint));
  EXPECT_FALSE(SameTensors(*joint, "autoencoder.", *ae)) << "the joint stage trains the autoencoder too";
  for (const char* png : {"reconstructions/ae.png", "reconstructions/ae_batch_stats.png", "predictions/joint.png", "dreams/joint.png"}) {
    EXPECT_TRUE(ReadFile(outcome->run_dir + "/samples/" + png).ok()) << png;
  }
  // The class counts of the imitation windows, per split, for the histogram.
  const Json splits = Json::parse(ReadFile(outcome->run_dir + "/splits.json").value());
  int64_t windows = 0;
  for (const char* split : {"train", "val", "test"}) {
    ASSERT_EQ(splits.at(split).at("window_action_classes").size(), 9u) << split;
    for (const Json& c : splits.at(split).at("window_action_classes")) windows += c.get<int64_t>();
  }
  EXPECT_EQ(windows, 6 * (40 - 16));  // 6 logs of 40 steps, windows spanning 16 steps
}

// Whatever image loss they train on, the autoencoder and the joint stage score
// their test and validation reconstructions by MS-SSIM, MSE and the blur
// measures (ablation_loss's tables read them from result.json).
TEST(RealStages, BothImageLossesReportMsSsimMseAndSharpnessOfTheirReconstructions) {
  for (const char* loss : {"ms_ssim", "mse"}) {
    const std::string out = TestTempDir(absl::StrCat("image_terms_", loss));
    auto outcome = Train(WithData(absl::StrCat(R"({
      "name": "terms", "seed": 13,
      "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "image_loss": ")", loss, R"("},
      "data": {"dataset": "$DATA"},
      "stages": [
        {"name": "ae", "kind": "ae_pretrain", "batch_size": 8, "epochs": 1, "max_train_batches": 2, "max_eval_batches": 1},
        {"name": "joint", "kind": "carnet_joint", "init_from": "ae", "batch_size": 4, "epochs": 1,
         "max_train_batches": 2, "max_eval_batches": 1}]})"), SyntheticDataset()), out);
    ASSERT_TRUE(outcome.ok()) << loss << ": " << outcome.status();
    for (int i = 0; i < 2; ++i) {
      const Json& test = outcome->result.at("stages")[i].at("test");
      SCOPED_TRACE(absl::StrCat(loss, " stage ", i, ": ", test.dump()));
      ASSERT_TRUE(test.contains("ms_ssim") && test.contains("mse") && test.contains("sharpness") &&
                  test.contains("gradient_ratio"));
      EXPECT_GT(test.at("ms_ssim").get<double>(), 0.0);
      EXPECT_LE(test.at("ms_ssim").get<double>(), 1.0);
      EXPECT_GT(test.at("mse").get<double>(), 0.0);
      EXPECT_TRUE(std::isfinite(test.at("sharpness").get<double>()));
      EXPECT_GT(test.at("gradient_ratio").get<double>(), 0.0);
      if (i == 0) {  // the autoencoder's loss is its image loss
        EXPECT_NEAR(test.at("loss").get<double>(),
                    std::string(loss) == "mse" ? test.at("mse").get<double>() : 1 - test.at("ms_ssim").get<double>(),
                    1e-12);
      }
    }
    std::ifstream rows(outcome->run_dir + "/metrics.jsonl");
    int seen = 0;
    for (std::string line; std::getline(rows, line); ++seen) {
      const Json row = Json::parse(line);
      EXPECT_TRUE(row.contains("val_sharpness") && row.contains("val_gradient_ratio") && row.contains("val_mse") &&
                  row.contains("val_ms_ssim"))
          << line;
    }
    EXPECT_EQ(seen, 2);
  }
}

TEST(RealStages, WorldModelsPipelineFreezesEachEarlierStage) {
  const std::string out = TestTempDir("wm_pipeline");
  auto outcome = Train(WithData(R"({
    "name": "wm_tiny", "seed": 12,
    "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "actions": true, "wm_rnn_hidden": 32},
    "data": {"dataset": "$DATA"},
    "stages": [
      {"name": "vae", "kind": "wm_vae", "batch_size": 8, "epochs": 1, "max_train_batches": 3, "max_eval_batches": 1},
      {"name": "mdnrnn", "kind": "wm_mdnrnn", "init_from": "vae", "batch_size": 4, "epochs": 1,
       "max_train_batches": 3, "max_eval_batches": 1},
      {"name": "imitation", "kind": "wm_controller", "init_from": "mdnrnn", "batch_size": 16, "epochs": 2}
    ]})", SyntheticDataset()), out);
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  auto vae = LoadFinishedStageWeights(outcome->run_dir, "vae");
  auto mdnrnn = LoadFinishedStageWeights(outcome->run_dir, "mdnrnn");
  auto controller = LoadFinishedStageWeights(outcome->run_dir, "imitation");
  ASSERT_TRUE(vae.ok() && mdnrnn.ok() && controller.ok());
  TensorDict vae_part, rnn_part;
  for (const auto& [name, t] : *vae) {
    if (absl::StartsWith(name, "vae.")) vae_part[name] = t;
  }
  for (const auto& [name, t] : *mdnrnn) {
    if (absl::StartsWith(name, "mdn_rnn.")) rnn_part[name] = t;
  }
  EXPECT_TRUE(SameTensors(*mdnrnn, "", vae_part)) << "the MDN-RNN stage changed the VAE";
  EXPECT_TRUE(SameTensors(*controller, "", vae_part)) << "the controller stage changed the VAE";
  EXPECT_TRUE(SameTensors(*controller, "", rnn_part)) << "the controller stage changed the MDN-RNN";
  EXPECT_TRUE(outcome->result.at("metrics").contains("val_accuracy"));
  EXPECT_TRUE(ReadFile(outcome->run_dir + "/samples/reconstructions/vae.png").ok());
  EXPECT_TRUE(ReadFile(outcome->run_dir + "/samples/dreams/mdnrnn.png").ok());
}

// The controller probes (options.features) run through the same stages:
// CARNet's head on the latest code and prediction, World Models' on h alone.
TEST(RealStages, ControllerProbesTrainOnTheirFeatures) {
  const std::string carnet = absl::StrReplaceAll(
      WithData(kCarnetSpec, SyntheticDataset()),
      {{"\"kind\": \"imitation\",", "\"kind\": \"imitation\", \"options\": {\"features\": \"code_and_prediction\"},"}});
  const std::string wm = WithData(R"({
    "name": "wm_probe", "seed": 12,
    "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "wm_rnn_hidden": 32},
    "data": {"dataset": "$DATA"},
    "stages": [
      {"name": "vae", "kind": "wm_vae", "batch_size": 8, "epochs": 1, "max_train_batches": 3, "max_eval_batches": 1},
      {"name": "mdnrnn", "kind": "wm_mdnrnn", "init_from": "vae", "batch_size": 4, "epochs": 1,
       "max_train_batches": 3, "max_eval_batches": 1},
      {"name": "imitation", "kind": "wm_controller", "init_from": "mdnrnn", "batch_size": 16, "epochs": 2,
       "options": {"features": "h"}}
    ]})", SyntheticDataset());
  for (const std::string& text : {carnet, wm}) {
    auto outcome = Train(text, TestTempDir("controller_probe"));
    ASSERT_TRUE(outcome.ok()) << outcome.status();
    const double accuracy = outcome->result.at("metrics").at("test_accuracy").get<double>();
    EXPECT_GE(accuracy, 0.0);
    EXPECT_LE(accuracy, 100.0);
  }
}

// A tiny simulator dataset: the front camera at 64x64, autopilot episodes
// (recorded once per test binary).
std::string SimulatorDataset() {
  static const std::string* dir = new std::string([] {
  envs::RecordOptions o;
  o.env.width = o.env.height = 64;
  o.env.max_steps = 150;
  o.steps = 1500;
  o.seed = 5;
  o.progress = false;
  o.out = TestTempDir("sim64");
  auto summary = envs::RecordDataset(o);
  EXPECT_TRUE(summary.ok()) << summary.status();
  return o.out;
  }());
  return *dir;
}

TEST(RealStages, ImitationOnSimulatorDataBeatsTheMajorityClass) {
  const std::string out = TestTempDir("sim_imitation");
  auto outcome = Train(WithData(R"({
    "name": "sim_imitation", "seed": 13,
    "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "sensors": true},
    "data": {"dataset": "$DATA"},
    "stages": [
      {"name": "ae", "kind": "ae_pretrain", "batch_size": 16, "epochs": 1, "max_train_batches": 8, "max_eval_batches": 1},
      {"name": "joint", "kind": "carnet_joint", "init_from": "ae", "batch_size": 8, "epochs": 1,
       "max_train_batches": 8, "max_eval_batches": 1},
      {"name": "imitation", "kind": "imitation", "init_from": "joint", "epochs": 30, "patience_es": 30}
    ]})", SimulatorDataset()), out);
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const Json& stage = outcome->result.at("stages")[2];
  const double majority = stage.at("test").at("majority_rate").get<double>();
  const double accuracy = stage.at("test").at("accuracy").get<double>();
  std::printf("imitation on simulator data: test accuracy %.2f%%, majority class %.2f%%\n", accuracy, majority);
  EXPECT_GT(accuracy, majority + 5.0);
}

// World Models with its authors' loss on simulator frames: every stage
// records its health checks, and none is degenerate: the VAE keeps
// information in z (0.32 nats per dimension here, against ~1e-4 for the
// collapsed runs of the mean-scaled loss) and reconstructions that follow
// their inputs, the MDN-RNN predicts the next z better than the prior does.
TEST(RealStages, WorldModelsWithTheReferenceLossPassItsHealthChecks) {
  const std::string out = TestTempDir("wm_health");
  auto outcome = Train(WithData(R"({
    "name": "wm_health", "seed": 14,
    "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "actions": true, "wm_rnn_hidden": 64},
    "data": {"dataset": "$DATA"},
    "stages": [
      {"name": "vae", "kind": "wm_vae", "batch_size": 16, "epochs": 150, "max_train_batches": 10, "max_eval_batches": 2,
       "optimizer": {"lr": 1e-3}},
      {"name": "mdnrnn", "kind": "wm_mdnrnn", "init_from": "vae", "batch_size": 8, "epochs": 20,
       "max_train_batches": 10, "max_eval_batches": 2, "optimizer": {"lr": 1e-3}},
      {"name": "imitation", "kind": "wm_controller", "init_from": "mdnrnn", "epochs": 20, "patience_es": 20}
    ]})", SimulatorDataset()), out);
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const Json& stages = outcome->result.at("stages");
  for (const Json& stage : stages) {
    ASSERT_TRUE(stage.contains("health")) << stage.dump();
    for (const auto& [name, check] : stage.at("health").items()) {
      std::printf("%s %s: %.4f (bound %.3f)\n", stage.at("name").get<std::string>().c_str(), name.c_str(),
                  check.at("value").get<double>(), check.at("bound").get<double>());
      EXPECT_TRUE(check.at("ok").get<bool>()) << stage.at("name") << " " << name << ": " << check.dump();
    }
  }
  EXPECT_GE(stages[0].at("health").at("kl_per_dim").at("value").get<double>(), 0.2);
  EXPECT_GT(stages[0].at("health").at("reconstruction_spread").at("value").get<double>(), 0.1);
  EXPECT_LT(stages[1].at("health").at("nll_over_prior_entropy").at("value").get<double>(), 0.95);
  EXPECT_TRUE(stages[2].at("health").contains("accuracy_over_majority"));
}

TEST(RealStages, BadSpecsAndDataFailNamingTheCauseAndWriteNothing) {
  const std::string out = TestTempDir("bad");
  auto expect_error = [&](const std::string& text, const std::string& message) {
    auto outcome = Train(text, out);
    ASSERT_FALSE(outcome.ok()) << text;
    EXPECT_THAT(std::string(outcome.status().message()), HasSubstr(message));
    EXPECT_TRUE(testing::Entries(out).empty()) << "nothing is written for " << message;
  };
  const std::string good = WithData(kCarnetSpec, SyntheticDataset());
  expect_error(WithData(kCarnetSpec, "/nonexistent/data"), "/nonexistent/data");
  expect_error(absl::StrReplaceAll(good, {{"\"ae_64_64\"", "\"ae_64_99\""}}), "model.architecture");
  expect_error(absl::StrReplaceAll(good, {{"\"ms_ssim_levels\": 3", "\"ms_ssim_levels\": 5"}}),
               "model.ms_ssim_levels: 5 is not in 1..3");
  expect_error(absl::StrReplaceAll(good, {{"\"ms_ssim_levels\": 3", "\"ms_ssim_levels\": 3, \"rnn\": \"rnn\""}}),
               "model.rnn: \"rnn\" is not");
  // A controller probe that does not exist: the error names the stage, the key and the choices.
  expect_error(absl::StrReplaceAll(good, {{"\"kind\": \"imitation\",", "\"kind\": \"imitation\", \"options\": {\"features\": \"z\"},"}}),
               "stage \"imitation\" (imitation): options.features: \"z\" is not one of \"predictions\", \"codes\", \"code_and_prediction\"");
  // Unknown keys stop at parsing, naming the key path.
  auto unknown = Spec(absl::StrReplaceAll(good, {{"\"ms_ssim_levels\": 3", "\"ms_ssim_level\": 3"}}));
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(std::string(unknown.status().message()), HasSubstr("model.ms_ssim_level"));
  // A truncated shard: the dataset does not open.
  const std::string broken = TestTempDir("broken64");
  data::SyntheticOptions o;
  o.num_logs = 4;
  o.steps_per_log = 20;
  o.width = o.height = 64;
  ASSERT_TRUE(data::WriteSyntheticDataset(broken, o).ok());
  std::string shard;
  for (const std::string& name : testing::Entries(broken)) {
    if (absl::EndsWith(name, ".bin") || absl::StrContains(name, "shard")) shard = broken + "/" + name;
  }
  ASSERT_FALSE(shard.empty());
  auto bytes = ReadFile(shard);
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(WriteFileAtomically(shard, bytes->substr(0, bytes->size() / 2)).ok());
  expect_error(WithData(kCarnetSpec, broken), broken);
}

}  // namespace
}  // namespace carnet::train
