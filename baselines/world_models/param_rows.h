// The World Models baseline's rows for the parameter table
// (models/param_table.h, printed by //tools:param_count), and the CARNet /
// World Models ratio the paper states ("about 2.5x fewer parameters", Sec. V).
#ifndef CARNET_BASELINES_WORLD_MODELS_PARAM_ROWS_H_
#define CARNET_BASELINES_WORLD_MODELS_PARAM_ROWS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "models/param_table.h"

namespace carnet::world_models {

// VAE, MDN-RNN (unconditioned and with the 9-action one-hot), controller and
// the whole model, at latent 128 for 256x256 and for the 64x64 profile.
std::vector<models::ParamRow> WorldModelsParamTableRows();

// Full imitation models (WM: VAE + MDN-RNN + controller; CARNet: AE + GRU +
// controller head) and the world models alone, latent 128, 256x256.
struct CarnetWorldModelsCounts {
  int64_t wm_full = 0, carnet_full = 0;    // with controllers
  int64_t wm_world = 0, carnet_world = 0;  // without
  double full_ratio() const { return static_cast<double>(wm_full) / carnet_full; }
  double world_ratio() const { return static_cast<double>(wm_world) / carnet_world; }
};
CarnetWorldModelsCounts CountCarnetAndWorldModels();

// Two lines comparing the full imitation models (WM: VAE + MDN-RNN +
// controller; CARNet: AE + GRU + controller head) and the world models alone
// (without controllers), latent 128, 256x256: both counts and WM / CARNet.
std::string CarnetWorldModelsRatio();

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_PARAM_ROWS_H_
