// One CARNet joint training step on random data (SPEC 1.3: encode B*5
// frames, GRU over 4 steps, decode 5 + 4 images per window, MS-SSIM +
// smooth-L1 loss, backward, Adam), timed per part:
//   bazel run -c opt //benchmarks:train_step -- --batch=8 --steps=4 --threads=2 --size=256
// Prints one JSON line; frames_per_s counts input frames (batch x 5).
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/torch_runtime.h"
#include "losses/ms_ssim.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/carnet_loss.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, batch, 8, "windows per step");
ABSL_FLAG(int, steps, 4, "timed steps (after --warmup untimed ones)");
ABSL_FLAG(int, warmup, 1, "untimed steps first");
ABSL_FLAG(int, threads, 2, "intra-op torch threads");
ABSL_FLAG(int, size, 256, "image side (256 or 64)");
ABSL_FLAG(int, latent, 128, "latent size (architecture ae_<size>_<latent>)");
ABSL_FLAG(std::string, recurrent, "gru", "gru or lstm");
ABSL_FLAG(uint64_t, seed, 1, "seed of the weights and the random frames");

namespace {

constexpr int kFrames = 5;  // frames per window (SPEC 1.3)

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

int Run() {
  using namespace carnet;
  const int batch = absl::GetFlag(FLAGS_batch), size = absl::GetFlag(FLAGS_size);
  const int steps = absl::GetFlag(FLAGS_steps), warmup = absl::GetFlag(FLAGS_warmup);
  const std::string arch_name = absl::StrCat("ae_", size, "_", absl::GetFlag(FLAGS_latent));
  auto arch = models::BuiltinArchitecture(arch_name);
  if (!arch.ok()) {
    std::fprintf(stderr, "train_step: %s\n", std::string(arch.status().message()).c_str());
    return 1;
  }
  const std::string recurrent = absl::GetFlag(FLAGS_recurrent);
  if (recurrent != "gru" && recurrent != "lstm") {
    std::fprintf(stderr, "train_step: --recurrent must be gru or lstm, got '%s'\n", recurrent.c_str());
    return 1;
  }
  SetTorchThreads(absl::GetFlag(FLAGS_threads));
  SeedTorch(absl::GetFlag(FLAGS_seed));
  models::CarnetOptions options;
  options.recurrent = recurrent == "gru" ? models::RecurrentKind::kGru : models::RecurrentKind::kLstm;
  models::Carnet model(*arch, options);
  model->train();
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-3));
  models::CarnetLossOptions loss_options;
  loss_options.ms_ssim.levels = std::min(5, losses::MaxLevelsFor(size, size));
  const at::Tensor frames = torch::rand({batch, kFrames, 1, size, size});
  const int64_t latent = model->latent_dim();

  // The steps of CarnetImpl::forward, one by one so that each is timed.
  std::map<std::string, double> parts;
  double total = 0, last_loss = 0;
  for (int step = 0; step < warmup + steps; ++step) {
    const bool timed = step >= warmup;
    auto lap = [&](const char* part, Clock::time_point since) {
      if (timed) parts[part] += Seconds(since);
    };
    const auto step_start = Clock::now();
    auto t = Clock::now();
    adam.zero_grad();
    models::CarnetOutput out;
    out.latents = model->autoencoder()->Encode(frames.flatten(0, 1)).view({batch, kFrames, latent});
    lap("encoder_s", t);
    t = Clock::now();
    out.pred_latents = model->Recur(out.latents.narrow(1, 0, kFrames - 1));
    lap("recurrent_s", t);
    t = Clock::now();
    out.recon_images = model->autoencoder()->Decode(out.latents.flatten(0, 1));
    out.pred_images = model->autoencoder()->Decode(out.pred_latents.flatten(0, 1)).view(
        {batch, kFrames - 1, 1, size, size});
    lap("decoder_s", t);
    t = Clock::now();
    const models::CarnetLosses losses = models::CarnetLoss(out, frames, {}, loss_options);
    lap("loss_s", t);
    t = Clock::now();
    losses.total.backward();
    lap("backward_s", t);
    t = Clock::now();
    adam.step();
    lap("optimizer_s", t);
    if (timed) total += Seconds(step_start);
    last_loss = losses.total.item<double>();
  }
  const double step_s = total / steps;
  nlohmann::json line = {
      {"benchmark", "train_step"},
      {"arch", arch_name},
      {"recurrent", recurrent},
      {"size", size},
      {"batch_windows", batch},
      {"frames_per_window", kFrames},
      {"threads", TorchThreads()},
      {"steps", steps},
      {"step_s", step_s},
      {"frames_per_s", batch * kFrames / step_s},
      {"ms_ssim_levels", loss_options.ms_ssim.levels},
      {"last_loss", last_loss},
      {"torch", TorchVersion()},
  };
  nlohmann::json breakdown;
  for (const auto& [part, seconds] : parts) breakdown[part] = seconds / steps;
  line["parts_per_step"] = breakdown;
  std::printf("%s\n", line.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  return Run();
}
