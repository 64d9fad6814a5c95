#include "experiments/slurm_launcher.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::experiments {
namespace {


TEST(SlurmLauncherTest, PathsUnderTmpAreRefusedOnlyWithMoreThanOneNode) {
  const std::vector<std::pair<std::string, std::string>> paths = {{"--out", "/shared/out"},
                                                                  {"--data_root", "/tmp/datasets"}};
  EXPECT_TRUE(CheckSharedPaths(paths, 1).ok());
  absl::Status s = CheckSharedPaths(paths, 4);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("--data_root=/tmp/datasets is under /tmp"), std::string::npos) << s;
  EXPECT_NE(s.message().find("4 nodes"), std::string::npos) << s;
  EXPECT_FALSE(CheckSharedPaths({{"--out", "/dev/shm/x"}}, 2).ok());
  EXPECT_TRUE(CheckSharedPaths({{"--out", "/tmpfs_on_nfs/x"}}, 2).ok());  // a prefix of a name is not the folder
}

TEST(SlurmLauncherTest, ParseQueueReadsOneTaskPerLine) {
  EXPECT_EQ(ParseQueue("12_0 RUNNING\n12_1 PENDING\n13 PENDING\n\n"),
            (std::map<std::string, std::string>{{"12_0", "RUNNING"}, {"12_1", "PENDING"}, {"13", "PENDING"}}));
}

TEST(SlurmLauncherTest, StatusTableTellsFinishedRunningPendingFailedAndUnsubmittedApart) {
  const std::string out = TestTempDir("status");
  Plan plan;
  for (int i = 0; i < 5; ++i) {
    PlannedRun run;
    run.variant = "v";
    run.repeat = i;
    run.dir = "runs/v/s" + std::to_string(i);
    plan.runs.push_back(run);
  }
  // Run 0 finished.
  ASSERT_TRUE(MakeDirs(out + "/runs/v/s0/r").ok());
  ASSERT_TRUE(WriteFileAtomically(out + "/runs/v/s0/outcome.json", R"({"run_dir": "runs/v/s0/r"})").ok());
  ASSERT_TRUE(WriteFileAtomically(out + "/runs/v/s0/r/result.json", R"({"status": "finished"})").ok());
  SlurmRecord record;
  record.jobs = {{"train", "40"}, {"render", "41"}};
  record.train = {0, 1, 2, 3};
  const std::map<std::string, std::string> queue = {{"40_1", "RUNNING"}, {"40_2", "PENDING"}};
  const std::map<std::string, std::string> finals = {{"40_3", "CANCELLED exit 0:15"}};
  int unfinished = 0;
  const std::string table = StatusTable(plan, out, &record, queue, finals, &unfinished);
  EXPECT_EQ(unfinished, 4);
  auto row = [&](int i) {
    const size_t at = table.find("\n" + std::to_string(i) + " ");
    return table.substr(at + 1, table.find('\n', at + 1) - at - 1);
  };
  EXPECT_NE(row(0).find("finished"), std::string::npos) << table;
  EXPECT_NE(row(1).find("running (train 40_1)"), std::string::npos) << table;
  EXPECT_NE(row(2).find("pending (train 40_2)"), std::string::npos) << table;
  EXPECT_NE(row(3).find("failed (train 40_3 CANCELLED exit 0:15)"), std::string::npos) << table;
  EXPECT_NE(row(4).find("new (not submitted)"), std::string::npos) << table;
  EXPECT_NE(row(4).find("runs/v/s4"), std::string::npos) << table;
}

TEST(SlurmLauncherTest, StageBinariesCopiesARunfilesTreeNamedByItsBytes) {
  const std::string runfiles = TestTempDir("runfiles");
  for (const std::string& f : StagedFiles(runfiles)) {
    ASSERT_TRUE(MakeDirs(std::filesystem::path(runfiles + "/" + f).parent_path().string()).ok());
    ASSERT_TRUE(WriteFileAtomically(runfiles + "/" + f, "#!/bin/sh\necho " + f + "\n").ok());
    ASSERT_EQ(chmod((runfiles + "/" + f).c_str(), 0755), 0);
  }
  // Runfiles are symlinks: the town is staged under its runfiles name.
  ASSERT_TRUE(MakeDirs(runfiles + "/envs/towns").ok());
  ASSERT_TRUE(WriteFileAtomically(TestTempDir("town01.json"), "{}").ok());
  std::filesystem::create_symlink(TestTempDir("town01.json"), runfiles + "/envs/towns/town01.json");
  const std::vector<std::string> staged = StagedFiles(runfiles);
  EXPECT_NE(std::find(staged.begin(), staged.end(), "envs/towns/town01.json"), staged.end());
  auto bin = StageBinaries(runfiles, TestTempDir("slurm"));
  ASSERT_TRUE(bin.ok()) << bin.status();
  EXPECT_EQ(*ReadFile(*bin + "/envs/towns/town01.json"), "{}");
  struct stat st;
  ASSERT_EQ(stat((*bin + "/train/run").c_str(), &st), 0);
  EXPECT_TRUE(st.st_mode & S_IXUSR);
  // The same build: the same directory; a rebuild: another one, the old kept.
  EXPECT_EQ(*StageBinaries(runfiles, TestTempDir("slurm")), *bin);
  ASSERT_TRUE(WriteFileAtomically(runfiles + "/train/run", "#!/bin/sh\necho rebuilt\n").ok());
  auto rebuilt = StageBinaries(runfiles, TestTempDir("slurm"));
  ASSERT_TRUE(rebuilt.ok()) << rebuilt.status();
  EXPECT_NE(*rebuilt, *bin);
  EXPECT_EQ(*ReadFile(*bin + "/train/run"), "#!/bin/sh\necho train/run\n");
  // A missing binary is an error naming it.
  std::filesystem::remove(runfiles + "/rl/train_dqn");
  auto missing = StageBinaries(runfiles, TestTempDir("slurm"));
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("rl/train_dqn"), std::string::npos) << missing.status();
}

}  // namespace
}  // namespace carnet::experiments
