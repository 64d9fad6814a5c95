// The batch-norm loops for the baseline instruction set of the build.
#define CARNET_KERNEL_NS generic
#include "models/batch_norm_kernel_body.inc"
