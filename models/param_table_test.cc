#include "models/param_table.h"

#include <map>

#include "gtest/gtest.h"

namespace carnet::models {
namespace {

TEST(ParamTable, SpecCountsHold) {
  const std::vector<ParamCount> counts = CountRows(CarnetParamRows());
  int with_spec = 0;
  for (const ParamCount& c : counts) {
    if (c.spec_count == 0) continue;
    ++with_spec;
    EXPECT_EQ(c.trainable, c.spec_count) << c.name << " " << c.input;
  }
  EXPECT_EQ(with_spec, 8);
}

TEST(ParamTable, SensorFusionAndActionRowsAddTheirLayers) {
  std::map<std::string, int64_t> at256;
  for (const ParamCount& c : CountRows(CarnetParamRows())) {
    if (c.input == "256x256") at256[c.name] = c.trainable;
  }
  const int64_t ae = at256.at("AE, latent 128");
  // W_s and the sensor head Linear(4,4) + GRU(132,132).
  EXPECT_EQ(at256.at("CARNet GRU + sensor fusion (132-d)"), ae + 20 + 20 + 3 * (132 * 264 + 2 * 132));
  // GRU(128+9 -> 128).
  EXPECT_EQ(at256.at("CARNet GRU + action conditioning (9)"), ae + 3 * (128 * 265 + 2 * 128));
}

TEST(ParamTable, Markdown) {
  const std::string table = MarkdownParamTable({{"AE, latent 128", "256x256", 296775, 296775},
                                                {"X", "64x64", 1234567, 0},
                                                {"Y", "64x64", 10, 11}});
  EXPECT_EQ(table,
            "| model | input | trainable parameters | SPEC |\n|---|---|---:|---:|\n"
            "| AE, latent 128 | 256x256 | 296,775 | = 296,775 |\n"
            "| X | 64x64 | 1,234,567 |  |\n"
            "| Y | 64x64 | 10 | **11** |\n");
}

}  // namespace
}  // namespace carnet::models
