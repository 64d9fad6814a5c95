// The backbone of a finished //train:run directory: which backbone a stage
// holds (from its kind), the model options it was trained with (the run's
// spec.json, read as train/ reads it) and its best weights. What
// //rl:train_dqn and anything else that acts with a trained model load.
#ifndef CARNET_RL_RUN_BACKBONE_H_
#define CARNET_RL_RUN_BACKBONE_H_

#include <string>

#include "absl/status/statusor.h"
#include "core/pt_file.h"
#include "rl/driving_backbone.h"

namespace carnet::rl {

struct RunBackbone {
  BackboneKind kind = BackboneKind::kCarnet;
  std::string architecture;  // the run's model.architecture
  BackboneOptions options;   // the run's model.rnn, wm_rnn_hidden, wm_gaussians
  TensorDict weights;        // the stage's best-epoch weights
};

// Stage `stage` of the finished run in `run_dir`: a World Models stage
// (kind wm_*) or a CARNet one (carnet_joint, imitation). Refused: another
// kind, an unknown stage, and a backbone trained without the conditioning
// DQN feeds it (model.sensors for CARNet, model.actions for World Models,
// SPEC 4). Errors name spec.json and the key.
absl::StatusOr<RunBackbone> LoadRunBackbone(const std::string& run_dir, const std::string& stage);

}  // namespace carnet::rl

#endif  // CARNET_RL_RUN_BACKBONE_H_
