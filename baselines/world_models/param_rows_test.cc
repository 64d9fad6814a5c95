#include "baselines/world_models/param_rows.h"

#include <torch/types.h>

#include "gtest/gtest.h"
#include "models/state_dict.h"

namespace carnet::world_models {
namespace {

TEST(ParamRows, WorldModelsCountsFollowSpec15) {
  // VAE 296,775 + 2 x Linear(128,128) = 329,799; MDN-RNN LSTM(128->256) +
  // Linear(256 -> (2*128+1)*5) = 725,509; controller 384>128>128>64>9 = 74,633.
  int64_t total = 0;
  for (const auto& row : WorldModelsParamTableRows()) {
    if (row.name == "World Models (VAE + MDN-RNN + controller)" && row.input == "256x256") {
      total = models::CountParameters(*row.make(), /*trainable_only=*/false);
    }
  }
  EXPECT_EQ(total, 329799 + 725509 + 74633);
}

TEST(ParamRows, RatioLineStatesBothCounts) {
  const std::string text = CarnetWorldModelsRatio();
  // CARNet-128 with its controller: 395,847 + 58,249 = 454,096.
  EXPECT_NE(text.find("with controllers: 1129941 / 454096 = 2.49x"), std::string::npos) << text;
  EXPECT_NE(text.find("1055308 / 395847 = 2.67x"), std::string::npos) << text;
}

}  // namespace
}  // namespace carnet::world_models
