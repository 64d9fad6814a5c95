// The batch-norm loops compiled once per instruction set
// (batch_norm_kernel_body.inc).
#ifndef CARNET_MODELS_BATCH_NORM_KERNEL_VARIANTS_H_
#define CARNET_MODELS_BATCH_NORM_KERNEL_VARIANTS_H_

#include "models/batch_norm_kernel.h"

namespace carnet::models::bn_kernel {
namespace generic {
extern const Loops kLoops;
}  // namespace generic
namespace avx2 {
extern const Loops kLoops;
}  // namespace avx2
namespace avx512 {
extern const Loops kLoops;
}  // namespace avx512
}  // namespace carnet::models::bn_kernel

#endif  // CARNET_MODELS_BATCH_NORM_KERNEL_VARIANTS_H_
