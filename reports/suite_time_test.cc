#include "reports/suite_time.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

void Write(const std::string& path, const std::string& text) {
  ASSERT_TRUE(MakeDirs(path.substr(0, path.rfind('/'))).ok());
  ASSERT_TRUE(WriteFileAtomically(path, text).ok());
}

std::string Record(const std::string& experiment, const std::string& runs) {
  return absl::StrCat(R"({"experiment": ")", experiment, R"(", "title": "t", "profile": "cpu", "context": "c",
      "variants": [{"id": "a", "model": "A"}], "runs": )", runs, R"(, "tables": [], "figures": []})");
}

// A finished training run whose run.json has `run_json`.
void FinishedRun(const std::string& out, const std::string& planned, const std::string& run_json) {
  const std::string run = planned + "/r";
  Write(absl::StrCat(out, "/", planned, "/outcome.json"), absl::StrCat(R"({"run_dir": ")", run, R"("})"));
  Write(absl::StrCat(out, "/", run, "/result.json"), R"({"status": "finished"})");
  Write(absl::StrCat(out, "/", run, "/run.json"), run_json);
}

// Two experiments sharing an autoencoder stage (key k1, trained by x's run),
// a DQN run, an unfinished run and two sittings, one of them killed.
std::string MakeTree() {
  const std::string tree = TestTempDir("suite_time");
  const std::string x = tree + "/x", y = tree + "/y";
  Write(x + "/experiment.json", Record("x", R"([{"variant": "a", "seed": 1, "dir": "runs/a/s0"},
                                               {"variant": "a", "seed": 2, "dir": "runs/a/s1"}])"));
  // Trained the shared ae (3600 s of epochs, its last sitting 1800 s wall: an
  // earlier sitting did the rest) and its own imitation (100 s of epochs, 120 s
  // wall with its test pass).
  FinishedRun(x, "runs/a/s0", R"({"shared_stages": {"ae": {"key": "k1", "trained": true}},
      "stage_times": {
        "ae": {"epoch_seconds": 3600, "last_sitting_wall_seconds": 1800, "last_sitting_cpu_seconds": 900,
               "load_average_start": 4.0},
        "imitation": {"epoch_seconds": 100, "last_sitting_wall_seconds": 120, "last_sitting_cpu_seconds": 120,
                      "load_average_start": 2.0}}})");
  // Its epochs: ae's first holds 15 s of set-up; a row of an older build without step_seconds is left out.
  Write(x + "/runs/a/s0/r/metrics.jsonl",
        R"({"stage": "ae", "epoch": 1, "epoch_seconds": 30, "step_seconds": 10, "eval_seconds": 5}
{"stage": "ae", "epoch": 2, "epoch_seconds": 11, "step_seconds": 9, "eval_seconds": 1}
{"stage": "ae", "epoch": 3, "epoch_seconds": 99}
{"stage": "imitation", "epoch": 1, "epoch_seconds": 8, "step_seconds": 1, "eval_seconds": 1}
{"stage": "imitation", "epoch": 2, "epoch_seconds": 2.2, "step_seconds": 1, "eval_seconds": 1}
{"stage": "imitation", "epoch": 3, "epoch_seconds": 2.2, "step_seconds": 1, "eval_seconds": 1}
)");
  // runs/a/s1 never finished: not counted.
  Write(x + "/runs/a/s1/run_spec.json", "{}");
  Write(y + "/experiment.json", Record("y", R"([{"variant": "a", "seed": 1, "dir": "runs/a/s0"}])"));
  // A DQN run on a backbone run that reused the shared ae and trained a joint stage.
  const std::string planned = "runs/a/s0";
  Write(absl::StrCat(y, "/", planned, "/outcome.json"),
        R"({"run_dir": "runs/a/s0/dqn", "train_run_dir": "runs/a/s0/r"})");
  Write(y + "/runs/a/s0/dqn/result.json", R"({"status": "finished"})");
  Write(y + "/runs/a/s0/dqn/run.json", R"({"dqn_speed": {"seconds": 1800, "cpu_seconds": 1500, "steps": 500000}})");
  Write(y + "/runs/a/s0/r/result.json", R"({"status": "finished"})");
  Write(y + "/runs/a/s0/r/run.json", R"({"shared_stages": {"ae": {"key": "k1", "trained": false}},
      "stage_times": {
        "ae": {"epoch_seconds": 3600, "last_sitting_wall_seconds": 1800, "last_sitting_cpu_seconds": 900},
        "joint": {"epoch_seconds": 700, "last_sitting_wall_seconds": 720, "last_sitting_cpu_seconds": 360,
                  "load_average_start": 3.0}}})");
  // The reused ae's rows are x's epochs, not y's.
  Write(y + "/runs/a/s0/r/metrics.jsonl",
        R"({"stage": "ae", "epoch": 1, "epoch_seconds": 30, "step_seconds": 10, "eval_seconds": 5}
{"stage": "joint", "epoch": 1, "epoch_seconds": 12, "step_seconds": 10, "eval_seconds": 2}
{"stage": "joint", "epoch": 2, "epoch_seconds": 12, "step_seconds": 10, "eval_seconds": 1}
)");
  Write(tree + "/sittings.jsonl",
        R"({"label": "s", "jobs": 2, "wall_seconds": 3600, "job_seconds": 5400, "ended": true}
{"label": "s", "jobs": 2, "wall_seconds": 1800, "job_seconds": 1800, "ended": false}
)");
  return tree;
}

TEST(SuiteTimeTest, CountsEachStageWhereItWasTrainedAndTheDqnSteps) {
  auto time = ReadSuiteTime(MakeTree());
  ASSERT_TRUE(time.ok()) << time.status();
  ASSERT_EQ(time->experiments.size(), 2u);
  const ExperimentTime& x = time->experiments[0];
  EXPECT_EQ(x.experiment, "x");
  EXPECT_EQ(x.runs, 1);
  EXPECT_EQ(x.stages_trained, 2);
  EXPECT_DOUBLE_EQ(x.stage_seconds, 3600 + 120);  // the epochs' 3600 > 1800 wall; 120 wall > 100 epochs
  EXPECT_DOUBLE_EQ(x.stage_wall_seconds, 1800 + 120);
  EXPECT_DOUBLE_EQ(x.stage_cpu_seconds, 900 + 120);
  EXPECT_EQ(x.dqn_runs, 0);
  const ExperimentTime& y = time->experiments[1];
  EXPECT_EQ(y.runs, 1);
  EXPECT_EQ(y.stages_trained, 1);  // the joint stage; the ae was x's
  EXPECT_DOUBLE_EQ(y.stage_seconds, 720);
  EXPECT_EQ(y.dqn_runs, 1);
  EXPECT_DOUBLE_EQ(y.dqn_seconds, 1800);
  EXPECT_DOUBLE_EQ(y.dqn_cpu_seconds, 1500);
  EXPECT_EQ(time->sittings.sittings, 2);
  EXPECT_EQ(time->sittings.killed, 1);
  EXPECT_DOUBLE_EQ(time->sittings.wall_seconds, 5400);
  EXPECT_DOUBLE_EQ(time->sittings.job_seconds, 7200);
  EXPECT_EQ(time->sittings.jobs, 2);
  ASSERT_EQ(time->overhead.size(), 3u);
  EXPECT_EQ(time->overhead[0].stage, "ae");
  EXPECT_EQ(time->overhead[0].stages, 1);
  EXPECT_EQ(time->overhead[0].epochs, 2);
  EXPECT_DOUBLE_EQ(time->overhead[0].epoch_seconds, 41);
  EXPECT_DOUBLE_EQ(time->overhead[0].work_seconds, 25);
  EXPECT_DOUBLE_EQ(time->overhead[0].later_epoch_seconds, 11);
  EXPECT_DOUBLE_EQ(time->overhead[0].later_work_seconds, 10);
  EXPECT_EQ(time->overhead[1].stage, "imitation");
  EXPECT_EQ(time->overhead[2].stage, "joint");
  EXPECT_EQ(time->overhead[2].epochs, 2);

  const std::string md = SuiteTimeMarkdown(*time);
  // x: 3720 s = 1.03 h; CPU / wall (900 + 120) / (1800 + 120) = 0.53; median load of 4 and 2 = 3.0.
  EXPECT_NE(md.find("| x | 1 | 2 | 1.03 | 0 | 0.00 | 0.53 | 3.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| y | 1 | 1 | 0.20 | 1 | 0.50 | 0.50 | 3.0 |"), std::string::npos) << md;
  // All: 3720 + 720 s of stages, (1020 + 360) / (1920 + 720) = 0.52, median load of 4, 2, 3 = 3.0.
  EXPECT_NE(md.find("| all | 2 | 3 | 1.23 | 1 | 0.50 | 0.52 | 3.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1.73 job-hours in all (stages 1.23, DQN 0.50)."), std::string::npos) << md;
  // 7200 / (5400 x 2) = 67%.
  EXPECT_NE(md.find("The runner recorded 2 sittings (sittings.jsonl): 1.50 h of wall time, 2.00 job-hours on 2 "
                    "slots, utilisation 67%; 1 of them ended without a final record"),
            std::string::npos)
      << md;
  // ae 41 / 25 and 11 / 10; imitation 12.4 / 6 and 4.4 / 4; joint 24 / 23 and 12 / 11.
  EXPECT_NE(md.find("| ae | 1 | 2 | 1.64 | 1.10 |\n| imitation | 1 | 3 | 2.07 | 1.10 |\n| joint | 1 | 2 | 1.04 | 1.09 |"),
            std::string::npos)
      << md;
}

TEST(SuiteTimeTest, OneFinishedRunsJobSeconds) {
  const std::string tree = MakeTree();
  // x's run: its ae (3600 s of epochs) and imitation (120 s wall); y's: its joint (720 s) and DQN step (1800 s).
  EXPECT_DOUBLE_EQ(*FinishedRunJobSeconds(tree + "/x", "runs/a/s0"), 3720);
  EXPECT_DOUBLE_EQ(*FinishedRunJobSeconds(tree + "/y", "runs/a/s0"), 2520);
  EXPECT_EQ(FinishedRunJobSeconds(tree + "/x", "runs/a/s1").status().code(), absl::StatusCode::kNotFound);
}

TEST(SuiteTimeTest, DamagedRecordsAreErrorsNamingTheFileAndField) {
  const std::string tree = MakeTree();
  Write(tree + "/x/runs/a/s0/r/run.json", R"({"stage_times": {"ae": {"epoch_seconds": "long"}}})");
  auto time = ReadSuiteTime(tree);
  ASSERT_FALSE(time.ok());
  EXPECT_EQ(time.status().message(), tree + "/x/runs/a/s0/r/run.json: stage_times.ae: 'epoch_seconds' is not a number");
  const std::string other = MakeTree();
  Write(other + "/sittings.jsonl", "{\"jobs\": 2, \"wall_seconds\": 1, \"job_seconds\": 1}\nnot json\n");
  time = ReadSuiteTime(other);
  ASSERT_FALSE(time.ok());
  EXPECT_EQ(time.status().message(), other + "/sittings.jsonl: line 2 is not a JSON object");
  const std::string third = MakeTree();
  Write(third + "/y/runs/a/s0/r/metrics.jsonl", "{\"stage\": \"joint\", \"step_seconds\": 1, \"epoch\": 1}\n");
  time = ReadSuiteTime(third);
  ASSERT_FALSE(time.ok());
  EXPECT_EQ(time.status().message(), third + "/y/runs/a/s0/r/metrics.jsonl: line 1: 'epoch_seconds' is not a number");
}

}  // namespace
}  // namespace carnet::reports
