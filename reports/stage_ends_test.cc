#include "reports/stage_ends.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

// A run with an autoencoder that reached its cap while still improving, a
// joint stage that stopped on its patience, and an imitation stage (not a
// representation stage) on top.
std::string MakeRun(const std::string& name, bool with_spec) {
  const std::string dir = TestTempDir(name);
  EXPECT_TRUE(MakeDirs(dir).ok());
  EXPECT_TRUE(WriteFileAtomically(dir + "/result.json", R"({"status": "finished", "stages": [
      {"name": "ae", "kind": "ae_pretrain", "epochs_run": 12, "best_epoch": 12, "stopped_early": false},
      {"name": "joint", "kind": "carnet_joint", "epochs_run": 5, "best_epoch": 2, "stopped_early": true},
      {"name": "imitation", "kind": "imitation", "epochs_run": 3, "best_epoch": 3, "stopped_early": false}]})")
                  .ok());
  std::string csv = "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds\n";
  // ae: 1.0, 0.9, ..., 0.45 at epoch 12 (falls by 0.05 per epoch).
  for (int e = 1; e <= 12; ++e) absl::StrAppend(&csv, "ae,", e, ",0,", 1.05 - 0.05 * e, ",0,0.001,1\n");
  // joint: best 0.3 at epoch 2, then flat above it; epoch 4 without validation.
  absl::StrAppend(&csv, "joint,1,0,0.4,0,0.001,1\njoint,2,0,0.3,0,0.001,1\njoint,3,0,0.31,0,0.0005,1\n",
                  "joint,4,0,nan,0,0.0005,1\njoint,5,0,0.32,0,0.00025,1\n");
  absl::StrAppend(&csv, "imitation,1,0,1,50,0.001,1\nimitation,2,0,0.9,55,0.001,1\nimitation,3,0,0.8,60,0.001,1\n");
  EXPECT_TRUE(WriteFileAtomically(dir + "/metrics.csv", csv).ok());
  if (with_spec) {
    EXPECT_TRUE(WriteFileAtomically(dir + "/spec.json", R"({"stages": [
        {"name": "ae", "epochs": 12, "patience_es": 4, "min_improvement": 0.01},
        {"name": "joint", "epochs": 40, "patience_es": 4}, {"name": "imitation", "epochs": 60}]})")
                    .ok());
  }
  return dir;
}

TEST(StageEndsTest, CappedAndPatientStagesWithTheirRecentGain) {
  auto run = LoadRun(MakeRun("stage_ends", /*with_spec=*/true));
  ASSERT_TRUE(run.ok()) << run.status();
  auto ends = RepresentationStageEnds(*run);
  ASSERT_TRUE(ends.ok()) << ends.status();
  ASSERT_EQ(ends->size(), 2u);  // the imitation stage is not a representation stage

  const StageEnd& ae = (*ends)[0];
  EXPECT_EQ(ae.stage, "ae");
  EXPECT_EQ(ae.kind, "ae_pretrain");
  EXPECT_EQ(ae.epochs_run, 12);
  EXPECT_EQ(ae.epoch_cap, 12);
  EXPECT_FALSE(ae.stopped_early);
  EXPECT_NEAR(ae.best_val_loss, 0.45, 1e-12);
  // The spec's patience is 4: over the last 4 epochs the best fell from 0.65 (epoch 8) to 0.45.
  EXPECT_EQ(ae.patience, 4);
  EXPECT_DOUBLE_EQ(ae.min_improvement, 0.01);
  EXPECT_NEAR(ae.recent_fall, (0.65 - 0.45) / 0.65, 1e-12);
  EXPECT_DOUBLE_EQ(ae.final_lr, 0.001);
  // Its best came in its last epoch: no epoch after it.
  EXPECT_EQ(ae.epochs_near_best, 0);

  const StageEnd& joint = (*ends)[1];
  EXPECT_EQ(joint.stage, "joint");
  EXPECT_EQ(joint.epoch_cap, 40);
  EXPECT_TRUE(joint.stopped_early);
  EXPECT_EQ(joint.best_epoch, 2);
  EXPECT_NEAR(joint.best_val_loss, 0.3, 1e-12);
  // 4 epochs with a validation loss: not more than its patience (4), so no fall.
  EXPECT_TRUE(std::isnan(joint.recent_fall));
  EXPECT_DOUBLE_EQ(joint.final_lr, 0.00025);
  // Within 0.2 % of 0.3 first at epoch 2; epochs 3 and 5 have a validation loss after it (4 has none).
  EXPECT_EQ(joint.epochs_near_best, 2);
}

TEST(StageEndsTest, WithoutSpecTheCapIsUnknown) {
  auto run = LoadRun(MakeRun("stage_ends_no_spec", /*with_spec=*/false));
  ASSERT_TRUE(run.ok()) << run.status();
  auto ends = RepresentationStageEnds(*run);
  ASSERT_TRUE(ends.ok()) << ends.status();
  // train/spec.h's defaults.
  EXPECT_EQ((*ends)[0].epoch_cap, 0);
  EXPECT_EQ((*ends)[0].patience, 12);
  EXPECT_DOUBLE_EQ((*ends)[0].min_improvement, 0.0);
  EXPECT_TRUE(std::isnan((*ends)[0].recent_fall));  // 12 epochs, not more than 12
}

TEST(StageEndsTest, ADqnRunHasNoStagesOfItsOwn) {
  RunRecord run;
  run.dir = "/runs/dqn";
  run.result = nlohmann::json::parse(R"({"status": "finished", "metrics": {"mean_eval_reward": 3.5}})");
  auto ends = RepresentationStageEnds(run);
  ASSERT_TRUE(ends.ok()) << ends.status();
  EXPECT_TRUE(ends->empty());
}

TEST(StageEndsTest, AStageWithoutMetricsRowsIsAnErrorNamingIt) {
  RunRecord run;
  run.dir = "/runs/x";
  run.result = nlohmann::json::parse(
      R"({"stages": [{"name": "vae", "kind": "wm_vae", "epochs_run": 3, "best_epoch": 1}]})");
  auto ends = RepresentationStageEnds(run);
  ASSERT_FALSE(ends.ok());
  EXPECT_EQ(ends.status().message(), "/runs/x/metrics.csv: no rows for stage 'vae'");
  run.result = nlohmann::json::parse(R"({"stages": {"name": "vae"}})");
  ends = RepresentationStageEnds(run);
  ASSERT_FALSE(ends.ok());
  EXPECT_EQ(ends.status().message(), "/runs/x/result.json: 'stages' is not a list");
  run.result = nlohmann::json::parse(R"({"stages": [{"name": "vae", "kind": "wm_vae", "best_epoch": 1}]})");
  ends = RepresentationStageEnds(run);
  ASSERT_FALSE(ends.ok());
  EXPECT_EQ(ends.status().message(), "/runs/x/result.json: stage 'vae': epochs_run is not a number");
}

TEST(StageEndsTest, MarkdownListsEveryStageAndSummarisesTheCapped) {
  StageEnd capped{"ae", "ae_pretrain", 150, 150, false, 148, 0.1264, 6, 0.002, 0.0086, 3.125e-05, 1};
  StageEnd patient{"joint", "carnet_joint", 71, 80, true, 65, 0.168, 6, 0.002, 0.0001, 3.9e-06, 9};
  const std::string md = StageEndsMarkdown({{"CARNet (latent size = 128)", 0, {capped, patient}}});
  EXPECT_NE(md.find("## Representation stages: plateau or cap"), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 2 representation stages stopped on their patience; 1 reached their epoch cap, their best "
                    "validation loss still falling by 0.86% to 0.86% over their last patience_es epochs. Of their 221 epochs, 10 "
                    "(4.5%) came after the stage's validation loss was within 0.2% of its final best."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| CARNet (latent size = 128) | s0 | ae | 150 / 150 | **cap** | 148 | 0.1264 | 0.86% in 6 | "
                    "3.1e-05 | 1 |"),
            std::string::npos)
      << md;
  // A stage that stopped on its patience shows no fall.
  EXPECT_NE(md.find("| CARNet (latent size = 128) | s0 | joint | 71 / 80 | patience | 65 | 0.1680 | - | 3.9e-06 | 9 |"),
            std::string::npos)
      << md;
  EXPECT_NE(StageEndsMarkdown({{"m", 0, {patient}}}).find("All 1 representation stages stopped on their patience."),
            std::string::npos);
  // Early stopping off (patience_es 1000 for 80 epochs): its last epoch is the plan, not a cap.
  StageEnd fixed{"joint", "carnet_joint", 80, 80, false, 79, 0.1577, 1000, 0, std::nan(""), 0.001, 1};
  EXPECT_TRUE(fixed.FixedSchedule());
  EXPECT_FALSE(capped.FixedSchedule());
  const std::string with_fixed = StageEndsMarkdown({{"GRU", 0, {patient, fixed}}, {"LSTM", 0, {capped}}});
  EXPECT_NE(with_fixed.find("1 of 3 representation stages stopped on their patience; 1 ran all their epochs, their "
                            "patience_es at least as many (early stopping could not fire); 1 reached their epoch cap, "
                            "their best validation loss still falling by 0.86% to 0.86%"),
            std::string::npos)
      << with_fixed;
  EXPECT_NE(with_fixed.find("| GRU | s0 | joint | 80 / 80 | all epochs | 79 | 0.1577 | - | 0.001 | 1 |"),
            std::string::npos)
      << with_fixed;
  EXPECT_EQ(StageEndsMarkdown({{"m", 0, {}}}), "");
}

}  // namespace
}  // namespace carnet::reports
