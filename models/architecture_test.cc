#include "models/architecture.h"

#include <stdlib.h>

#include <string>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::models {
namespace {

using ::testing::HasSubstr;

TEST(ParseLayers, ReadsSpecNotation) {
  auto layers = ParseLayers("C(1>2,3,2,1) BN2 R T(128>64,3,2,0,1) A(1>2, 3, 1, 1)");
  ASSERT_TRUE(layers.ok()) << layers.status();
  ASSERT_EQ(layers->size(), 5u);
  const LayerSpec& c = (*layers)[0];
  EXPECT_EQ(c.kind, LayerKind::kConv);
  EXPECT_EQ(c.in, 1);
  EXPECT_EQ(c.out, 2);
  EXPECT_EQ(c.kernel, 3);
  EXPECT_EQ(c.stride, 2);
  EXPECT_EQ(c.padding, 1);
  EXPECT_EQ((*layers)[1].kind, LayerKind::kBatchNorm);
  EXPECT_EQ((*layers)[1].out, 2);
  EXPECT_EQ((*layers)[2].kind, LayerKind::kReLU);
  const LayerSpec& t = (*layers)[3];
  EXPECT_EQ(t.kind, LayerKind::kConvTranspose);
  EXPECT_EQ(t.output_padding, 1);
  EXPECT_EQ(t.padding, 0);
  EXPECT_EQ((*layers)[4].kind, LayerKind::kAttention);
  EXPECT_EQ((*layers)[4].ToString(), "A(1>2,3,1,1)");
  EXPECT_EQ(t.ToString(), "T(128>64,3,2,0,1)");
}

TEST(ParseLayers, ErrorsNameTheToken) {
  auto bad = ParseLayers("C(1>2,3,2,1) BN2 X(3) R");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("token 2 'X(3)'"));
  auto short_args = ParseLayers("T(2>1,3,2,1)");
  ASSERT_FALSE(short_args.ok());
  EXPECT_THAT(std::string(short_args.status().message()), HasSubstr("'T(2>1,3,2,1)'"));
  EXPECT_THAT(std::string(short_args.status().message()), HasSubstr("expected 5 arguments"));
  auto bad_bn = ParseLayers("BNx");
  ASSERT_FALSE(bad_bn.ok());
  EXPECT_THAT(std::string(bad_bn.status().message()), HasSubstr("'BNx'"));
  auto bad_num = ParseLayers("C(1>a,3,2,1)");
  ASSERT_FALSE(bad_num.ok());
  EXPECT_THAT(std::string(bad_num.status().message()), HasSubstr("'a' is not"));
}

TEST(Builtins, AllParseAndRoundTrip) {
  const std::vector<std::string> names = BuiltinArchitectureNames();
  for (const char* expected : {"ae_256_64", "ae_256_128", "ae_256_256", "attention_ae_256_128", "ae_64_128",
                               "ae_64_64", "ae_64_256", "attention_ae_64_128"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const std::string& name : names) {
    auto arch = BuiltinArchitecture(name);
    ASSERT_TRUE(arch.ok()) << arch.status();
    auto again = ParseArchitecture(arch->ToString(), name);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(again->ToString(), arch->ToString());
  }
}

TEST(Builtins, LatentSizesAndQuirks) {
  auto a64 = BuiltinArchitecture("ae_256_64");
  auto a128 = BuiltinArchitecture("ae_256_128");
  auto a256 = BuiltinArchitecture("ae_256_256");
  auto att = BuiltinArchitecture("attention_ae_256_128");
  ASSERT_TRUE(a64.ok() && a128.ok() && a256.ok() && att.ok());
  EXPECT_EQ(a64->latent_dim(), 64);
  EXPECT_EQ(a128->latent_dim(), 128);
  EXPECT_EQ(a256->latent_dim(), 256);
  EXPECT_EQ(att->latent_dim(), 128);
  EXPECT_EQ(att->input_channels(), 1);
  EXPECT_EQ(att->pre.size(), 2u);
  // Layer indices match the reference state dict: encoder.6 is C(4>8), 7 BN8,
  // 8 the quirky C(8>8), 9 ReLU, 10 the second BN8.
  EXPECT_EQ(a256->encoder[7].ToString(), "BN8");
  EXPECT_EQ(a256->encoder[8].ToString(), "C(8>8,3,1,1)");
  EXPECT_EQ(a256->encoder[10].ToString(), "BN8");
  EXPECT_EQ(a256->decoder[9].ToString(), "BN64");
  EXPECT_EQ(a256->decoder[10].ToString(), "C(64>64,3,1,1)");
  EXPECT_EQ(a128->encoder.size(), 39u);
  EXPECT_EQ(a128->decoder.size(), 39u);
}

TEST(ParseArchitecture, ValidatesShapes) {
  auto wrong_channels = ParseArchitecture("name: x\ninput: 8\nenc: C(1>2,3,2,1) BN4 R\ndec: T(2>1,3,2,1,1)\n");
  ASSERT_FALSE(wrong_channels.ok());
  EXPECT_THAT(std::string(wrong_channels.status().message()), HasSubstr("enc: layer 1 'BN4'"));
  auto not_1x1 = ParseArchitecture("name: x\ninput: 8\nenc: C(1>2,3,2,1)\ndec: T(2>1,3,2,1,1)\n");
  ASSERT_FALSE(not_1x1.ok());
  EXPECT_THAT(std::string(not_1x1.status().message()), HasSubstr("4x4 map"));
  auto wrong_out = ParseArchitecture("name: x\ninput: 4\nenc: C(1>2,3,2,0)\ndec: T(2>1,3,2,0,1) C(1>1,3,2,1)\n");
  ASSERT_FALSE(wrong_out.ok());
  EXPECT_THAT(std::string(wrong_out.status().message()), HasSubstr("expected 1 channel at 4x4"));
  auto unknown_key = ParseArchitecture("name: x\nlatent: 3\n", "my.arch");
  ASSERT_FALSE(unknown_key.ok());
  EXPECT_THAT(std::string(unknown_key.status().message()), HasSubstr("my.arch: unknown key 'latent'"));
  auto tiny = ParseArchitecture("name: tiny # comment\ninput: 4\nenc: C(1>2,3,2,0)\n  BN2 R\ndec: T(2>1,3,2,0,1) BN1 R\n");
  ASSERT_TRUE(tiny.ok()) << tiny.status();
  EXPECT_EQ(tiny->name, "tiny");
  EXPECT_EQ(tiny->encoder.size(), 3u);
  EXPECT_EQ(tiny->latent_dim(), 2);
}

TEST(LoadArchitecture, FromBuiltinOrFile) {
  auto builtin = LoadArchitecture("ae_64_64");
  ASSERT_TRUE(builtin.ok()) << builtin.status();
  EXPECT_EQ(builtin->input_size, 64);
  const std::string path = TestTempDir("tiny.arch");
  ASSERT_TRUE(WriteFileAtomically(path, "name: tiny\ninput: 4\nenc: C(1>3,3,2,0) BN3 R\ndec: T(3>1,3,2,0,1)\n").ok());
  auto from_file = LoadArchitecture(path);
  ASSERT_TRUE(from_file.ok()) << from_file.status();
  EXPECT_EQ(from_file->latent_dim(), 3);
  auto missing = LoadArchitecture("no_such_arch");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("ae_256_128"));
}

}  // namespace
}  // namespace carnet::models
