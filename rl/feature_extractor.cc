#include "rl/feature_extractor.h"

#include <torch/nn.h>
#include <torch/utils.h>

namespace carnet::rl {
namespace {

class IdentityExtractor : public FeatureExtractor {
 public:
  explicit IdentityExtractor(int64_t dim) : dim_(dim) {}
  int64_t feature_dim() const override { return dim_; }
  at::Tensor Extract(const at::Tensor& obs) override { return obs.reshape({obs.size(0), -1}); }
  std::vector<at::Tensor> StateTensors() const override { return {}; }

 private:
  int64_t dim_;
};

class ModuleExtractor : public FeatureExtractor {
 public:
  ModuleExtractor(std::shared_ptr<torch::nn::Module> module, std::function<at::Tensor(const at::Tensor&)> forward,
                  int64_t dim)
      : module_(std::move(module)), forward_(std::move(forward)), dim_(dim) {
    module_->eval();
    for (at::Tensor& p : module_->parameters()) p.set_requires_grad(false);
  }
  int64_t feature_dim() const override { return dim_; }
  at::Tensor Extract(const at::Tensor& obs) override {
    torch::NoGradGuard no_grad;
    module_->eval();  // again: a caller may have switched it to training
    return forward_(obs);
  }
  std::vector<at::Tensor> StateTensors() const override {
    std::vector<at::Tensor> all = module_->parameters();
    for (const at::Tensor& b : module_->buffers()) all.push_back(b);
    return all;
  }

 private:
  std::shared_ptr<torch::nn::Module> module_;
  std::function<at::Tensor(const at::Tensor&)> forward_;
  int64_t dim_;
};

}  // namespace

std::shared_ptr<FeatureExtractor> MakeIdentityExtractor(int64_t feature_dim) {
  return std::make_shared<IdentityExtractor>(feature_dim);
}

std::shared_ptr<FeatureExtractor> MakeModuleExtractor(std::shared_ptr<torch::nn::Module> module,
                                                      std::function<at::Tensor(const at::Tensor&)> forward,
                                                      int64_t feature_dim) {
  return std::make_shared<ModuleExtractor>(std::move(module), std::move(forward), feature_dim);
}

}  // namespace carnet::rl
