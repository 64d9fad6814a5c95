#include "models/flops.h"

namespace carnet::models {
namespace {

// Runs the spatial sizes through `layers` from `side`, adding their FLOPs.
int64_t SectionFlops(const std::vector<LayerSpec>& layers, int* side) {
  int64_t flops = 0;
  for (const LayerSpec& l : layers) {
    const int64_t in = *side;
    switch (l.kind) {
      case LayerKind::kConv:
      case LayerKind::kAttention: {
        const int64_t out = (in + 2 * l.padding - l.kernel) / l.stride + 1;
        // Attention: query, key and value projections of kernel size 1 plus
        // a kernel x kernel weighted sum per value channel (SPEC 1.2), about
        // a convolution's cost; counted as one.
        flops += 2LL * l.in * l.out * l.kernel * l.kernel * out * out;
        *side = static_cast<int>(out);
        break;
      }
      case LayerKind::kConvTranspose: {
        const int64_t out = (in - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding;
        // Every input position scatters kernel x kernel x out products.
        flops += 2LL * l.in * l.out * l.kernel * l.kernel * in * in;
        *side = static_cast<int>(out);
        break;
      }
      case LayerKind::kBatchNorm:
      case LayerKind::kReLU:
        break;
    }
  }
  return flops;
}

}  // namespace

AutoencoderFlops ForwardFlops(const Architecture& arch) {
  AutoencoderFlops f;
  int side = arch.input_size;
  f.encoder = SectionFlops(arch.pre, &side) + SectionFlops(arch.encoder, &side);
  int latent_side = 1;
  f.decoder = SectionFlops(arch.decoder, &latent_side);
  return f;
}

int64_t JointStepFlopsPerWindow(const Architecture& arch, int frames, bool lstm) {
  const AutoencoderFlops f = ForwardFlops(arch);
  const int64_t d = arch.latent_dim();
  const int64_t gates = lstm ? 4 : 3;
  const int64_t recurrent = 2 * gates * (d * d + d * d) * (frames - 1);  // input and hidden products per step
  const int64_t forward = frames * f.encoder + (2LL * frames - 1) * f.decoder + recurrent;
  return 3 * forward;
}

}  // namespace carnet::models
