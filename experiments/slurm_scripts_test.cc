#include "experiments/slurm_scripts.h"

#include <map>
#include <string>

#include "gtest/gtest.h"

namespace carnet::experiments {
namespace {

SlurmSubmission Submission() {
  SlurmSubmission s;
  s.name = "carnet-rl_reward-smoke";
  s.out_dir = "/shared/out";
  s.slurm_dir = "/shared/out/slurm";
  s.bin_dir = "/shared/out/slurm/bin/0123456789abcdef";
  s.runner_args = {"--spec=/shared/out/slurm/spec.json", "--profile=smoke", "--out=/shared/out"};
  s.datasets = {"sim", "real"};
  s.train = {0, 1, 2, 5};
  s.dqn = {0, 1, 2, 5};
  return s;
}

std::map<std::string, std::string> ByName(const std::vector<SlurmFile>& files) {
  std::map<std::string, std::string> m;
  for (const SlurmFile& f : files) m[f.name] = f.text;
  return m;
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(SlurmScriptsTest, ArraySpecJoinsRunsIntoRangesAndAddsTheThrottle) {
  EXPECT_EQ(ArraySpec({0, 1, 2, 5, 7, 8}, 0), "0-2,5,7-8");
  EXPECT_EQ(ArraySpec({3}, 2), "3%2");
  EXPECT_EQ(ArraySpec({0, 1, 2, 3}, 4), "0-3%4");
}

TEST(SlurmScriptsTest, OneJobPerDatasetTheArraysAndRenderWithTheirDependencies) {
  SlurmOptions options;
  options.throttle = 2;
  const std::vector<SlurmFile> files = SlurmScripts(Submission(), options);
  ASSERT_EQ(files.back().name, "submit.sh");  // written last, submits the others
  auto f = ByName(files);
  ASSERT_EQ(f.size(), 6u);
  const std::string& submit = f["submit.sh"];
  EXPECT_TRUE(Has(submit, "submit dataset_sim\n")) << submit;
  EXPECT_TRUE(Has(submit, "submit dataset_real\n")) << submit;
  EXPECT_TRUE(Has(submit, "submit train --dependency=afterok:$dataset_sim:$dataset_real\n")) << submit;
  EXPECT_TRUE(Has(submit, "submit dqn --dependency=aftercorr:$train\n")) << submit;
  EXPECT_TRUE(Has(submit, "submit render --dependency=afterany:$dataset_sim:$dataset_real:$train:$dqn\n")) << submit;
  // The order of submission is the order of dependency.
  EXPECT_LT(submit.find("submit dataset_real"), submit.find("submit train"));
  EXPECT_LT(submit.find("submit train"), submit.find("submit dqn"));
  EXPECT_LT(submit.find("submit dqn"), submit.find("submit render"));

  const std::string& train = f["train.sbatch"];
  EXPECT_TRUE(Has(train, "#SBATCH --array=0-2,5%2\n")) << train;
  EXPECT_TRUE(Has(train, "\"${runner[@]}\" --task=train:\"$SLURM_ARRAY_TASK_ID\" &")) << train;
  EXPECT_TRUE(Has(f["dqn.sbatch"], "#SBATCH --array=0-2,5%2\n"));
  EXPECT_TRUE(Has(f["dqn.sbatch"], "--task=dqn:\"$SLURM_ARRAY_TASK_ID\""));
  EXPECT_TRUE(Has(f["dataset_sim.sbatch"], "exec \"${runner[@]}\" --task=dataset:sim\n"));
  EXPECT_TRUE(Has(f["render.sbatch"], "exec \"${runner[@]}\" --task=render\n"));
  // Every job runs the staged runner from the staged tree.
  for (const auto& [name, text] : f) {
    if (name == "submit.sh") continue;
    EXPECT_TRUE(Has(text, "#SBATCH --chdir=/shared/out/slurm/bin/0123456789abcdef\n")) << name;
    EXPECT_TRUE(Has(text, "runner=(/shared/out/slurm/bin/0123456789abcdef/experiments/runner "
                          "--spec=/shared/out/slurm/spec.json --profile=smoke --out=/shared/out)\n"))
        << name;
    EXPECT_TRUE(Has(text, "#SBATCH --job-name=carnet-rl_reward-smoke-")) << name;
  }
}

TEST(SlurmScriptsTest, TrainingAndDqnRequeueOnTheirExitAndGetTheSignalBeforeTheLimit) {
  SlurmOptions options;
  options.time = "04:00:00";
  options.signal_seconds = 300;
  auto f = ByName(SlurmScripts(Submission(), options));
  for (const char* name : {"train.sbatch", "dqn.sbatch"}) {
    const std::string& text = f[name];
    EXPECT_TRUE(Has(text, "#SBATCH --requeue\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --signal=B:USR1@300\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --time=04:00:00\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --kill-on-invalid-dep=yes\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --open-mode=append\n")) << name;
    EXPECT_TRUE(Has(text, "trap 'kill -TERM \"$child\" 2>/dev/null' TERM USR1\n")) << name;
    EXPECT_TRUE(Has(text, "if [ \"$rc\" -eq 75 ]; then")) << name;
    EXPECT_TRUE(Has(text, "scontrol requeue \"$task\"")) << name;
    EXPECT_TRUE(Has(text, "grep -q 'JobState=RUNNING'")) << name;  // not after scancel
    EXPECT_TRUE(Has(text, "#SBATCH --output=/shared/out/slurm/logs/")) << name;
    EXPECT_TRUE(Has(text, "_%a.log\n")) << name;  // one log per task, across requeues
  }
  EXPECT_TRUE(Has(f["dataset_sim.sbatch"], "#SBATCH --requeue\n"));
  EXPECT_TRUE(Has(f["render.sbatch"], "#SBATCH --no-requeue\n"));
  EXPECT_FALSE(Has(f["render.sbatch"], "--signal"));
  EXPECT_FALSE(Has(f["train.sbatch"], "%2"));  // no throttle asked
}

TEST(SlurmScriptsTest, ResourcesGoWhereTheyBelong) {
  SlurmOptions options;
  options.partition = "gpu";
  options.cpus_per_task = 8;
  options.mem = "32G";
  options.gres = "gpu:1";
  options.account = "lab";
  options.extra = {"--qos=long", "--constraint=a100"};
  auto f = ByName(SlurmScripts(Submission(), options));
  for (const auto& [name, text] : f) {
    if (name == "submit.sh") continue;
    EXPECT_TRUE(Has(text, "#SBATCH --partition=gpu\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --cpus-per-task=8\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --mem=32G\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --account=lab\n")) << name;
    EXPECT_TRUE(Has(text, "#SBATCH --qos=long\n#SBATCH --constraint=a100\n")) << name;
    // The GPU is for training and DQN, not for building data or rendering.
    const bool gpu = name == "train.sbatch" || name == "dqn.sbatch";
    EXPECT_EQ(Has(text, "#SBATCH --gres=gpu:1\n"), gpu) << name;
  }
  // Defaults for a one-node cluster: no partition, time, memory or gres asked.
  auto plain = ByName(SlurmScripts(Submission(), SlurmOptions()));
  for (const char* option : {"--partition", "--time", "--mem", "--gres", "--account"}) {
    EXPECT_FALSE(Has(plain["train.sbatch"], option)) << option;
  }
}

TEST(SlurmScriptsTest, WithoutDatasetsOrDqnThoseJobsAndDependenciesAreLeftOut) {
  SlurmSubmission s = Submission();
  s.datasets.clear();
  s.dqn.clear();
  auto f = ByName(SlurmScripts(s, SlurmOptions()));
  EXPECT_EQ(f.count("dqn.sbatch"), 0u);
  EXPECT_EQ(f.count("dataset_sim.sbatch"), 0u);
  EXPECT_TRUE(Has(f["submit.sh"], "submit train\n"));
  EXPECT_TRUE(Has(f["submit.sh"], "submit render --dependency=afterany:$train\n"));
  // Nothing left to train: only the render job.
  s.train.clear();
  f = ByName(SlurmScripts(s, SlurmOptions()));
  EXPECT_EQ(f.size(), 2u);
  EXPECT_TRUE(Has(f["submit.sh"], "submit render\n"));
}

TEST(SlurmScriptsTest, ThePaperProfileAsksForAGpuUnlessToldOtherwise) {
  EXPECT_EQ(ResolveGres("", "paper"), "gpu:1");
  EXPECT_EQ(ResolveGres("", "smoke"), "");
  EXPECT_EQ(ResolveGres("", "cpu"), "");
  EXPECT_EQ(ResolveGres("none", "paper"), "");
  EXPECT_EQ(ResolveGres("gpu:a100:2", "smoke"), "gpu:a100:2");
  SlurmOptions options;
  options.gres = ResolveGres("", "paper");
  auto f = ByName(SlurmScripts(Submission(), options));
  EXPECT_TRUE(Has(f["train.sbatch"], "#SBATCH --gres=gpu:1\n"));
  EXPECT_TRUE(Has(f["dqn.sbatch"], "#SBATCH --gres=gpu:1\n"));
}

TEST(SlurmScriptsTest, ShellWordQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(ShellWord("--out=/a/b-c_d.e"), "--out=/a/b-c_d.e");
  EXPECT_EQ(ShellWord("--out=/my runs"), "'--out=/my runs'");
  EXPECT_EQ(ShellWord("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellWord(""), "''");
}

TEST(SlurmScriptsTest, ParseSubmittedReadsTheJobIds) {
  auto jobs = ParseSubmitted("submitted dataset_sim 12\nsubmitted train 13\nnoise\nsubmitted render 14\n");
  ASSERT_TRUE(jobs.ok()) << jobs.status();
  EXPECT_EQ(*jobs, (std::map<std::string, std::string>{{"dataset_sim", "12"}, {"train", "13"}, {"render", "14"}}));
  EXPECT_FALSE(ParseSubmitted("sbatch: error: Batch job submission failed\n").ok());
}

}  // namespace
}  // namespace carnet::experiments
