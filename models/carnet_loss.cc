#include "models/carnet_loss.h"

#include <torch/types.h>

namespace carnet::models {

using torch::indexing::Slice;

CarnetLosses CarnetLoss(const CarnetOutput& out, const at::Tensor& frames, const at::Tensor& sensors,
                        const CarnetLossOptions& options) {
  const int64_t batch = frames.size(0), steps = frames.size(1);
  const double predictions = static_cast<double>(batch * (steps - 1));
  const at::Tensor next_frames = frames.index({Slice(), Slice(1, torch::indexing::None)});
  CarnetLosses l;
  auto image_loss = [&](const at::Tensor& predicted, const at::Tensor& target) {
    return options.image_loss == ImageLoss::kMse ? torch::mse_loss(predicted, target)
                                                 : losses::MsSsimLoss(predicted, target, options.ms_ssim);
  };
  l.ae = image_loss(out.recon_images, frames.flatten(0, 1));
  l.pred = image_loss(out.pred_images.flatten(0, 1), next_frames.flatten(0, 1));
  auto smooth_l1 = [&](const at::Tensor& predicted, const at::Tensor& target) {
    return torch::smooth_l1_loss(predicted, target, at::Reduction::Sum, /*beta=*/1.0) / predictions;
  };
  l.latent = smooth_l1(out.pred_latents, out.latents.index({Slice(), Slice(1, torch::indexing::None)}));
  const at::Tensor images = options.form == CarnetLossForm::kReference ? (l.ae + l.pred) / 2 : l.ae + l.pred;
  l.total = images + l.latent;
  if (out.pred_sensors.defined()) {
    TORCH_CHECK(sensors.defined(), "CarnetLoss: the model predicts sensors, so sensors must be given");
    l.sensors = smooth_l1(out.pred_sensors, sensors.index({Slice(), Slice(1, torch::indexing::None)}).to(
                                                out.pred_sensors.dtype()));
    l.total = l.total + l.sensors;
  }
  return l;
}

}  // namespace carnet::models
