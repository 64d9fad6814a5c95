// The CARNet training loss (SPEC 1.3), all intermediate predictions included:
//   L_ae   = 1 - mean MS-SSIM over the B*T reconstructions,
//   L_pred = 1 - mean MS-SSIM over the B*(T-1) predicted frames vs frames 1..T-1,
//   L_lat  = smooth_l1(pred_latents, latents[:, 1:], beta 1, sum) / (B*(T-1)),
//   L_sens = the same for predicted vs given sensors (sensor fusion only).
// Reference form (the authors' code, default): (L_ae + L_pred) / 2 + L_lat (+ L_sens).
// Paper form (eq. 5): L_ae + L_pred + L_lat (+ L_sens).
// Target latents are not detached (the reference does not).
#ifndef CARNET_MODELS_CARNET_LOSS_H_
#define CARNET_MODELS_CARNET_LOSS_H_

#include <ATen/core/Tensor.h>

#include "losses/ms_ssim.h"
#include "models/carnet.h"

namespace carnet::models {

enum class CarnetLossForm { kReference, kPaper };

// The image terms' measure: 1 - MS-SSIM (the paper) or the mean squared
// error over pixels (the loss ablation, paper Sec. IV-C).
enum class ImageLoss { kMsSsim, kMse };

struct CarnetLossOptions {
  CarnetLossForm form = CarnetLossForm::kReference;
  ImageLoss image_loss = ImageLoss::kMsSsim;
  losses::MsSsimOptions ms_ssim;  // 5 levels at 256x256; fewer for small images
};

struct CarnetLosses {
  at::Tensor ae, pred, latent, sensors, total;  // 0-d; sensors undefined without sensor fusion
};

// `frames` (B, T, 1, H, W) and `sensors` (B, T, S) are the model's inputs.
CarnetLosses CarnetLoss(const CarnetOutput& out, const at::Tensor& frames, const at::Tensor& sensors = {},
                        const CarnetLossOptions& options = {});

}  // namespace carnet::models

#endif  // CARNET_MODELS_CARNET_LOSS_H_
