// The kernel for the baseline instruction set of the build.
#define CARNET_KERNEL_NS generic
#include "losses/ms_ssim_kernel_body.inc"
