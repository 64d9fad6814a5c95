#include "experiments/runner.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::experiments {
namespace {


TEST(RunnerTest, TheEtaCostsEachRunWhatItsKindTook) {
  EXPECT_TRUE(std::isnan(EstimateSecondsLeft({"x|a"}, {}, {}, 2)));  // nothing finished yet: no estimate
  const std::map<std::string, std::vector<double>> finished = {{"x|a", {100, 200}}, {"x|dqn", {1500}}};
  // Pending: two x|a (150 each), one x|dqn (1500), one variant not seen yet (all runs' mean, 1800 / 3 = 600);
  // running: an x|dqn 1000 s in (500 left) and an x|a past its kind's mean (0 left). Over 2 slots.
  EXPECT_DOUBLE_EQ(EstimateSecondsLeft({"x|a", "x|a", "x|dqn", "y|b"}, {{"x|dqn", 1000}, {"x|a", 400}}, finished, 2),
                   (150 + 150 + 1500 + 600 + 500 + 0) / 2.0);
  EXPECT_DOUBLE_EQ(EstimateSecondsLeft({}, {}, finished, 1), 0);
  // A kind not finished in its experiment costs what its variant took in the others:
  // y|a is x|a's 150, y|dqn x|dqn's 1500; z|c, a variant not seen anywhere, the mean of all (600).
  EXPECT_DOUBLE_EQ(EstimateSecondsLeft({"y|a", "y|dqn", "z|c"}, {}, finished, 1), 150 + 1500 + 600);
  // Runs that trained nothing (0 s) are their kind's cost but no fallback's: b, a variant whose only
  // finished run reused every stage, and w|d, one not seen, cost the trained runs' mean (1800 / 3).
  std::map<std::string, std::vector<double>> reused = finished;
  reused["x|b"] = {0};
  reused["x|c"] = {0, 0};
  EXPECT_DOUBLE_EQ(EstimateSecondsLeft({"x|c", "y|b", "w|d"}, {}, reused, 1), 0 + 600 + 600);
  EXPECT_TRUE(std::isnan(EstimateSecondsLeft({"y|c"}, {}, {{"x|c", {0, 0}}}, 1)));  // only reused runs: no estimate
  EXPECT_DOUBLE_EQ(EstimateSecondsLeft({"x|c"}, {}, {{"x|c", {0, 0}}}, 1), 0);
  EXPECT_EQ(VariantOfKind("/out/imitation_real|carnet256"), "carnet256");
  EXPECT_EQ(VariantOfKind("carnet256"), "carnet256");
}

TEST(RunnerTest, StateOfTellsNewInterruptedAndFinishedApart) {
  const std::string out = TestTempDir("state");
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
  d.dir = TestTempDir("data/simulator-00");
  plan.datasets.push_back(d);
  RunnerOptions options;
  options.out_dir = TestTempDir("out");
  absl::Status s = BuildDatasets(plan, options);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("dataset 'sim' needs data tool 'simulator' (//envs:record)"), std::string::npos) << s;
  // An existing manifest means the recipe is built: nothing to do, no tool needed.
  ASSERT_TRUE(MakeDirs(d.dir).ok());
  ASSERT_TRUE(WriteFileAtomically(d.dir + "/manifest.json", "{}").ok());
  EXPECT_TRUE(BuildDatasets(plan, options).ok());
  plan.datasets[0].external = true;
  plan.datasets[0].dir = TestTempDir("not_a_dataset");
  EXPECT_EQ(BuildDatasets(plan, options).code(), absl::StatusCode::kNotFound);
}

// Writes an executable shell script.
void Script(const std::string& path, const std::string& body) {
  ASSERT_TRUE(WriteFileAtomically(path, "#!/bin/sh\n" + body).ok());
  ASSERT_EQ(chmod(path.c_str(), 0755), 0);
}

TEST(RunnerTest, ADqnStepRunsOnTheFinishedTrainingRunAndItsDirectoryIsTheOutcome) {
  const std::string out = TestTempDir("dqn_step");
  ASSERT_TRUE(MakeDirs(out).ok());
  // Stand-ins for //train:run and //rl:train_dqn with their command lines.
  Script(out + "/train", R"(for a; do case $a in --out=*) o=${a#--out=};; esac; done
mkdir -p $o/r && echo '{"status": "finished"}' > $o/r/result.json && echo "finished: $o/r"
)");
  Script(out + "/dqn", R"(for a; do case $a in --out=*) o=${a#--out=};; esac; done
mkdir -p $o && echo "$@" > $o/args.txt && echo '{"status": "finished"}' > $o/result.json
)");
  Plan plan;
  PlannedRun plain, with_dqn;
  plain.variant = "a";
  plain.dir = "runs/a/s0-00000000";
  with_dqn.variant = "b";
  with_dqn.dir = "runs/b/s0-11111111";
  with_dqn.dqn = Json::parse(R"({"stage": "imitation", "config": {"seed": 5, "total_steps": 3}})");
  plan.runs = {plain, with_dqn};
  RunnerOptions options;
  options.out_dir = out;
  options.jobs = 2;
  options.train_binary = out + "/train";
  options.dqn_binary = out + "/missing";
  EXPECT_EQ(ExecuteRuns(plan, options).status().code(), absl::StatusCode::kFailedPrecondition);

  options.dqn_binary = out + "/dqn";
  options.sittings_log = out + "/sittings.jsonl";
  auto summary = ExecuteRuns(plan, options);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->trained, 2);
  EXPECT_TRUE(summary->failures.empty()) << summary->failures[0];
  // The sitting's time: its processes' seconds (three: two trainings, one
  // DQN step) within jobs x wall time, the longest run the DQN one.
  EXPECT_GT(summary->job_seconds, 0.0);
  EXPECT_LE(summary->job_seconds, summary->wall_seconds * 2 + 1e-6);
  EXPECT_GT(summary->Utilisation(), 0.0);
  EXPECT_LE(summary->longest_run_seconds, summary->wall_seconds);
  EXPECT_EQ(summary->longest_run.empty(), false);
  const Json sitting = Json::parse(*ReadFile(out + "/sittings.jsonl"));
  EXPECT_EQ(sitting.at("ended"), true);
  EXPECT_EQ(sitting.at("jobs"), 2);
  EXPECT_EQ(sitting.at("trained"), 2);
  EXPECT_DOUBLE_EQ(sitting.at("job_seconds").get<double>(), summary->job_seconds);
  EXPECT_NE(summary->DescribeTime().find("job-hours in"), std::string::npos) << summary->DescribeTime();
  const std::string dir = out + "/" + with_dqn.dir;
  EXPECT_EQ(Json::parse(*ReadFile(dir + "/outcome.json")),
            Json::parse(R"({"run_dir": "runs/b/s0-11111111/dqn", "train_run_dir": "runs/b/s0-11111111/r"})"));
  EXPECT_EQ(Json::parse(*ReadFile(dir + "/dqn_config.json")), with_dqn.dqn["config"]);
  EXPECT_EQ(*ReadFile(dir + "/dqn/args.txt"), "--run_dir=" + dir + "/r --stage=imitation --config=" + dir +
                                                 "/dqn_config.json --out=" + dir + "/dqn\n");
  EXPECT_EQ(Json::parse(*ReadFile(out + "/" + plain.dir + "/outcome.json")),
            Json::parse(R"({"run_dir": "runs/a/s0-00000000/r"})"));
  EXPECT_EQ(StateOf(out, with_dqn), RunState::kFinished);
  auto again = ExecuteRuns(plan, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->reused, 2);
  EXPECT_EQ(again->trained, 0);
}

// A sitting killed outright (SIGKILL, the machine taken away) writes no
// final record: its line is rewritten while it runs, so its time so far
// stays. The stand-in training copies the record it sees mid-run.
TEST(RunnerTest, ASittingsRecordIsKeptUpToDateWhileItRuns) {
  const std::string out = TestTempDir("sitting_record");
  ASSERT_TRUE(MakeDirs(out).ok());
  ASSERT_TRUE(WriteFileAtomically(out + "/sittings.jsonl", "{\"label\": \"an earlier sitting\"}\n").ok());
  Script(out + "/train", absl::StrCat(R"(for a; do case $a in --out=*) o=${a#--out=};; esac; done
sleep 1.5 && cp )", out, R"(/sittings.jsonl $o.seen
mkdir -p $o/r && echo '{"status": "finished"}' > $o/r/result.json && echo "finished: $o/r"
)"));
  Plan plan;
  PlannedRun run;
  run.variant = "a";
  run.dir = "runs/a/s0-00000000";
  plan.runs = {run};
  RunnerOptions options;
  options.out_dir = out;
  options.train_binary = out + "/train";
  options.sittings_log = out + "/sittings.jsonl";
  options.sitting_record_interval_s = 0.4;
  ASSERT_TRUE(ExecuteRuns(plan, options).ok());
  auto seen = ReadFile(out + "/" + run.dir + ".seen");
  ASSERT_TRUE(seen.ok()) << seen.status();
  const std::vector<std::string> mid = absl::StrSplit(*seen, '\n', absl::SkipEmpty());
  ASSERT_EQ(mid.size(), 2u) << *seen;  // the earlier sitting's line, then this one's so far
  EXPECT_EQ(Json::parse(mid[0]).at("label"), "an earlier sitting");
  const Json so_far = Json::parse(mid[1]);
  EXPECT_EQ(so_far.at("ended"), false);
  EXPECT_EQ(so_far.at("trained"), 0);
  // The running training's seconds are counted: at least the 0.4 s before the first record.
  EXPECT_GE(so_far.at("job_seconds").get<double>(), 0.4);
  EXPECT_LE(so_far.at("job_seconds").get<double>(), so_far.at("wall_seconds").get<double>() + 1e-6);
  // Once the sitting ends, its line is replaced by the final one.
  const std::vector<std::string> after = absl::StrSplit(*ReadFile(out + "/sittings.jsonl"), '\n', absl::SkipEmpty());
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(Json::parse(after[1]).at("ended"), true);
  EXPECT_EQ(Json::parse(after[1]).at("trained"), 1);
}

// A run can train for an hour between two finished runs: meanwhile the
// progress line names each running run with the head of its log's last line.
TEST(RunnerTest, TheProgressLineShowsWhatTheRunningRunsAreDoing) {
  const std::string out = TestTempDir("progress");
  ASSERT_TRUE(MakeDirs(out).ok());
  Script(out + "/train", R"(for a; do case $a in --out=*) o=${a#--out=};; esac; done
echo "ae epoch 1/3 30/30 2.0 batch/s, took 0:00:01 | train 0.5, val 0.6"
sleep 2
mkdir -p $o/r && echo '{"status": "finished"}' > $o/r/result.json && echo "finished: $o/r"
)");
  Plan plan;
  PlannedRun run;
  run.variant = "a";
  run.dir = "runs/a/s0-00000000";
  plan.experiment = "e";
  plan.profile = "smoke";
  plan.runs = {run};
  RunnerOptions options;
  options.out_dir = out;
  options.train_binary = out + "/train";
  options.progress_interval_s = 0.3;
  testing::internal::CaptureStderr();
  auto summary = ExecuteRuns(plan, options);
  const std::string log = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->trained, 1);
  // One job running alone: the slot is busy all the time (100%, or 99% for
  // the moment between the pool's start and the job's).
  EXPECT_NE(log.find("e/smoke runs 0/1 0.0 runs/s, ETA ? | 0 failed | utilisation "), std::string::npos) << log;
  EXPECT_NE(log.find("% | running: a/s0-00000000 ae epoch 1/3 30/30 2.0 batch/s\n"), std::string::npos) << log;
  EXPECT_NE(log.find("e/smoke runs 1/1"), std::string::npos) << log;

  // A pool of two experiments (the suite) names each running run by its
  // experiment's directory too, whatever options.out_dir is (ignored there).
  Plan other = plan;
  other.experiment = "f";
  const PlannedRun& run_e = plan.runs[0];
  const PlannedRun& run_f = other.runs[0];
  RunnerOptions pool = options;
  pool.out_dir = "";
  pool.jobs = 2;
  testing::internal::CaptureStderr();
  auto both = ExecuteWork({{&run_e, out + "/exp_e"}, {&run_f, out + "/exp_f/"}}, pool, "suite/smoke");
  const std::string pool_log = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(both.ok()) << both.status();
  EXPECT_EQ(both->trained, 2);
  EXPECT_NE(pool_log.find(" exp_e/a/s0-00000000 ae epoch 1/3"), std::string::npos) << pool_log;
  EXPECT_NE(pool_log.find(" exp_f/a/s0-00000000 ae epoch 1/3"), std::string::npos) << pool_log;
}

}  // namespace
}  // namespace carnet::experiments
