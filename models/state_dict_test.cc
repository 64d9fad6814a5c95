#include "models/state_dict.h"

#include <stdlib.h>
#include <torch/types.h>
#include <torch/utils.h>

#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "models/autoencoder.h"
#include "models/testing.h"

namespace carnet::models {
namespace {

using ::testing::HasSubstr;

Autoencoder MakeAe(const std::string& name) { return Autoencoder(*BuiltinArchitecture(name)); }

TEST(MapName, RewritesAttentionStemAnywhere) {
  EXPECT_EQ(MapName("attention_conv.0.rel_h", ReferenceNameRules()), "pre.0.rel_h");
  EXPECT_EQ(MapName("autoencoder.attention_conv.1.weight", ReferenceNameRules()), "autoencoder.pre.1.weight");
  EXPECT_EQ(MapName("encoder.3.weight", ReferenceNameRules()), "encoder.3.weight");
  EXPECT_EQ(MapName("my_attention_conv.0.x", ReferenceNameRules()), "my_attention_conv.0.x");
}

TEST(LoadStateDict, NamesMissingUnexpectedAndMismatched) {
  Autoencoder ae = MakeAe("ae_256_64");
  TensorDict state = SubDict(LoadGolden("ae_256_128"), "param.");  // the wrong latent size
  state.erase("encoder.1.running_var");
  const absl::Status status = LoadStateDict(*ae, state, ReferenceNameRules(), "ae_256_128.pt");
  ASSERT_FALSE(status.ok());
  const std::string msg(status.message());
  EXPECT_THAT(msg, HasSubstr("ae_256_128.pt"));
  EXPECT_THAT(msg, HasSubstr("shape mismatches: decoder.0.bias (64) vs ours (48)"));
  EXPECT_THAT(msg, HasSubstr("unexpected keys: decoder.33.bias"));
  EXPECT_THAT(msg, HasSubstr("missing keys: encoder.1.running_var"));
  // Nothing was copied: all or nothing.
  TensorDict fresh = ModuleStateDict(*ae);
  EXPECT_FALSE(torch::equal(fresh.at("encoder.0.bias"), state.at("encoder.0.bias")));
}

TEST(LoadReferenceFile, FixtureAndSubtree) {
  Autoencoder ae = MakeAe("ae_256_128");
  ASSERT_TRUE(LoadReferenceFile(*ae, "testdata/golden/ae_256_128.pt").ok());
  TensorDict golden = LoadGolden("ae_256_128");
  EXPECT_TRUE(torch::equal(ModuleStateDict(*ae).at("decoder.37.running_var"),
                           golden.at("param.decoder.37.running_var")));
  // The autoencoder inside a CARNet fixture.
  Autoencoder inner = MakeAe("ae_256_128");
  const absl::Status status = LoadReferenceFile(*inner, "testdata/golden/carnet_gru_128.pt", "autoencoder.");
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_TRUE(torch::equal(ModuleStateDict(*inner).at("encoder.0.weight"),
                           LoadGolden("carnet_gru_128").at("param.autoencoder.encoder.0.weight")));
}

TEST(Checkpoint, RoundTripIsBitwise) {
  torch::manual_seed(3);
  Autoencoder a = MakeAe("ae_64_64");
  {
    torch::NoGradGuard no_grad;
    a->forward(torch::rand({2, 1, 64, 64}));  // moves the BN running statistics
  }
  const std::string path = TestTempDir("ae.pt");
  ASSERT_TRUE(SaveCheckpoint(*a, path).ok());
  torch::manual_seed(4);
  Autoencoder b = MakeAe("ae_64_64");
  ASSERT_TRUE(LoadCheckpoint(*b, path).ok());
  const TensorDict sa = ModuleStateDict(*a), sb = ModuleStateDict(*b);
  ASSERT_EQ(sa.size(), sb.size());
  for (const auto& [name, t] : sa) EXPECT_TRUE(torch::equal(t, sb.at(name))) << name;
  Autoencoder other = MakeAe("ae_64_128");
  EXPECT_FALSE(LoadCheckpoint(*other, path).ok());
}

TEST(CountParameters, TrainableOnly) {
  Autoencoder ae = MakeAe("ae_256_128");
  EXPECT_EQ(CountParameters(*ae), 296775);
  int64_t decoder = 0;
  for (auto& item : ae->named_parameters()) {
    if (item.key().rfind("decoder.", 0) == 0) {
      decoder += item.value().numel();
      item.value().set_requires_grad(false);
    }
  }
  EXPECT_GT(decoder, 0);
  EXPECT_EQ(CountParameters(*ae), 296775 - decoder);
  EXPECT_EQ(CountParameters(*ae, /*trainable_only=*/false), 296775);
}

}  // namespace
}  // namespace carnet::models
