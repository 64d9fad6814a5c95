#include "train/run_dir.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "core/atomic_file.h"
#include "core/process_memory.h"
#include "core/testing.h"
#include "core/torch_runtime.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::train {
namespace {

using ::testing::HasSubstr;

TEST(RunDirTest, SecondOpenerIsRefusedUntilTheFirstCloses) {
  const std::string path = TestTempDir("locked");
  auto first = RunDirectory::Open(path);
  ASSERT_TRUE(first.ok()) << first.status();
  const auto second = RunDirectory::Open(path);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(second.status().message()), HasSubstr(path + " is in use by another process"));
  first->reset();
  EXPECT_TRUE(RunDirectory::Open(path).ok());
}

TEST(RunDirTest, RemovesTemporariesOfKilledWriters) {
  auto dir = RunDirectory::Open(TestTempDir("stale"));
  ASSERT_TRUE(dir.ok());
  const std::string stale = (*dir)->CheckpointFile("0_a.last.pt.tmp.12345");
  const std::string kept = (*dir)->CheckpointFile("0_a.last.pt");
  ASSERT_TRUE(WriteFileAtomically(stale, "half").ok());
  ASSERT_TRUE(WriteFileAtomically(kept, "whole").ok());
  ASSERT_TRUE((*dir)->RemoveStaleTemporaries().ok());
  EXPECT_FALSE(ReadFile(stale).ok());
  EXPECT_EQ(*ReadFile(kept), "whole");
}

TEST(RunDirTest, MetricsCsvHasTheFixedColumnsThenTheOthers) {
  const std::vector<Json> rows = {
      Json{{"stage", "ae"}, {"epoch", 1}, {"train_loss", 0.5}, {"val_loss", 0.25}, {"val_metric", 0.25},
           {"lr", 0.001}, {"epoch_seconds", 2.0}, {"train_pred", 0.125}},
      Json{{"stage", "im"}, {"epoch", 1}, {"train_loss", 1.5}, {"val_loss", 1.0}, {"val_metric", 50.0},
           {"lr", 0.001}, {"epoch_seconds", 1.0}, {"val_accuracy", 50.0}}};
  EXPECT_EQ(MetricsCsv(rows),
            "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds,train_pred,val_accuracy\n"
            "ae,1,0.5,0.25,0.25,0.001,2.0,0.125,\n"
            "im,1,1.5,1.0,50.0,0.001,1.0,,50.0\n");
  auto dir = RunDirectory::Open(TestTempDir("metrics"));
  ASSERT_TRUE(dir.ok());
  ASSERT_TRUE((*dir)->WriteMetrics(rows).ok());
  EXPECT_EQ(*ReadFile((*dir)->File("metrics.csv")), MetricsCsv(rows));
  EXPECT_EQ(*ReadFile((*dir)->File("metrics.jsonl")), rows[0].dump() + "\n" + rows[1].dump() + "\n");
}

TEST(RunDirTest, RecordsLibraryVersionsAndHost) {
  const Json v = LibraryVersions();
  EXPECT_EQ(v.at("libtorch"), TorchVersion());
  EXPECT_EQ(v.at("libtorch").get<std::string>().rfind("1.13.", 0), 0u);
  EXPECT_EQ(v.at("mujoco"), "2.2.2");
  EXPECT_FALSE(v.at("opencv").get<std::string>().empty());
  EXPECT_FALSE(HostName().empty());
  const GitState git = DescribeGit();  // the test sandbox is no checkout
  EXPECT_EQ(git.known, git.commit != "unknown");
}

TEST(RunDirTest, RunBuildsListsEveryBuildOnce) {
  BuildStamp a;
  a.stamped = true;
  a.git_commit = "aaa";
  a.git_dirty = "false";
  BuildStamp b = a;
  b.git_dirty = "true";
  const Json first = RunBuilds(nullptr, a);
  EXPECT_EQ(first, Json::parse(R"([{"stamped": true, "git_commit": "aaa", "git_dirty": "false"}])"));
  Json run = {{"builds", first}};
  EXPECT_EQ(RunBuilds(&run, a), first);  // resumed by the same build
  run["builds"] = RunBuilds(&run, b);    // resumed by another one
  ASSERT_EQ(run["builds"].size(), 2u);
  EXPECT_EQ(run["builds"][1]["git_dirty"], "true");
  // A run.json from before build stamping: its builds are unknown.
  const Json old = {{"git_commit", "ccc"}};
  const Json builds = RunBuilds(&old, a);
  ASSERT_EQ(builds.size(), 2u);
  EXPECT_EQ(builds[0]["stamped"], false);
  EXPECT_EQ(builds[1]["git_commit"], "aaa");
}

TEST(RunDirTest, LifecycleStartsOnceReadsBackTheFinishedResultAndRefusesAnotherRun) {
  const std::string path = TestTempDir("lifecycle");
  const RunIdentity identity{"spec.json", "{\"a\": 1}\n"};
  auto unfinished = ReadFinishedResult(path, identity);
  ASSERT_TRUE(unfinished.ok()) << unfinished.status();
  EXPECT_FALSE(unfinished->has_value());
  {
    auto dir = RunDirectory::Start(path, identity);
    ASSERT_TRUE(dir.ok()) << dir.status();
    EXPECT_EQ(*ReadFile(path + "/spec.json"), identity.text);
    ASSERT_TRUE((*dir)->WriteRunRecord(Json{{"seed", 7}}).ok());
    const Json run = Json::parse(*ReadFile(path + "/run.json"));
    EXPECT_EQ(run.at("seed"), 7);
    for (const char* key : {"git_commit", "git_dirty", "git_known", "builds", "versions", "torch_threads", "host"}) {
      EXPECT_TRUE(run.contains(key)) << key;
    }
    // A later start keeps the first start's record (the same build: unchanged).
    ASSERT_TRUE((*dir)->WriteRunRecord(Json{{"seed", 8}}).ok());
    EXPECT_EQ(Json::parse(*ReadFile(path + "/run.json")), run);
    ASSERT_TRUE((*dir)->WriteResult(Json{{"status", "finished"}}).ok());
  }
  auto finished = ReadFinishedResult(path, identity);
  ASSERT_TRUE(finished.ok()) << finished.status();
  ASSERT_TRUE(finished->has_value());
  EXPECT_EQ(**finished, Json({{"status", "finished"}}));

  const RunIdentity other{"spec.json", "{\"a\": 2}\n"};
  EXPECT_EQ(ReadFinishedResult(path, other).status().code(), absl::StatusCode::kFailedPrecondition);
  const auto refused = RunDirectory::Start(path, other);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.status().message()), HasSubstr(path + "/spec.json differs"));
}

TEST(RunDirTest, RecordPeakRssKeepsTheLargestFigurePerPart) {
  const std::string path = TestTempDir("peak_rss");
  auto dir = RunDirectory::Start(path, RunIdentity{"spec.json", "{}\n"});
  ASSERT_TRUE(dir.ok()) << dir.status();
  ASSERT_TRUE((*dir)->WriteRunRecord(Json{{"seed", 1}}).ok());
  ASSERT_TRUE((*dir)->RecordPeakRss("ae").ok());
  Json run = Json::parse(*ReadFile(path + "/run.json"));
  const double ae = run.at("peak_rss_mib").at("ae").get<double>();
  EXPECT_GT(ae, 1.0);  // a test binary linking LibTorch is tens of MiB
  EXPECT_GE(ae, RssMiB() - 1);
  EXPECT_EQ(run.at("seed"), 1);  // the rest of the record is kept

  // A resumed part keeps the larger of its processes' peaks.
  run["peak_rss_mib"]["joint"] = 1e9;
  ASSERT_TRUE(WriteFileAtomically(path + "/run.json", run.dump(2)).ok());
  ASSERT_TRUE((*dir)->RecordPeakRss("joint").ok());
  ASSERT_TRUE((*dir)->RecordPeakRss("ae").ok());
  run = Json::parse(*ReadFile(path + "/run.json"));
  EXPECT_EQ(run.at("peak_rss_mib").at("joint").get<double>(), 1e9);
  EXPECT_GE(run.at("peak_rss_mib").at("ae").get<double>(), ae);
}

}  // namespace
}  // namespace carnet::train
