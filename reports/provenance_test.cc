#include "reports/provenance.h"

#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

void WriteRunJson(const std::string& out, const std::string& rel, const std::string& text) {
  const std::string path = absl::StrCat(out, "/", rel);
  ASSERT_TRUE(MakeDirs(path.substr(0, path.rfind('/'))).ok());
  ASSERT_TRUE(WriteFileAtomically(path, text).ok());
}

constexpr char kClean[] = R"({"stamped": true, "git_commit": "aaaa", "git_dirty": "false"})";
constexpr char kDirty[] = R"({"stamped": true, "git_commit": "aaaa", "git_dirty": "true"})";

TEST(ProvenanceTest, OneCleanBuildIsPublishable) {
  const std::string out = TestTempDir("clean");
  for (const char* run : {"runs/a/s0/r/run.json", "runs/b/s0/r/run.json", "runs/b/s0/dqn/run.json"}) {
    WriteRunJson(out, run, absl::StrCat(R"({"git_commit": "cccc", "git_dirty": false, "builds": [)", kClean, "]}"));
  }
  // Checkpoints are never searched.
  WriteRunJson(out, "runs/a/s0/r/checkpoints/run.json", "not json");
  auto p = CollectProvenance(out);
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->runs.size(), 3u);
  EXPECT_EQ(p->runs[0].run_json, "runs/a/s0/r/run.json");
  EXPECT_TRUE(p->SingleCleanBuild());
  EXPECT_EQ(p->Markdown(),
            "## Provenance\n\n3 run.json files (training and DQN runs). Every run was trained by one build, commit aaaa "
            "with a clean tree (the binaries' stamps). Checkouts the runs were started from (run.json git_commit; the "
            "build may differ): cccc (3).\n");
}

TEST(ProvenanceTest, MixedDirtyOrUnstampedBuildsAreListed) {
  const std::string out = TestTempDir("mixed");
  WriteRunJson(out, "runs/a/s0/r/run.json", absl::StrCat(R"({"git_commit": "cccc", "builds": [)", kClean, "]}"));
  WriteRunJson(out, "runs/a/s1/r/run.json",
               absl::StrCat(R"({"git_commit": "dddd", "git_dirty": true, "builds": [)", kClean, ",", kDirty, "]}"));
  WriteRunJson(out, "runs/a/s2/r/run.json", R"({"git_commit": "dddd", "git_dirty": true})");  // before stamping
  auto p = CollectProvenance(out);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_FALSE(p->SingleCleanBuild());
  EXPECT_EQ(p->builds.at("aaaa"), 2);
  EXPECT_EQ(p->builds.at("aaaa (dirty)"), 1);
  EXPECT_EQ(p->builds.at("unstamped"), 1);
  EXPECT_NE(p->Markdown().find("with the number of runs: aaaa (2), aaaa (dirty) (1), unstamped (1). Checkouts the runs "
                               "were started from (run.json git_commit; the build may differ): dddd (dirty) (2), "
                               "cccc (1).\n"),
            std::string::npos)
      << p->Markdown();
  // A dirty single build is not publishable either.
  const std::string dirty = TestTempDir("dirty");
  WriteRunJson(dirty, "runs/a/s0/r/run.json", absl::StrCat(R"({"builds": [)", kDirty, "]}"));
  EXPECT_FALSE(CollectProvenance(dirty)->SingleCleanBuild());
  // Malformed builds are an error naming the file.
  WriteRunJson(dirty, "runs/a/s1/r/run.json", R"({"builds": [{"stamped": 1}]})");
  auto bad = CollectProvenance(dirty);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("runs/a/s1/r/run.json: builds"), std::string::npos) << bad.status();
  EXPECT_TRUE(CollectProvenance(out + "/nowhere")->runs.empty());
}

}  // namespace
}  // namespace carnet::reports
