#include "tools/parity.h"

#include <stdlib.h>
#include <torch/types.h>

#include <map>

#include "absl/strings/match.h"
#include "core/atomic_file.h"
#include "core/pt_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::tools {
namespace {

const char kGolden[] = "testdata/golden";

TEST(FixtureKind, FromFileName) {
  EXPECT_EQ(FixtureKind("ae_256_64.pt"), "ae");
  EXPECT_EQ(FixtureKind("attention_ae_256_128.pt"), "attention_ae");
  EXPECT_EQ(FixtureKind("carnet_lstm_128.pt"), "carnet_lstm");
  EXPECT_EQ(FixtureKind("imitation_controller.pt"), "imitation_controller");
  EXPECT_EQ(FixtureKind("ms_ssim.pt"), "ms_ssim");
  EXPECT_EQ(FixtureKind("README.md"), "");
  EXPECT_EQ(FixtureKind("other.pt"), "");
}

TEST(CheckFixtureDir, SharedGoldenAllPass) {
  auto checks = CheckFixtureDir(kGolden);
  ASSERT_TRUE(checks.ok()) << checks.status();
  std::map<std::string, int> per_file;
  for (const ParityCheck& c : *checks) {
    EXPECT_TRUE(c.pass) << FormatCheck(c);
    EXPECT_FALSE(c.why.empty()) << FormatCheck(c);  // every check says which tolerance and why
    if (absl::EndsWith(c.output, "_train")) {
      EXPECT_NE(c.why.find("train-mode"), std::string::npos) << c.why;
    }
    ++per_file[c.file];
  }
  // Eight files; every output the README lists is compared.
  EXPECT_EQ(per_file.size(), 8u);
  EXPECT_EQ(per_file["ae_256_128.pt"], 5);         // num_params, latent, recon, *_train
  EXPECT_EQ(per_file["attention_ae_256_128.pt"], 3);
  EXPECT_EQ(per_file["carnet_gru_128.pt"], 9);     // num_params, 4 tensors, 4 losses
  EXPECT_EQ(per_file["carnet_lstm_128.pt"], 9);
  EXPECT_EQ(per_file["imitation_controller.pt"], 2);
  EXPECT_EQ(per_file["ms_ssim.pt"], 6);          // reference and default implementations
}

TEST(CheckFixtureFile, ReadsExpectationsFromTheFile) {
  // A copy of a fixture with one expected value moved by 1e-3 and a wrong
  // parameter count must fail exactly those checks.
  auto dict = LoadTensorDict(std::string(kGolden) + "/ae_256_64.pt");
  ASSERT_TRUE(dict.ok());
  (*dict)["latent"] = dict->at("latent").clone();
  (*dict)["latent"].index_put_({0, 3}, dict->at("latent").index({0, 3}) + 1e-3);
  (*dict)["num_params"] = torch::tensor(int64_t{120916});
  const std::string path = TestTempDir("ae_256_64.pt");
  ASSERT_TRUE(SaveTensorDict(path, *dict).ok());
  std::map<std::string, bool> pass;
  for (const ParityCheck& c : CheckFixtureFile(path)) pass[c.output] = c.pass;
  EXPECT_FALSE(pass.at("latent"));
  EXPECT_FALSE(pass.at("num_params"));
  EXPECT_TRUE(pass.at("recon"));
  EXPECT_TRUE(pass.at("latent_train"));
}

TEST(CheckFixtureFile, UnrunnableFileIsOneFailure) {
  const std::string path = TestTempDir("ae_999_7.pt");
  ASSERT_TRUE(SaveTensorDict(path, {{"input", torch::zeros({1, 1, 999, 999})}}).ok());
  const std::vector<ParityCheck> checks = CheckFixtureFile(path);
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_FALSE(checks[0].pass);
  EXPECT_NE(checks[0].note.find("decoder.0.weight"), std::string::npos) << checks[0].note;
}

}  // namespace
}  // namespace carnet::tools
