#include "train/builtin_stages.h"

#include <cstdio>
#include <cstdlib>

#include "train/carnet_stages.h"
#include "train/toy_stage.h"
#include "train/world_model_stages.h"

namespace carnet::train {

const StageRegistry& BuiltinStages() {
  static const StageRegistry* registry = [] {
    auto* r = new StageRegistry;
    for (const absl::Status& s : {RegisterToyStages(*r), RegisterCarnetStages(*r), RegisterWorldModelStages(*r)}) {
      if (!s.ok()) {
        std::fprintf(stderr, "stage registry: %s\n", s.ToString().c_str());
        std::abort();
      }
    }
    return r;
  }();
  return *registry;
}

}  // namespace carnet::train
