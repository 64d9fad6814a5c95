// The texts of the architectures shipped with the harness (see
// architecture.h for the format). Data only: adding one is adding a string.
#ifndef CARNET_MODELS_BUILTIN_ARCHITECTURES_H_
#define CARNET_MODELS_BUILTIN_ARCHITECTURES_H_

#include <vector>

namespace carnet::models {

// Each text carries its own `name:`.
const std::vector<const char*>& BuiltinArchitectureTexts();

}  // namespace carnet::models

#endif  // CARNET_MODELS_BUILTIN_ARCHITECTURES_H_
