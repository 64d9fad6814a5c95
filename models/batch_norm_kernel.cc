#include "models/batch_norm_kernel.h"

#include "core/cpu_isa.h"
#include "models/batch_norm_kernel_variants.h"

namespace carnet::models::bn_kernel {

Isa BestIsa() { return MaxCpuIsa() >= CpuIsa::kAvx2 ? Isa::kAvx2 : Isa::kGeneric; }

const Loops& LoopsFor(Isa isa) { return isa == Isa::kAvx2 ? avx2::kLoops : generic::kLoops; }

}  // namespace carnet::models::bn_kernel
