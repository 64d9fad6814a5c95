#include "train/health.h"

#include <torch/types.h>

namespace carnet::train {

double ReconstructionSpread(const at::Tensor& reconstructions, const at::Tensor& inputs) {
  TORCH_CHECK(reconstructions.sizes() == inputs.sizes() && inputs.dim() == 4 && inputs.size(0) >= 2,
              "ReconstructionSpread: two (N >= 2, C, H, W) batches of one shape, got ", reconstructions.sizes(),
              " and ", inputs.sizes());
  auto spread = [](const at::Tensor& t) { return t.to(torch::kDouble).std(0, /*unbiased=*/false).mean().item<double>(); };
  const double own = spread(inputs);
  return own > 0 ? spread(reconstructions) / own : 0.0;
}

std::vector<HealthCheck> ClassifierHealth(const Json& best) {
  if (!best.contains("val_majority_rate") || !best.contains("val_accuracy")) return {};
  return {{"accuracy_over_majority",
           best.at("val_accuracy").get<double>() - best.at("val_majority_rate").get<double>(), 1.0, true,
           "validation accuracy minus the validation split's majority-class rate, points; a constant "
           "classifier scores 0"}};
}

}  // namespace carnet::train
