// The convolutional autoencoder of SPEC 1.1 (and 1.2 with a `pre:` section),
// built from an Architecture. Submodules are Sequentials named `pre`,
// `encoder` and `decoder` whose children are numbered like the reference's
// (every conv, BN and ReLU takes one index), so the reference state dict
// maps by name: encoder.<i>.* is encoder.<i>.*, attention_conv.<i>.* is
// pre.<i>.* (see state_dict.h).
#ifndef CARNET_MODELS_AUTOENCODER_H_
#define CARNET_MODELS_AUTOENCODER_H_

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/pimpl.h>

#include "models/architecture.h"

namespace carnet::models {

class AutoencoderImpl : public torch::nn::Module {
 public:
  // `arch` must be valid (ValidateArchitecture); parsed ones are.
  explicit AutoencoderImpl(Architecture arch);

  // (N, C, H, W) -> (N, L): the encoder output after its final BN + ReLU.
  at::Tensor Encode(const at::Tensor& images);
  // (N, L) -> (N, 1, H, W); the latent is reshaped to (L, 1, 1). No sigmoid.
  at::Tensor Decode(const at::Tensor& latents);
  // Decode(Encode(images)).
  at::Tensor forward(const at::Tensor& images);

  const Architecture& architecture() const { return arch_; }
  int latent_dim() const { return arch_.latent_dim(); }

 private:
  Architecture arch_;
  torch::nn::Sequential pre_{nullptr}, encoder_{nullptr}, decoder_{nullptr};
};
TORCH_MODULE(Autoencoder);

// One layer of the notation as a module (Conv2d, ConvTranspose2d, attention,
// BatchNorm2d with momentum 0.1 and eps 1e-5, ReLU).
torch::nn::AnyModule MakeLayer(const LayerSpec& layer);

}  // namespace carnet::models

#endif  // CARNET_MODELS_AUTOENCODER_H_
