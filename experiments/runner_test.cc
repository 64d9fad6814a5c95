#include "experiments/runner.h"

#include <cstdlib>

#include "core/atomic_file.h"
#include "gtest/gtest.h"

namespace carnet::experiments {
namespace {

std::string Tmp(const std::string& name) { return std::string(std::getenv("TEST_TMPDIR")) + "/" + name; }

TEST(RunnerTest, StateOfTellsNewInterruptedAndFinishedApart) {
  const std::string out = Tmp("state");
  PlannedRun run;
  run.dir = "runs/a/s0-12345678";
  EXPECT_EQ(StateOf(out, run), RunState::kNew);
  ASSERT_TRUE(MakeDirs(out + "/" + run.dir).ok());
  ASSERT_TRUE(WriteFileAtomically(out + "/" + run.dir + "/run_spec.json", "{}").ok());
  EXPECT_EQ(StateOf(out, run), RunState::kInterrupted);
  // outcome.json alone is not enough: the run directory must say finished.
  ASSERT_TRUE(WriteFileAtomically(out + "/" + run.dir + "/outcome.json", R"({"run_dir": "runs/a/s0-12345678/r-1"})").ok());
  EXPECT_EQ(StateOf(out, run), RunState::kInterrupted);
  ASSERT_TRUE(MakeDirs(out + "/" + run.dir + "/r-1").ok());
  ASSERT_TRUE(WriteFileAtomically(out + "/" + run.dir + "/r-1/result.json", R"({"status": "finished"})").ok());
  EXPECT_EQ(StateOf(out, run), RunState::kFinished);
  EXPECT_STREQ(RunStateName(RunState::kInterrupted), "interrupted");
}

TEST(RunnerTest, DatasetCommandPassesTheRecipeAsFlagsInKeyOrder) {
  DatasetPlan d;
  d.args = Json::parse(R"({"width": 64, "town": "town01", "cameras": ["front", "left"], "rgb": false, "speed": 0.5})");
  EXPECT_EQ(DatasetCommand("/bin/record", d, "/data/x.building"),
            (std::vector<std::string>{"/bin/record", "--out=/data/x.building", "--cameras=front,left", "--rgb=false",
                                      "--speed=0.5", "--town=town01", "--width=64"}));
}

TEST(RunnerTest, MissingToolsAndDatasetsAreClearErrors) {
  Plan plan;
  DatasetPlan d;
  d.name = "sim";
  d.tool = "simulator";
  d.dir = Tmp("data/simulator-00");
  plan.datasets.push_back(d);
  RunnerOptions options;
  options.out_dir = Tmp("out");
  absl::Status s = BuildDatasets(plan, options);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("dataset 'sim' needs data tool 'simulator' (//envs:record)"), std::string::npos) << s;
  // An existing manifest means the recipe is built: nothing to do, no tool needed.
  ASSERT_TRUE(MakeDirs(d.dir).ok());
  ASSERT_TRUE(WriteFileAtomically(d.dir + "/manifest.json", "{}").ok());
  EXPECT_TRUE(BuildDatasets(plan, options).ok());
  plan.datasets[0].external = true;
  plan.datasets[0].dir = Tmp("not_a_dataset");
  EXPECT_EQ(BuildDatasets(plan, options).code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace carnet::experiments
