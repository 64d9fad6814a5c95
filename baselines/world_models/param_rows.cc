#include "baselines/world_models/param_rows.h"

#include <torch/nn.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "baselines/world_models/world_model.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"

namespace carnet::world_models {
namespace {

models::Architecture Arch(const std::string& name) {
  auto arch = models::BuiltinArchitecture(name);
  TORCH_CHECK(arch.ok(), std::string(arch.status().message()));
  return *arch;
}

// One row for a part ("vae", "mdn_rnn", "controller") or the whole model ("").
models::ParamRow Row(const std::string& label, const std::string& arch, WorldModelOptions options,
                    const std::string& part, int64_t spec) {
  const std::string input = absl::StrCat(Arch(arch).input_size, "x", Arch(arch).input_size);
  return {label, input, spec, [arch, options, part]() -> std::shared_ptr<torch::nn::Module> {
            WorldModel model(Arch(arch), options);
            if (part == "vae") return model->vae().ptr();
            if (part == "mdn_rnn") return model->mdn_rnn().ptr();
            if (part == "controller") return model->controller().ptr();
            return model.ptr();
          }};
}

}  // namespace

std::vector<models::ParamRow> WorldModelsParamTableRows() {
  WorldModelOptions actions;
  actions.conditioning = 9;
  // SPEC states no WM counts; these follow from SPEC 1.5's layer sizes.
  return {
      Row("WM VAE, latent 128", "ae_256_128", {}, "vae", 0),
      Row("WM MDN-RNN, latent 128", "ae_256_128", {}, "mdn_rnn", 0),
      Row("WM MDN-RNN + action conditioning (9)", "ae_256_128", actions, "mdn_rnn", 0),
      Row("WM controller ([z, h] = 384 wide)", "ae_256_128", {}, "controller", 0),
      Row("World Models (VAE + MDN-RNN + controller)", "ae_256_128", {}, "", 0),
      Row("WM VAE, latent 128", "ae_64_128", {}, "vae", 0),
      Row("World Models (VAE + MDN-RNN + controller)", "ae_64_128", {}, "", 0),
  };
}

CarnetWorldModelsCounts CountCarnetAndWorldModels() {
  const models::Architecture arch = Arch("ae_256_128");
  WorldModel wm(arch);
  models::ImitationController carnet{models::Carnet(arch)};
  CarnetWorldModelsCounts c;
  c.wm_full = models::CountParameters(*wm, /*trainable_only=*/false);
  c.carnet_full = models::CountParameters(*carnet, /*trainable_only=*/false);
  c.wm_world = c.wm_full - models::CountParameters(*wm->controller());
  c.carnet_world = models::CountParameters(*carnet->backbone(), /*trainable_only=*/false);
  return c;
}

std::string CarnetWorldModelsRatio() {
  const CarnetWorldModelsCounts c = CountCarnetAndWorldModels();
  return absl::StrFormat(
      "World Models / CARNet parameters, latent 128, 256x256 (paper: CARNet has about 2.5x fewer):\n"
      "  with controllers: %d / %d = %.2fx\n"
      "  world models only (VAE + MDN-RNN vs AE + GRU): %d / %d = %.2fx\n",
      c.wm_full, c.carnet_full, c.full_ratio(), c.wm_world, c.carnet_world, c.world_ratio());
}

}  // namespace carnet::world_models
