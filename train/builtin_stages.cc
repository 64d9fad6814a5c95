#include "train/builtin_stages.h"

#include <cstdio>
#include <cstdlib>

#include "train/toy_stage.h"

namespace carnet::train {

const StageRegistry& BuiltinStages() {
  static const StageRegistry* registry = [] {
    auto* r = new StageRegistry;
    for (const absl::Status& s : {RegisterToyStages(*r)}) {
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
