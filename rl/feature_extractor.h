// The frozen backbone under the DQN head: a function from a batch of stored
// observations to feature vectors that never learns. CARNet (encoder + GRU),
// World Models (VAE + MDN-RNN) and the identity (for tests, or when the
// observation pipeline already stores the backbone's features) all fit it.
#ifndef CARNET_RL_FEATURE_EXTRACTOR_H_
#define CARNET_RL_FEATURE_EXTRACTOR_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <ATen/core/Tensor.h>

namespace torch::nn {
class Module;
}  // namespace torch::nn

namespace carnet::rl {

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  virtual int64_t feature_dim() const = 0;
  // Features [B, feature_dim] of float observations [B, obs...]. Called
  // without gradients; must leave every parameter and buffer as it was.
  virtual at::Tensor Extract(const at::Tensor& obs) = 0;
  // Every parameter and buffer, so callers can check the backbone is frozen.
  virtual std::vector<at::Tensor> StateTensors() const = 0;
};

// Flattens [B, ...] to [B, dim]: the observations are the features.
std::shared_ptr<FeatureExtractor> MakeIdentityExtractor(int64_t feature_dim);

// Wraps a trained module: puts it in eval mode (BatchNorm uses its running
// statistics and updates nothing), turns off requires_grad on its
// parameters, and calls `forward` under NoGradGuard.
std::shared_ptr<FeatureExtractor> MakeModuleExtractor(std::shared_ptr<torch::nn::Module> module,
                                                      std::function<at::Tensor(const at::Tensor&)> forward,
                                                      int64_t feature_dim);

}  // namespace carnet::rl

#endif  // CARNET_RL_FEATURE_EXTRACTOR_H_
