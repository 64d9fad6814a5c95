// CARNet's three stage kinds (SPEC 3), on a recorded dataset:
//   ae_pretrain   the autoencoder alone on single frames of every camera
//                 (options.cameras: [] = all of the dataset), 1 - MS-SSIM
//                 (or MSE with model.image_loss "mse"). Model: models::Autoencoder.
//   carnet_joint  autoencoder + GRU/LSTM on windows of data.cameras, the
//                 CARNet loss (models/carnet_loss.h), nothing frozen; warm
//                 starts from an ae_pretrain ("autoencoder.") or another
//                 carnet_joint (sim-to-real). Model: models::Carnet.
//   imitation     the controller MLP on the frozen CARNet's last two
//                 predicted states, cross-entropy against the window's action
//                 class, selected by validation accuracy; warm starts its
//                 backbone from a carnet_joint ("backbone.").
// Every kind takes options.dataset ("" = the run's data.dataset), so a
// pipeline can pre-train on one domain and fine-tune on another. With
// model.sensors the sensors (speed / 23) enter the recurrent state; with
// model.actions the previous action's one-hot enters its input.
#ifndef CARNET_TRAIN_CARNET_STAGES_H_
#define CARNET_TRAIN_CARNET_STAGES_H_

#include "absl/status/status.h"
#include "train/stage.h"

namespace carnet::train {

absl::Status RegisterCarnetStages(StageRegistry& registry);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_CARNET_STAGES_H_
