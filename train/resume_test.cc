// Kills //train:run with SIGKILL at chosen points (--kill_at, see
// train/engine.h) on the toy spec, starts it again, and checks that the
// resumed run ends with a result.json bitwise equal to an uninterrupted
// run's.
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_replace.h"
#include "core/atomic_file.h"
#include "data/synthetic.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "train/testing.h"

namespace carnet::train {
namespace {

using testing::HasTemporaries;
using testing::OnlyRunDir;
using testing::RowsWithoutTimes;
using testing::RunChild;

constexpr char kBinary[] = "train/run";
constexpr char kSpec[] = "train/specs/toy_tiny.json";

testing::ChildExit RunTiny(const std::string& out, const std::string& kill_at) {
  std::vector<std::string> args = {std::string("--spec=") + kSpec, "--out=" + out};
  if (!kill_at.empty()) args.push_back("--kill_at=" + kill_at);
  return RunChild(kBinary, args);
}

class ResumeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const testing::ChildExit e = RunTiny(TestTempDir("reference"), "");
    ASSERT_EQ(e.code, 0) << e.log;
  }
  static std::string ReferenceDir() { return OnlyRunDir(TestTempDir("reference")); }

  // Kills a fresh run at each of `points` in turn, then lets it finish.
  static void KillThenResume(const std::string& name, const std::vector<std::string>& points) {
    const std::string out = TestTempDir(name);
    for (const std::string& point : points) {
      const testing::ChildExit killed = RunTiny(out, point);
      ASSERT_TRUE(killed.killed) << point << " was never reached:\n" << killed.log;
      ASSERT_NE(OnlyRunDir(out), "");
      EXPECT_FALSE(ReadFile(OnlyRunDir(out) + "/result.json").ok());
      if (absl::StartsWith(point, "checkpoint:") || absl::StartsWith(point, "final:")) {
        EXPECT_TRUE(HasTemporaries(OnlyRunDir(out))) << "a kill inside a write leaves its temporary";
      }
    }
    const testing::ChildExit resumed = RunTiny(out, "");
    ASSERT_EQ(resumed.code, 0) << resumed.log;
    const std::string run_dir = OnlyRunDir(out);
    EXPECT_EQ(ReadFile(run_dir + "/result.json").value(), ReadFile(ReferenceDir() + "/result.json").value());
    EXPECT_EQ(ReadFile(run_dir + "/spec.json").value(), ReadFile(ReferenceDir() + "/spec.json").value());
    EXPECT_EQ(RowsWithoutTimes(run_dir), RowsWithoutTimes(ReferenceDir()));
    EXPECT_FALSE(HasTemporaries(run_dir));
  }
};

TEST_F(ResumeTest, KilledMidEpoch) { KillThenResume("mid_epoch", {"step:fit:2:5"}); }
TEST_F(ResumeTest, KilledInsideACheckpointWrite) { KillThenResume("in_checkpoint", {"checkpoint:fit:3"}); }
TEST_F(ResumeTest, KilledAfterAnEpochsCheckpoint) { KillThenResume("epoch_end", {"epoch_end:fit:1"}); }
TEST_F(ResumeTest, KilledInsideTheFinalWrite) { KillThenResume("in_final", {"final:fit"}); }
TEST_F(ResumeTest, KilledInTheSecondStage) { KillThenResume("second_stage", {"step:head:2:3"}); }
TEST_F(ResumeTest, KilledBeforeTheResult) { KillThenResume("before_result", {"result"}); }
TEST_F(ResumeTest, KilledRepeatedly) {
  KillThenResume("repeatedly", {"step:fit:1:3", "checkpoint:fit:2", "checkpoint:head:1", "final:head"});
}

TEST_F(ResumeTest, FinishedRunIsReportedNotRerun) {
  const std::string before = ReadFile(ReferenceDir() + "/metrics.jsonl").value();
  const testing::ChildExit again = RunTiny(TestTempDir("reference"), "");
  ASSERT_EQ(again.code, 0) << again.log;
  EXPECT_TRUE(absl::StrContains(again.log, "already finished")) << again.log;
  EXPECT_EQ(ReadFile(ReferenceDir() + "/metrics.jsonl").value(), before);
}

TEST_F(ResumeTest, BadSpecFailsWithTheKeyAndWritesNothing) {
  const std::string spec = TestTempDir("bad.json");
  ASSERT_TRUE(WriteFileAtomically(spec, R"({"stages": [{"kind": "toy_regression", "batchsize": 3}]})").ok());
  const std::string out = TestTempDir("bad_out");
  const testing::ChildExit e = RunChild(kBinary, {"--spec=" + spec, "--out=" + out});
  EXPECT_EQ(e.code, 1);
  EXPECT_TRUE(absl::StrContains(e.log, spec + ": stages[0].batchsize: unknown key")) << e.log;
  EXPECT_TRUE(testing::Entries(out).empty());
}

// The same for a tiny CARNet pipeline on a synthetic 64x64 dataset: the
// autoencoder, the joint stage (where the kills land) and imitation.
constexpr char kCarnetSpec[] = R"({
  "name": "carnet_resume", "seed": 21,
  "model": {"architecture": "ae_64_64", "ms_ssim_levels": 3, "sensors": true},
  "data": {"dataset": "$DATA"},
  "stages": [
    {"name": "ae", "kind": "ae_pretrain", "batch_size": 8, "epochs": 2, "max_train_batches": 3, "max_eval_batches": 1},
    {"name": "joint", "kind": "carnet_joint", "init_from": "ae", "batch_size": 4, "epochs": 3,
     "max_train_batches": 3, "max_eval_batches": 2},
    {"name": "imitation", "kind": "imitation", "init_from": "joint", "batch_size": 16, "epochs": 3}
  ]
})";

class CarnetResumeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data::SyntheticOptions o;
    o.num_logs = 5;
    o.steps_per_log = 30;
    o.width = o.height = 64;
    o.seed = 4;
    ASSERT_TRUE(data::WriteSyntheticDataset(TestTempDir("carnet_data"), o).ok());
    ASSERT_TRUE(WriteFileAtomically(SpecPath(), absl::StrReplaceAll(kCarnetSpec, {{"$DATA", TestTempDir("carnet_data")}}))
                    .ok());
    const testing::ChildExit e = Run(TestTempDir("carnet_reference"), "");
    ASSERT_EQ(e.code, 0) << e.log;
  }
  static std::string SpecPath() { return TestTempDir("carnet_resume.json"); }
  static testing::ChildExit Run(const std::string& out, const std::string& kill_at) {
    std::vector<std::string> args = {"--spec=" + SpecPath(), "--out=" + out};
    if (!kill_at.empty()) args.push_back("--kill_at=" + kill_at);
    return RunChild(kBinary, args);
  }
  static void KillThenResume(const std::string& name, const std::vector<std::string>& points) {
    const std::string out = TestTempDir(name);
    for (const std::string& point : points) {
      const testing::ChildExit killed = Run(out, point);
      ASSERT_TRUE(killed.killed) << point << " was never reached:\n" << killed.log;
    }
    const testing::ChildExit resumed = Run(out, "");
    ASSERT_EQ(resumed.code, 0) << resumed.log;
    const std::string reference = OnlyRunDir(TestTempDir("carnet_reference"));
    EXPECT_EQ(ReadFile(OnlyRunDir(out) + "/result.json").value(), ReadFile(reference + "/result.json").value());
    EXPECT_EQ(RowsWithoutTimes(OnlyRunDir(out)), RowsWithoutTimes(reference));
    EXPECT_FALSE(HasTemporaries(OnlyRunDir(out)));
  }
};

TEST_F(CarnetResumeTest, KilledMidJointEpoch) { KillThenResume("carnet_mid_epoch", {"step:joint:2:2"}); }
TEST_F(CarnetResumeTest, KilledInsideJointCheckpointThenInImitation) {
  KillThenResume("carnet_checkpoint", {"checkpoint:joint:1", "step:imitation:2:1", "final:imitation"});
}

}  // namespace
}  // namespace carnet::train
