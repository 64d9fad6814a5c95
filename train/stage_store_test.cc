#include "train/stage_store.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::train {
namespace {

using ::testing::HasSubstr;

// A resolved-looking spec of two stages on `dataset`.
Json Spec(const std::string& dataset) {
  return Json{{"name", "exp-a-s0"},
              {"seed", 7},
              {"threads", 1},
              {"fast_layers", true},
              {"device", "cpu"},
              {"model", {{"architecture", "ae_64_128"}}},
              {"data", {{"dataset", dataset}}},
              {"stages",
               {{{"name", "ae"}, {"kind", "ae_pretrain"}, {"epochs", 2}, {"options", Json::object()}},
                {{"name", "head"}, {"kind", "imitation"}, {"epochs", 3}, {"options", {{"dataset", dataset}}}}}}};
}

std::string Key(const Json& spec, size_t index) {
  auto doc = StageKeyDocument(spec, index);
  EXPECT_TRUE(doc.ok()) << doc.status();
  return doc.ok() ? StageKey(*doc) : "";
}

TEST(StageStoreTest, KeyIgnoresTheRunNameAndLaterStages) {
  const Json a = Spec("");
  Json b = a;
  b["name"] = "other-experiment-b-s0";
  b["stages"][1]["epochs"] = 30;
  EXPECT_EQ(Key(a, 0), Key(b, 0));
  EXPECT_NE(Key(a, 1), Key(b, 1));
  EXPECT_NE(Key(a, 0), Key(a, 1));
}

TEST(StageStoreTest, EveryPartOfTheKeyChangesIt) {
  const Json a = Spec("");
  const std::string base = Key(a, 0);
  for (const auto& [path, value] : std::vector<std::pair<std::string, Json>>{
           {"/seed", 8}, {"/threads", 2}, {"/fast_layers", false}, {"/device", "cuda"},
           {"/model/architecture", "ae_64_256"}, {"/data/window", 5}, {"/stages/0/epochs", 3},
           {"/stages/0/name", "ae2"}, {"/stages/0/options/x", 1}}) {
    Json b = a;
    b[Json::json_pointer(path)] = value;
    EXPECT_NE(Key(b, 0), base) << path;
  }
  auto doc = StageKeyDocument(a, 0);
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ((*doc)["code_version"], kStageCodeVersion);
}

// The autoencoder reads the architecture and the image loss only: the fields
// of later stages (recurrent cell, sensors, actions, World Models' options)
// leave its key alone, and enter the key of a stage that reads them.
TEST(StageStoreTest, TheAutoencodersKeyHoldsOnlyTheModelFieldsItReads) {
  Json a = Spec("");
  a["model"] = {{"architecture", "ae_64_128"}, {"image_loss", "ms_ssim"}, {"loss_form", "code"},
                {"ms_ssim_levels", 3},         {"rnn", "gru"},            {"sensors", false},
                {"actions", false},            {"wm_kl_weight", 1.0}};
  a["stages"][1] = {{"name", "joint"}, {"kind", "carnet_joint"}, {"epochs", 3}, {"options", Json::object()}};
  for (const auto& [field, value] : std::vector<std::pair<std::string, Json>>{
           {"rnn", "lstm"}, {"sensors", true}, {"actions", true}, {"wm_kl_weight", 0.5}}) {
    Json b = a;
    b["model"][field] = value;
    EXPECT_EQ(Key(b, 0), Key(a, 0)) << field;
    EXPECT_NE(Key(b, 1), Key(a, 1)) << field;  // the joint stage reads the whole model
  }
  for (const auto& [field, value] : std::vector<std::pair<std::string, Json>>{
           {"architecture", "ae_64_256"}, {"image_loss", "mse"}, {"loss_form", "paper"}, {"ms_ssim_levels", 2}}) {
    Json b = a;
    b["model"][field] = value;
    EXPECT_NE(Key(b, 0), Key(a, 0)) << field;
  }
  auto doc = StageKeyDocument(a, 0);
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ((*doc)["run"]["model"],
            (Json{{"architecture", "ae_64_128"}, {"image_loss", "ms_ssim"}, {"loss_form", "code"}, {"ms_ssim_levels", 3}}));
  // A kind that names no fields keeps the whole model.
  EXPECT_EQ(ModelForStages(a["model"], a["stages"]), a["model"]);
  EXPECT_EQ(ModelFieldsRead("carnet_joint"), nullptr);
}

TEST(StageStoreTest, DatasetsEnterByContentNotPath) {
  const std::string root = FreshTestDir("datasets");
  for (const char* d : {"one", "two", "three"}) ASSERT_TRUE(MakeDirs(root + "/" + d).ok());
  ASSERT_TRUE(WriteFileAtomically(root + "/one/manifest.json", "{\"total_steps\": 10}").ok());
  ASSERT_TRUE(WriteFileAtomically(root + "/two/manifest.json", "{\"total_steps\": 10}").ok());
  ASSERT_TRUE(WriteFileAtomically(root + "/three/manifest.json", "{\"total_steps\": 11}").ok());
  EXPECT_EQ(Key(Spec(root + "/one"), 1), Key(Spec(root + "/two"), 1));
  EXPECT_NE(Key(Spec(root + "/one"), 1), Key(Spec(root + "/three"), 1));
  auto doc = StageKeyDocument(Spec(root + "/one"), 1);
  ASSERT_TRUE(doc.ok());
  EXPECT_THAT((*doc)["run"]["data"]["dataset"].get<std::string>(), HasSubstr("manifest:"));
  EXPECT_THAT((*doc)["run"]["stages"][1]["options"]["dataset"].get<std::string>(), HasSubstr("manifest:"));
  const auto missing = StageKeyDocument(Spec(root + "/none"), 0);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("spec.data.dataset"));
}

TEST(StageStoreTest, SecondProcessWaitsForTheLockAndTakesOverAKilledHolder) {
  const std::string root = FreshTestDir("store");
  const StageEntry entry(root, "ae_pretrain", "0123456789abcdef");
  EXPECT_EQ(entry.path(), root + "/ae_pretrain-0123456789abcdef");
  EXPECT_FALSE(entry.Finished());
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    auto lock = entry.Acquire(Json{{"k", 1}});
    if (!lock.ok()) ::_exit(1);
    (void)WriteFileAtomically(entry.last_path() + ".tmp.999", "half");  // a killed writer's
    (void)!::write(ready[1], "x", 1);
    ::pause();  // killed with the lock held
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  std::thread killer([child] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(child, SIGKILL);
  });
  const auto start = std::chrono::steady_clock::now();
  auto lock = entry.Acquire(Json{{"k", 1}});  // waits for the holder's death
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  killer.join();
  ::waitpid(child, nullptr, 0);
  ASSERT_TRUE(lock.ok()) << lock.status();
  EXPECT_GE(waited, 0.25);
  EXPECT_FALSE(std::filesystem::exists(entry.last_path() + ".tmp.999")) << "temporaries are removed";
  EXPECT_TRUE(std::filesystem::exists(entry.path() + "/key.json"));
}

TEST(StageStoreTest, ArtifactsAreCopiedAndFinalIsLinked) {
  const std::string root = FreshTestDir("artifacts");
  const StageEntry entry(root, "toy", "00000000000000aa");
  ASSERT_TRUE(entry.Acquire(Json::object()).ok());
  ASSERT_TRUE(MakeDirs(entry.artifacts_dir() + "/samples/reconstructions").ok());
  ASSERT_TRUE(WriteFileAtomically(entry.artifacts_dir() + "/samples/reconstructions/ae.png", "png").ok());
  ASSERT_TRUE(WriteFileAtomically(entry.final_path(), "weights").ok());
  EXPECT_TRUE(entry.Finished());
  const std::string run = root + "/run";
  ASSERT_TRUE(MakeDirs(run + "/checkpoints").ok());
  ASSERT_TRUE(entry.CopyArtifactsTo(run).ok());
  EXPECT_EQ(*ReadFile(run + "/samples/reconstructions/ae.png"), "png");
  ASSERT_TRUE(entry.LinkFinalTo(run + "/checkpoints/0_ae.final.pt").ok());
  EXPECT_EQ(*ReadFile(run + "/checkpoints/0_ae.final.pt"), "weights");
  EXPECT_EQ(std::filesystem::hard_link_count(entry.final_path()), 2u);
  EXPECT_TRUE(entry.IsLinkedAs(run + "/checkpoints/0_ae.final.pt"));
  ASSERT_TRUE(WriteFileAtomically(run + "/copy.pt", "weights").ok());
  EXPECT_FALSE(entry.IsLinkedAs(run + "/copy.pt"));  // same bytes, another file
  EXPECT_FALSE(entry.IsLinkedAs(run + "/missing.pt"));
}

TEST(StageStoreTest, ADamagedEntryIsNamedWithItsRemedy) {
  const absl::Status st = DamagedStoredStage("/s/ae-00aa", "ae", "/r/checkpoints/0_ae.final.pt",
                                             absl::DataLossError("/r/checkpoints/0_ae.final.pt: unreadable checkpoint: x"));
  EXPECT_EQ(st.code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(st.message(),
            "/s/ae-00aa/checkpoints/final.pt: the stored stage \"ae\" is damaged (unreadable checkpoint: x); this run "
            "reads it through its hard link /r/checkpoints/0_ae.final.pt. To train the stage again, remove the store "
            "entry and the link (rm -r /s/ae-00aa /r/checkpoints/0_ae.final.pt) and run again: the next run that "
            "needs the stage retrains it");
}

}  // namespace
}  // namespace carnet::train
