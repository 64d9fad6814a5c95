// Every stage kind the harness ships, registered by name: what //train:run
// and the experiments resolve run specs against.
#ifndef CARNET_TRAIN_BUILTIN_STAGES_H_
#define CARNET_TRAIN_BUILTIN_STAGES_H_

#include "train/stage.h"

namespace carnet::train {

const StageRegistry& BuiltinStages();

}  // namespace carnet::train

#endif  // CARNET_TRAIN_BUILTIN_STAGES_H_
