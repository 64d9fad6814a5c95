#include "rl/run_backbone.h"

#include <torch/torch.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "train/spec.h"

namespace carnet::rl {
namespace {

using train::Json;

// A finished run as the engine leaves it, reduced to what the backbone is
// read from: spec.json (resolved model section, stage names and kinds) and
// checkpoints/<i>_<stage>.final.pt with the stage's best weights
// (CONTRACTS.md: best_names / best_tensors).
std::string FakeRun(const std::string& name, const Json& model_patch, const std::string& kind,
                    const at::Tensor& weight) {
  const std::string dir = TestTempDir(name);
  const auto model = train::ResolveAgainst(model_patch, train::RunDefaults().at("model"), "test model");
  EXPECT_TRUE(model.ok()) << model.status();
  const Json spec{{"name", name}, {"model", *model}, {"stages", {{{"name", "ae"}, {"kind", "ae_pretrain"}},
                                                               {{"name", "main"}, {"kind", kind}}}}};
  EXPECT_TRUE(MakeDirs(dir + "/checkpoints").ok());
  EXPECT_TRUE(WriteFileAtomically(dir + "/spec.json", spec.dump(2)).ok());
  torch::serialize::OutputArchive archive;
  archive.write("best_names", c10::IValue(c10::List<std::string>({"w"})));
  archive.write("best_tensors", c10::IValue(c10::List<at::Tensor>({weight})));
  std::ostringstream bytes;
  archive.save_to(bytes);
  EXPECT_TRUE(WriteFileAtomically(dir + "/checkpoints/1_main.final.pt", bytes.str()).ok());
  return dir;
}

TEST(RunBackboneTest, CarnetStageWithTheRunsModelOptions) {
  const at::Tensor w = torch::arange(6, torch::kFloat32);
  const std::string dir =
      FakeRun("carnet", {{"architecture", "ae_64_64"}, {"ms_ssim_levels", 3}, {"rnn", "lstm"}, {"sensors", true}}, "imitation", w);
  const auto b = LoadRunBackbone(dir, "main");
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->kind, BackboneKind::kCarnet);
  EXPECT_EQ(b->architecture, "ae_64_64");
  EXPECT_EQ(b->options.recurrent, models::RecurrentKind::kLstm);
  ASSERT_EQ(b->weights.count("w"), 1u);
  EXPECT_TRUE(torch::equal(b->weights.at("w"), w));
}

TEST(RunBackboneTest, WorldModelsStageWithItsRnnWidth) {
  const std::string dir = FakeRun("wm", {{"actions", true}, {"wm_rnn_hidden", 32}}, "wm_mdnrnn", torch::zeros({2}));
  const auto b = LoadRunBackbone(dir, "main");
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->kind, BackboneKind::kWorldModels);
  EXPECT_EQ(b->architecture, train::RunDefaults().at("model").at("architecture").get<std::string>());
  EXPECT_EQ(b->options.wm_rnn_hidden, 32);
  EXPECT_EQ(b->options.wm_gaussians, BackboneOptions().wm_gaussians);
  EXPECT_EQ(b->options.recurrent, models::RecurrentKind::kGru);
}

TEST(RunBackboneTest, RefusesWhatHoldsNoDqnBackbone) {
  const std::string dir = FakeRun("no_sensors", Json::object(), "carnet_joint", torch::zeros({2}));
  auto b = LoadRunBackbone(dir, "main");
  EXPECT_EQ(b.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(b.status().message().find("spec.json: model.sensors is false"), std::string::npos) << b.status();
  b = LoadRunBackbone(dir, "ae");
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("kind \"ae_pretrain\""), std::string::npos) << b.status();
  b = LoadRunBackbone(dir, "nope");
  EXPECT_EQ(b.status().code(), absl::StatusCode::kNotFound);
  const std::string bad = FakeRun("bad_rnn", {{"sensors", true}, {"rnn", "rnn"}}, "imitation", torch::zeros({2}));
  b = LoadRunBackbone(bad, "main");
  EXPECT_NE(b.status().message().find("model.rnn"), std::string::npos) << b.status();
}

}  // namespace
}  // namespace carnet::rl
