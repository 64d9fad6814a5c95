// The World Models baseline's three stage kinds (SPEC 1.5), trained one
// after another on one baselines/world_models WorldModel, each earlier part
// frozen (the engine freezes FrozenPrefixes(stage) and checks they stay
// bitwise unchanged):
//   wm_vae         the VAE on single frames of every camera (options.cameras:
//                  [] = all), reconstruction (1 - MS-SSIM, or MSE) + kl_weight * KL.
//   wm_mdnrnn      the MDN-RNN on windows: -log p(z_{t+1} | z_<=t, c_<=t) with
//                  z drawn from the frozen VAE.
//   wm_controller  the controller MLP on [z_{T-2}, h after it] (ControllerFeatures: the four seen frames), cross-entropy
//                  against the window's action class, selected by accuracy.
// The conditioning c_t is the previous action's one-hot with model.actions
// (as for RL, SPEC 4), else the sensors with model.sensors, else nothing.
// Each kind warm starts from the previous one with init_from (the whole
// WorldModel's weights) and takes options.dataset like the CARNet kinds.
// Random draws (reparameterisation, target z) come from torch's default
// generator, which the engine seeds per stage and checkpoints.
#ifndef CARNET_TRAIN_WORLD_MODEL_STAGES_H_
#define CARNET_TRAIN_WORLD_MODEL_STAGES_H_

#include "absl/status/status.h"
#include "train/stage.h"

namespace carnet::train {

absl::Status RegisterWorldModelStages(StageRegistry& registry);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_WORLD_MODEL_STAGES_H_
