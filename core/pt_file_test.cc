#include "core/pt_file.h"

#include <stdlib.h>
#include <torch/torch.h>

#include <fstream>
#include <iterator>
#include <string>

#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet {
namespace {

const char kFixture[] = "testdata/golden/ae_256_64.pt";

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
  const std::string path = TestTempDir("rt.pt");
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

  const std::string path = TestTempDir("corrupt.pt");
  std::ofstream(path) << "this is not a zip file";
  auto corrupt = LoadTensorDict(path);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.status().message().find("corrupt.pt"), std::string::npos);

  TensorDict d;
  EXPECT_EQ(GetTensor(d, "latent", "f.pt").status().message(), "f.pt: no key 'latent'");
}

// A saved two-tensor file with `from` replaced by `to` in its (stored,
// uncompressed) pickle; LibTorch's reader does not check the zip's CRCs.
std::string PatchedFile(const std::string& name, const std::string& from, const std::string& to) {
  const std::string path = TestTempDir(name);
  TensorDict d;
  d["a"] = torch::zeros({2});
  d["b"] = torch::ones({3});
  EXPECT_TRUE(SaveTensorDict(path, d).ok());
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = bytes.find(from);
  EXPECT_NE(at, std::string::npos) << "the saved pickle has no " << from;
  if (at != std::string::npos) bytes.replace(at, from.size(), to);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

TEST(PtFile, RefusesAPickleThatPopsMoreThanItPushed) {
  // restore_type_tag's argument tuple built over one item instead of two:
  // LibTorch's unpickler would pop an empty stack (found by pt_file_fuzz).
  const std::string path = PatchedFile("underflow.pt", std::string("restore_type_tag\nq\x00}", 20),
                                       std::string("restore_type_tag\nq\x00\x86", 20));
  auto loaded = LoadTensorDict(path);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("corrupt pickle"), std::string::npos) << loaded.status();
  EXPECT_NE(loaded.status().message().find("pops 2 items, 1 are above the MARK"), std::string::npos)
      << loaded.status();
}

TEST(PtFile, RefusesAGetOfAMemoEntryNeverPut) {
  const std::string path = PatchedFile("memo.pt", std::string("h\x02", 2), std::string("h\x3f", 2));
  auto loaded = LoadTensorDict(path);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("gets memo entry 63, which was never put"), std::string::npos)
      << loaded.status();
}

}  // namespace
}  // namespace carnet
