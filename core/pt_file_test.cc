#include "core/pt_file.h"

#include <stdlib.h>
#include <torch/torch.h>

#include <fstream>

#include "gtest/gtest.h"

namespace carnet {
namespace {

const char kFixture[] = "external/shared/golden/ae_256_64.pt";

TEST(PtFile, LoadsGoldenFixture) {
  auto dict = LoadTensorDict(kFixture);
  ASSERT_TRUE(dict.ok()) << dict.status();
  const at::Tensor& input = dict->at("input");
  EXPECT_EQ(input.sizes(), (std::vector<int64_t>{2, 1, 256, 256}));
  EXPECT_EQ(input.scalar_type(), torch::kFloat32);
  EXPECT_EQ(dict->at("param.encoder.0.weight").sizes(), (std::vector<int64_t>{2, 1, 3, 3}));
  // SPEC 1.1: the latent-64 autoencoder has 120,915 parameters.
  EXPECT_EQ(dict->at("num_params").item<int64_t>(), 120915);
}

TEST(PtFile, RoundTripIsBitwise) {
  const std::string path = std::string(getenv("TEST_TMPDIR")) + "/rt.pt";
  TensorDict d;
  d["a"] = torch::randn({3, 4});
  d["b.c"] = torch::arange(10, torch::kInt64);
  ASSERT_TRUE(SaveTensorDict(path, d).ok());
  auto back = LoadTensorDict(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_TRUE(torch::equal(back->at("a"), d["a"]));
  EXPECT_TRUE(torch::equal(back->at("b.c"), d["b.c"]));
}

TEST(PtFile, BadFilesAreClearErrors) {
  auto missing = LoadTensorDict("no/such/file.pt");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no/such/file.pt"), std::string::npos);

  const std::string path = std::string(getenv("TEST_TMPDIR")) + "/corrupt.pt";
  std::ofstream(path) << "this is not a zip file";
  auto corrupt = LoadTensorDict(path);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.status().message().find("corrupt.pt"), std::string::npos);

  TensorDict d;
  EXPECT_EQ(GetTensor(d, "latent", "f.pt").status().message(), "f.pt: no key 'latent'");
}

}  // namespace
}  // namespace carnet
