#include "models/batch_norm_kernel.h"

#include "models/batch_norm_kernel_variants.h"

namespace carnet::models::bn_kernel {

const Loops& LoopsFor(KernelVariant variant) {
  return variant == KernelVariant::kAvx2 ? avx2::kLoops : generic::kLoops;
}

}  // namespace carnet::models::bn_kernel
