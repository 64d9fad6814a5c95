#include "models/batch_norm_kernel.h"

#include "models/batch_norm_kernel_variants.h"

namespace carnet::models::bn_kernel {

const Loops& LoopsFor(KernelVariant variant) {
  switch (variant) {
    case KernelVariant::kAvx512: return avx512::kLoops;
    case KernelVariant::kAvx2: return avx2::kLoops;
    case KernelVariant::kGeneric: break;
  }
  return generic::kLoops;
}

}  // namespace carnet::models::bn_kernel
