// One CARNet joint training step on random data (SPEC 1.3: encode B*5
// frames, GRU over 4 steps, decode 5 + 4 images per window, MS-SSIM +
// smooth-L1 loss, backward, Adam), timed per part, and the inference cost
// of the RL agent (encoder + GRU on one frame, batch 1, eval mode):
//   bazel run -c opt //benchmarks:train_step -- --batch=8 --steps=4 --threads=2 --size=256
// Prints one JSON line; frames_per_s counts input frames (batch x 5). Each
// part is reported as wall and process CPU seconds per step (CPU time is
// steadier on a shared machine). The backward pass is split by gradient
// hooks at the parts' boundaries (autograd runs the parts in reverse order
// of creation: loss, the two decodes, GRU, encoder).
// The step runs as //train:run runs it: all of models/fast_layers.h on (a
// run spec's default); --nofast_layers gives LibTorch's own layers, and
// CARNET_FAST_LAYERS=<subset of channels_last,conv_transpose,batch_norm>
// times a subset. --nokeep_freed_memory with OMP_WAIT_POLICY=ACTIVE in the
// environment times the code as it was before the runtime settings (the
// binary otherwise re-executes itself with OMP_WAIT_POLICY=PASSIVE).
#include <time.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/cpu_isa.h"
#include "core/flag_checks.h"
#include "core/pt_file.h"
#include "core/process_memory.h"
#include "core/torch_runtime.h"
#include "core/user_path.h"
#include "losses/ms_ssim.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/carnet_loss.h"
#include "models/fast_layers.h"
#include "models/flops.h"
#include "models/state_dict.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, batch, 8, "windows per step");
ABSL_FLAG(int, steps, 4, "timed steps (after --warmup untimed ones)");
ABSL_FLAG(int, warmup, 1, "untimed steps first");
ABSL_FLAG(int, threads, 2, "intra-op torch threads");
ABSL_FLAG(int, size, 256, "image side (256 or 64)");
ABSL_FLAG(int, latent, 128, "latent size (architecture ae_<size>_<latent>)");
ABSL_FLAG(std::string, arch, "",
          "a builtin architecture by name (e.g. attention_ae_64_128) instead of ae_<size>_<latent>; "
          "the image side is then the architecture's");
ABSL_FLAG(std::string, recurrent, "gru", "gru or lstm");
ABSL_FLAG(uint64_t, seed, 1, "seed of the weights and the random frames");
ABSL_FLAG(bool, fast_layers, true,
          "models/fast_layers.h: true = all on (as //train:run), or the subset CARNET_FAST_LAYERS names if set; "
          "false = none");
ABSL_FLAG(bool, keep_freed_memory, true, "KeepFreedTensorMemory (core/torch_runtime.h) at startup");
ABSL_FLAG(int, inference_frames, 200, "timed single-frame encoder + GRU calls (0: skip)");
ABSL_FLAG(std::string, trace, "", "write a chrome://tracing profile of one more (untimed) step here");
ABSL_FLAG(std::string, dump_first_step, "",
          "write the initial weights (param.<name>), the frames and the first step's loss (loss_total) to this "
          ".pt file, for benchmarks/reference/train_step.py --check");

namespace {

constexpr int kFrames = 5;  // frames per window (SPEC 1.3)

using Clock = std::chrono::steady_clock;

// Wall and process CPU time at one instant.
struct Instant {
  Clock::time_point wall;
  double cpu_s;
  static Instant Now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return {Clock::now(), ts.tv_sec + 1e-9 * ts.tv_nsec};
  }
};

struct Span {
  double wall_s = 0, cpu_s = 0;
  void Add(const Instant& from, const Instant& to) {
    wall_s += std::max(0.0, std::chrono::duration<double>(to.wall - from.wall).count());
    cpu_s += std::max(0.0, to.cpu_s - from.cpu_s);
  }
};

// The time of the latest gradient hook call on any of some tensors.
struct GradMark {
  Instant at{};
  void Watch(const at::Tensor& t) {
    t.register_hook([this](const at::Tensor&) { at = Instant::Now(); });
  }
};

// Frames/s of the RL agent's per-step work: encode one frame, one GRU step.
double InferenceFramesPerSecond(carnet::models::Carnet& model, int size, int frames) {
  torch::NoGradGuard no_grad;
  model->eval();
  const at::Tensor frame = torch::rand({1, 1, size, size});
  auto once = [&] {
    const at::Tensor latent = model->autoencoder()->Encode(frame);
    return model->Recur(latent.view({1, 1, -1}));
  };
  for (int i = 0; i < 5; ++i) once();
  const auto start = Clock::now();
  for (int i = 0; i < frames; ++i) once();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  model->train();
  return frames / seconds;
}

int Run() {
  using namespace carnet;
  const int batch = absl::GetFlag(FLAGS_batch);
  const int steps = absl::GetFlag(FLAGS_steps), warmup = absl::GetFlag(FLAGS_warmup);
  const std::string arch_name = absl::GetFlag(FLAGS_arch).empty()
                                    ? absl::StrCat("ae_", absl::GetFlag(FLAGS_size), "_", absl::GetFlag(FLAGS_latent))
                                    : absl::GetFlag(FLAGS_arch);
  auto arch = models::BuiltinArchitecture(arch_name);
  if (!arch.ok()) {
    std::fprintf(stderr, "train_step: %s\n", std::string(arch.status().message()).c_str());
    return 1;
  }
  const int size = arch->input_size;  // --size, or the named architecture's
  const std::string recurrent = absl::GetFlag(FLAGS_recurrent);
  if (recurrent != "gru" && recurrent != "lstm") {
    std::fprintf(stderr, "train_step: --recurrent must be gru or lstm, got '%s'\n", recurrent.c_str());
    return 1;
  }
  if (absl::GetFlag(FLAGS_keep_freed_memory)) KeepFreedTensorMemory();
  models::ApplyFastLayersFlag(absl::GetFlag(FLAGS_fast_layers));
  SetTorchThreads(absl::GetFlag(FLAGS_threads));
  SeedTorch(absl::GetFlag(FLAGS_seed));
  models::CarnetOptions options;
  options.recurrent = recurrent == "gru" ? models::RecurrentKind::kGru : models::RecurrentKind::kLstm;
  models::Carnet model(*arch, options);
  model->train();
  // The cpu profile's joint stage (experiments/specs/_common.json, train/model_spec.cc).
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-3).weight_decay(1e-4));
  const std::string dump_path =
      absl::GetFlag(FLAGS_dump_first_step).empty() ? "" : FromCallerDirectory(absl::GetFlag(FLAGS_dump_first_step));
  TensorDict first_step;
  if (!dump_path.empty()) {
    for (const auto& [name, tensor] : models::ModuleStateDict(*model)) first_step["param." + name] = tensor.clone();
  }
  models::CarnetLossOptions loss_options;
  loss_options.ms_ssim.levels = std::min(5, losses::MaxLevelsFor(size, size));
  const at::Tensor frames = torch::rand({batch, kFrames, 1, size, size});
  const int64_t latent = model->latent_dim();
  const std::string trace = absl::GetFlag(FLAGS_trace);

  // The steps of CarnetImpl::forward, one by one so that each is timed.
  std::map<std::string, Span> parts;
  Span whole;
  double last_loss = 0;
  // With --trace, one more untimed step runs under the profiler.
  for (int step = 0; step < warmup + steps + (trace.empty() ? 0 : 1); ++step) {
    const bool timed = step >= warmup && step < warmup + steps;
    std::unique_ptr<torch::autograd::profiler::RecordProfile> profile;
    if (step == warmup + steps) {
      profile = std::make_unique<torch::autograd::profiler::RecordProfile>(trace);
    }
    auto lap = [&](const char* part, const Instant& from, const Instant& to) {
      if (timed) parts[part].Add(from, to);
    };
    const Instant step_start = Instant::Now();
    adam.zero_grad();
    models::CarnetOutput out;
    out.latents = model->autoencoder()->Encode(frames.flatten(0, 1)).view({batch, kFrames, latent});
    const Instant encoded = Instant::Now();
    out.pred_latents = model->Recur(out.latents.narrow(1, 0, kFrames - 1));
    const Instant recurred = Instant::Now();
    const at::Tensor recon_in = out.latents.flatten(0, 1), pred_in = out.pred_latents.flatten(0, 1);
    out.recon_images = model->autoencoder()->Decode(recon_in);
    out.pred_images = model->autoencoder()->Decode(pred_in).view({batch, kFrames - 1, 1, size, size});
    const Instant decoded = Instant::Now();
    const models::CarnetLosses losses = models::CarnetLoss(out, frames, {}, loss_options);
    const Instant lossed = Instant::Now();
    GradMark images_grad, decoder_in_grad, latents_grad;
    images_grad.Watch(out.recon_images);
    images_grad.Watch(out.pred_images);
    decoder_in_grad.Watch(recon_in);
    decoder_in_grad.Watch(pred_in);
    latents_grad.Watch(out.latents);
    losses.total.backward();
    const Instant backed = Instant::Now();
    adam.step();
    const Instant stepped = Instant::Now();
    lap("encoder_forward", step_start, encoded);
    lap("recurrent_forward", encoded, recurred);
    lap("decoder_forward", recurred, decoded);
    lap("loss_forward", decoded, lossed);
    lap("loss_backward", lossed, images_grad.at);
    lap("decoder_backward", images_grad.at, decoder_in_grad.at);
    lap("recurrent_backward", decoder_in_grad.at, latents_grad.at);
    lap("encoder_backward", latents_grad.at, backed);
    lap("optimizer", backed, stepped);
    if (timed) whole.Add(step_start, stepped);
    last_loss = losses.total.item<double>();
    if (step == 0 && !dump_path.empty()) {
      first_step["frames"] = frames;
      first_step["loss_total"] = losses.total.detach().clone();
      if (const absl::Status saved = SaveTensorDict(dump_path, first_step); !saved.ok()) {
        std::fprintf(stderr, "train_step: %s\n", std::string(saved.message()).c_str());
        return 1;
      }
    }
  }
  const double step_s = whole.wall_s / steps;
  const double flop_per_window =
      static_cast<double>(models::JointStepFlopsPerWindow(*arch, kFrames, recurrent == "lstm"));
  const int inference_frames = absl::GetFlag(FLAGS_inference_frames);
  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  nlohmann::json line = {
      {"benchmark", "train_step"},
      {"peak_rss_mib", carnet::PeakRssMiB()},
      {"arch", arch_name},
      {"recurrent", recurrent},
      {"size", size},
      {"batch_windows", batch},
      {"frames_per_window", kFrames},
      {"threads", TorchThreads()},
      {"steps", steps},
      {"fast_layers",
       {{"channels_last", models::FastLayerEnabled(models::FastLayer::kChannelsLast)},
        {"conv_transpose", models::FastLayerEnabled(models::FastLayer::kConvTranspose)},
        {"batch_norm", models::FastLayerEnabled(models::FastLayer::kBatchNorm)}}},
      {"keep_freed_memory", absl::GetFlag(FLAGS_keep_freed_memory)},
      {"omp_wait_policy", wait_policy != nullptr ? wait_policy : "(unset)"},
      {"kernel_variant", KernelVariantName(BestKernelVariant())},  // the MS-SSIM and batch-norm loops'
      {"step_s", step_s},
      {"step_cpu_s", whole.cpu_s / steps},
      {"frames_per_s", batch * kFrames / step_s},
      // Counted from the architecture (models/flops.h): what the step does
      // per input frame, and the rate it does it at.
      {"flop_per_frame", flop_per_window / kFrames},
      {"gflops", batch * flop_per_window / step_s / 1e9},
      {"ms_ssim_levels", loss_options.ms_ssim.levels},
      {"last_loss", last_loss},
      {"optimizer", "Adam lr 1e-3, weight decay 1e-4"},
      {"torch", TorchVersion()},
      {"blas", BlasLibrary()},
  };
  // Per step: each part forward and backward, and each part's total.
  nlohmann::json wall, cpu;
  for (const auto& [name, span] : parts) {
    const std::string part = name.substr(0, name.find('_'));
    wall[name + "_s"] = span.wall_s / steps;
    cpu[name + "_s"] = span.cpu_s / steps;
    wall[part + "_s"] = wall.value(part + "_s", 0.0) + span.wall_s / steps;
    cpu[part + "_s"] = cpu.value(part + "_s", 0.0) + span.cpu_s / steps;
  }
  line["parts_per_step_wall"] = wall;
  line["parts_per_step_cpu"] = cpu;
  line["loss_is"] = "MS-SSIM + smooth-L1 (SPEC 1.3 reference form)";
  if (inference_frames > 0) {
    line["inference_frames_per_s"] = InferenceFramesPerSecond(model, size, inference_frames);
    line["inference_is"] = "encoder + one GRU step on one frame, batch 1, eval mode, no grad";
  }
  std::printf("%s\n", line.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  carnet::ReexecWithPassiveOmpWait(argv);
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("train_step",
                           {carnet::FlagAtLeast("batch", absl::GetFlag(FLAGS_batch), 1),
                            carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
                            carnet::FlagAtLeast("warmup", absl::GetFlag(FLAGS_warmup), 0),
                            carnet::FlagInRange("threads", absl::GetFlag(FLAGS_threads), 1, 256),
                            carnet::FlagOneOf("size", std::to_string(absl::GetFlag(FLAGS_size)), {"256", "64"}),
                            carnet::FlagAtLeast("latent", absl::GetFlag(FLAGS_latent), 1),
                            carnet::FlagOneOf("recurrent", absl::GetFlag(FLAGS_recurrent), {"gru", "lstm"}),
                            carnet::FlagAtLeast("inference_frames", absl::GetFlag(FLAGS_inference_frames), 0)});
  return Run();
}
