// The engine with a shared stage store (EngineOptions::stage_store): runs
// that share a stage prefix train it once and report the same numbers as if
// each had trained it; any change to a key retrains; a trainer killed with
// SIGKILL inside a shared stage is resumed by the next run that needs it.
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "train/engine.h"
#include "train/testing.h"
#include "train/toy_stage.h"

namespace carnet::train {
namespace {

using testing::RowsWithoutTimes;
using testing::RunChild;

// Two stages, as a representation stage and a head; `head_epochs` varies the
// second stage only.
std::string SpecText(const std::string& name, int seed, int head_epochs) {
  return absl::StrCat(R"({"name": ")", name, R"(", "seed": )", seed, R"(, "threads": 1, "stages": [
      {"name": "fit", "kind": "toy_regression", "epochs": 4, "patience_lr": 2, "patience_es": 3},
      {"name": "head", "kind": "toy_regression", "init_from": "fit", "epochs": )", head_epochs, R"(,
       "options": {"frozen": ["l1.", "bn."]}}]})");
}

RunSpec Spec(const std::string& name, int seed, int head_epochs) {
  auto spec = ParseRunSpecText(SpecText(name, seed, head_epochs), testing::ToyStages().DefaultsLookup(), "test spec");
  EXPECT_TRUE(spec.ok()) << spec.status();
  return *spec;
}

Json Train(const RunSpec& spec, const std::string& out, const std::string& store) {
  EngineOptions options;
  options.out_dir = out;
  options.stage_store = store;
  auto outcome = RunTraining(spec, testing::ToyStages(), options);
  EXPECT_TRUE(outcome.ok()) << outcome.status();
  return outcome.ok() ? Json::parse(*ReadFile(outcome->run_dir + "/run.json")) : Json();
}

std::string RunDir(const RunSpec& spec, const std::string& out) { return out + "/" + spec.RunName(); }
Json Result(const RunSpec& spec, const std::string& out) {
  return Json::parse(*ReadFile(RunDir(spec, out) + "/result.json"));
}

// What two runs of different names must agree on: stages and metrics.
Json Numbers(const Json& result) { return Json{{"stages", result.at("stages")}, {"metrics", result.at("metrics")}}; }

TEST(SharedStagesTest, TwoRunsSharingAStageTrainItOnceAndReportItsNumbers) {
  const std::string store = TestTempDir("share/store"), out = TestTempDir("share/runs"), alone = TestTempDir("share/alone");
  const RunSpec a = Spec("exp1-carnet-s0", 11, 3);
  const RunSpec b = Spec("exp2-latent128-s0", 11, 2);  // the same "fit", another head
  const Json run_a = Train(a, out, store);
  const Json run_b = Train(b, out, store);
  EXPECT_TRUE(run_a["shared_stages"]["fit"]["trained"]);
  EXPECT_FALSE(run_b["shared_stages"]["fit"]["trained"]) << "the second run reuses fit";
  EXPECT_EQ(run_a["shared_stages"]["fit"]["key"], run_b["shared_stages"]["fit"]["key"]);
  EXPECT_TRUE(run_b["shared_stages"]["head"]["trained"]) << "its head differs";
  EXPECT_NE(run_a["shared_stages"]["head"]["key"], run_b["shared_stages"]["head"]["key"]);
  // Memory is recorded for the stages a run trained, not for those it reused.
  EXPECT_GT(run_a["peak_rss_mib"].value("fit", 0.0), 1.0);
  EXPECT_FALSE(run_b["peak_rss_mib"].contains("fit"));
  EXPECT_GT(run_b["peak_rss_mib"].value("head", 0.0), 1.0);
  // The shared stage's numbers are the same bytes in both runs, metric rows included.
  const Json ra = Result(a, out), rb = Result(b, out);
  EXPECT_EQ(ra["stages"][0], rb["stages"][0]);
  const std::vector<Json> rows_a = RowsWithoutTimes(RunDir(a, out)), rows_b = RowsWithoutTimes(RunDir(b, out));
  EXPECT_EQ(std::vector<Json>(rows_a.begin(), rows_a.begin() + 4), std::vector<Json>(rows_b.begin(), rows_b.begin() + 4));
  // And reusing changes nothing: each run trained alone gives the same result.json.
  Train(a, alone, "");
  Train(b, alone, "");
  EXPECT_EQ(*ReadFile(RunDir(a, out) + "/result.json"), *ReadFile(RunDir(a, alone) + "/result.json"));
  EXPECT_EQ(*ReadFile(RunDir(b, out) + "/result.json"), *ReadFile(RunDir(b, alone) + "/result.json"));
  EXPECT_EQ(RowsWithoutTimes(RunDir(b, out)), RowsWithoutTimes(RunDir(b, alone)));
  EXPECT_FALSE(Json::parse(*ReadFile(RunDir(b, alone) + "/run.json")).contains("shared_stages"));
  // The same run again in another output directory reuses both stages.
  const Json again = Train(b, TestTempDir("share/again"), store);
  EXPECT_FALSE(again["shared_stages"]["fit"]["trained"]);
  EXPECT_FALSE(again["shared_stages"]["head"]["trained"]);
  EXPECT_EQ(Numbers(Result(b, TestTempDir("share/again"))), Numbers(rb));
}

TEST(SharedStagesTest, ChangingAPartOfTheKeyRetrains) {
  const std::string store = TestTempDir("keys/store"), out = TestTempDir("keys/runs");
  const Json base = Train(Spec("base", 21, 2), out, store);
  ASSERT_TRUE(base["shared_stages"]["fit"]["trained"]);
  // Seed, threads, fast_layers, a stage's schedule, its options: each a new key.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {R"("seed": 21)", R"("seed": 22)"},
           {R"("threads": 1)", R"("threads": 2)"},
           {R"("threads": 1)", R"("threads": 1, "fast_layers": false)"},
           {R"("epochs": 4)", R"("epochs": 5)"},
           {R"("patience_es": 3})", R"("patience_es": 3, "options": {"noise": 0.2}})"}}) {
    const std::string text = absl::StrReplaceAll(SpecText("changed", 21, 2), {{from, to}});
    ASSERT_NE(text, SpecText("changed", 21, 2)) << from;
    auto spec = ParseRunSpecText(text, testing::ToyStages().DefaultsLookup(), "changed spec");
    ASSERT_TRUE(spec.ok()) << spec.status();
    const Json run = Train(*spec, out, store);
    EXPECT_TRUE(run["shared_stages"]["fit"]["trained"]) << to;
    EXPECT_NE(run["shared_stages"]["fit"]["key"], base["shared_stages"]["fit"]["key"]) << to;
  }
  // Only the name changed: reused.
  EXPECT_FALSE(Train(Spec("renamed", 21, 2), out, store)["shared_stages"]["fit"]["trained"]);
}

// Cuts (or empties) a file in place, as a full disk or a bad copy would: the
// inode stays, so every hard link of it is damaged too.
void Damage(const std::string& path, bool empty) {
  std::filesystem::resize_file(path, empty ? 0 : std::filesystem::file_size(path) / 2);
}

TEST(SharedStagesTest, ADamagedStoredFinalIsRefusedNamingTheEntryAndRetrainsOnceRemoved) {
  for (const bool empty : {false, true}) {
    const std::string root = absl::StrCat("damaged_", empty ? "emptied" : "cut");
    const std::string store = TestTempDir(root + "/store"), out = TestTempDir(root + "/runs");
    const RunSpec a = Spec("damaged-a", 41, 2);
    const Json run_a = Train(a, out, store);
    const std::string entry = run_a["shared_stages"]["fit"]["entry"];
    const std::string entry_final = entry + "/checkpoints/final.pt";
    Damage(entry_final, empty);
    // Another run sharing "fit" links the damaged file: refused, naming the
    // entry's final.pt and the remedy, not only the run's link.
    const RunSpec b = Spec("damaged-b", 41, 3);
    EngineOptions options;
    options.out_dir = out;
    options.stage_store = store;
    const auto outcome = RunTraining(b, testing::ToyStages(), options);
    ASSERT_EQ(outcome.status().code(), absl::StatusCode::kDataLoss) << root << ": " << outcome.status();
    const std::string message(outcome.status().message());
    const std::string link = RunDir(b, out) + "/checkpoints/0_fit.final.pt";
    EXPECT_TRUE(absl::StartsWith(message, entry_final + ": the stored stage \"fit\" is damaged (")) << message;
    EXPECT_TRUE(absl::StrContains(message, "rm -r " + entry + " " + link)) << message;
    // Run a's own link is the same damaged inode: LoadFinishedStageWeights
    // (what rl/ reads) names the entry too, from run.json's shared_stages.
    const auto weights = LoadFinishedStageWeights(RunDir(a, out), "fit");
    ASSERT_EQ(weights.status().code(), absl::StatusCode::kDataLoss) << weights.status();
    EXPECT_TRUE(absl::StartsWith(weights.status().message(), entry_final + ": the stored stage \"fit\""))
        << weights.status();
    // Doing what the message says trains the stage again, once, to the same numbers.
    std::filesystem::remove_all(entry);
    std::filesystem::remove(link);
    const auto again = RunTraining(b, testing::ToyStages(), options);
    ASSERT_TRUE(again.ok()) << again.status();
    const Json record = Json::parse(*ReadFile(RunDir(b, out) + "/run.json"));
    EXPECT_TRUE(record["shared_stages"]["fit"]["trained"]);
    EXPECT_EQ(Result(b, out)["stages"][0], Result(a, out)["stages"][0]);
  }
}

// //train:run as a child, so it can be killed with SIGKILL.
testing::ChildExit RunBinary(const std::string& name, const std::string& out, const std::string& store,
                             const std::string& kill_at) {
  const std::string spec = TestTempDir(name + ".json");
  EXPECT_TRUE(WriteFileAtomically(spec, SpecText(name, 31, 3)).ok());
  std::vector<std::string> args = {"--spec=" + spec, "--out=" + out};
  if (!store.empty()) args.push_back("--stage_store=" + store);
  if (!kill_at.empty()) args.push_back("--kill_at=" + kill_at);
  return RunChild("train/run", args);
}

TEST(SharedStagesTest, AKillInsideASharedStageIsResumedForBothUsers) {
  const std::string store = TestTempDir("kill/store"), out = TestTempDir("kill/runs");
  ASSERT_EQ(RunBinary("reference", TestTempDir("kill/reference"), "", "").code, 0);
  const Json reference = Json::parse(*ReadFile(testing::OnlyRunDir(TestTempDir("kill/reference")) + "/result.json"));

  const testing::ChildExit killed = RunBinary("first", out, store, "step:fit:2:3");
  ASSERT_TRUE(killed.killed) << killed.log;
  // The second user takes the dead trainer's lock and resumes its checkpoint.
  const testing::ChildExit second = RunBinary("second", out, store, "");
  ASSERT_EQ(second.code, 0) << second.log;
  EXPECT_TRUE(absl::StrContains(second.log, "fit: resuming at epoch 2")) << second.log;
  // The first user, started again, finds the stage finished.
  const testing::ChildExit first = RunBinary("first", out, store, "");
  ASSERT_EQ(first.code, 0) << first.log;
  EXPECT_FALSE(absl::StrContains(first.log, "resuming")) << first.log;
  for (const std::string name : {"first", "second"}) {
    std::string dir;
    for (const std::string& e : testing::Entries(out)) {
      if (absl::StartsWith(e, name + "-")) dir = out + "/" + e;
    }
    ASSERT_FALSE(dir.empty()) << name;
    const Json result = Json::parse(*ReadFile(dir + "/result.json"));
    EXPECT_EQ(Numbers(result), Numbers(reference)) << name;
    EXPECT_FALSE(testing::HasTemporaries(dir));
    const Json run = Json::parse(*ReadFile(dir + "/run.json"));
    EXPECT_EQ(run["shared_stages"]["fit"]["trained"], name == "second") << name;
  }
}

}  // namespace
}  // namespace carnet::train
