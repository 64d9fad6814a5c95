// Writes a PNG strip of open-loop dreams from one start window: the window
// itself, then for each given model the frames it predicts from its own
// predictions (World Models: MDN-RNN draws at --temperature; CARNet: its
// recurrent net on its own outputs), e.g.
//   bazel run //baselines/world_models:dream -- --architecture=ae_64_128
//     --frames=f0.png,f1.png,f2.png,f3.png,f4.png --wm_checkpoint=wm.pt
//     --carnet_checkpoint=carnet.pt --steps=16 --out=dream.png
// Checkpoints are state dicts under the models' own names (models::SaveCheckpoint,
// or the "best" weights of a finished training stage). Frames are read as
// grayscale and resized (nearest) to the architecture's input size. Relative
// paths are taken from the workspace under `bazel run`.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/types.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "baselines/world_models/dream.h"
#include "core/flag_checks.h"
#include "core/image_strip.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/dream.h"
#include "models/state_dict.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, architecture, "ae_256_128", "built-in architecture name or architecture file");
ABSL_FLAG(std::string, frames, "", "comma-separated image files: the start window, oldest first");
ABSL_FLAG(std::string, wm_checkpoint, "", "World Models state dict (.pt); empty: no WM row");
ABSL_FLAG(int, wm_conditioning, 0, "the WM's MDN-RNN conditioning width (9 for the action one-hot)");
ABSL_FLAG(std::string, carnet_checkpoint, "", "CARNet state dict (.pt); empty: no CARNet row");
ABSL_FLAG(std::string, carnet_rnn, "gru", "CARNet's recurrent net: gru or lstm");
ABSL_FLAG(int, carnet_actions, 0, "CARNet's action conditioning width (9 for the action one-hot)");
ABSL_FLAG(int, action, -1, "action held during the dream, for conditioned models");
ABSL_FLAG(int, steps, 16, "frames to dream");
ABSL_FLAG(double, temperature, 1.0, "World Models sampling temperature (0: most likely component's mean)");
ABSL_FLAG(uint64_t, seed, 0, "run seed (the WM draws use its \"dream\" stream)");
ABSL_FLAG(std::string, out, "dream.png", "output PNG strip");

namespace carnet::world_models {
namespace {

absl::StatusOr<at::Tensor> ReadWindow(const std::string& list, int size) {
  std::vector<at::Tensor> frames;
  for (absl::string_view piece : absl::StrSplit(list, ',', absl::SkipEmpty())) {
    const std::string path(piece);
    cv::Mat image = cv::imread(carnet::FromWorkspace(path), cv::IMREAD_GRAYSCALE);
    if (image.empty()) return absl::NotFoundError(absl::StrCat("--frames: cannot read image ", path));
    cv::Mat resized;
    cv::resize(image, resized, cv::Size(size, size), 0, 0, cv::INTER_NEAREST);
    frames.push_back(torch::from_blob(resized.data, {1, size, size}, torch::kUInt8).to(torch::kFloat) / 255.0);
  }
  if (frames.empty()) return absl::InvalidArgumentError("--frames: give at least one image");
  return torch::stack(frames);
}

absl::Status Run() {
  ASSIGN_OR_RETURN(const models::Architecture arch, models::LoadArchitecture(absl::GetFlag(FLAGS_architecture)));
  ASSIGN_OR_RETURN(const at::Tensor window, ReadWindow(absl::GetFlag(FLAGS_frames), arch.input_size));
  DreamOptions options;
  options.steps = absl::GetFlag(FLAGS_steps);
  options.temperature = absl::GetFlag(FLAGS_temperature);
  options.action = absl::GetFlag(FLAGS_action);

  std::vector<StripRow> rows = {{"window", ToGrayImages(window)}};
  if (const std::string path = absl::GetFlag(FLAGS_wm_checkpoint); !path.empty()) {
    WorldModelOptions wm_options;
    wm_options.conditioning = absl::GetFlag(FLAGS_wm_conditioning);
    WorldModel wm(arch, wm_options);
    RETURN_IF_ERROR(models::LoadCheckpoint(*wm, carnet::FromWorkspace(path)));
    SeedTree seeds(absl::GetFlag(FLAGS_seed));
    at::Generator generator = at::detail::createCPUGenerator(seeds.Seed("dream"));
    ASSIGN_OR_RETURN(const Dream dream, DreamWorldModel(*wm, window, options, generator));
    rows.push_back({absl::StrCat("WM t=", options.temperature), ToGrayImages(dream.frames)});
  }
  if (const std::string path = absl::GetFlag(FLAGS_carnet_checkpoint); !path.empty()) {
    const std::string rnn = absl::GetFlag(FLAGS_carnet_rnn);
    if (rnn != "gru" && rnn != "lstm") {
      return absl::InvalidArgumentError(absl::StrCat("--carnet_rnn: gru or lstm, got ", rnn));
    }
    models::CarnetOptions carnet_options;
    carnet_options.recurrent = rnn == "gru" ? models::RecurrentKind::kGru : models::RecurrentKind::kLstm;
    carnet_options.num_actions = absl::GetFlag(FLAGS_carnet_actions);
    models::Carnet carnet(arch, carnet_options);
    RETURN_IF_ERROR(models::LoadCheckpoint(*carnet, carnet::FromWorkspace(path)));
    ASSIGN_OR_RETURN(const Dream dream, models::DreamCarnet(*carnet, window, options));
    rows.push_back({"CARNet", ToGrayImages(dream.frames)});
  }
  if (rows.size() == 1) return absl::InvalidArgumentError("give --wm_checkpoint and/or --carnet_checkpoint");
  const std::string out = carnet::FromWorkspace(absl::GetFlag(FLAGS_out));
  RETURN_IF_ERROR(WriteStrip(rows, out, LabelledStripStyle()));
  std::printf("wrote %s: window of %lld frames, %zu dream rows of %d frames\n", out.c_str(),
              static_cast<long long>(window.size(0)), rows.size() - 1, options.steps);
  return absl::OkStatus();
}

}  // namespace
}  // namespace carnet::world_models

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("dream", {carnet::FlagNonEmpty("frames", absl::GetFlag(FLAGS_frames)), carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out)),
                              carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
                              carnet::FlagFiniteInRange("temperature", absl::GetFlag(FLAGS_temperature), 0.0, 100.0),
                              carnet::FlagAtLeast("wm_conditioning", absl::GetFlag(FLAGS_wm_conditioning), 0),
                              carnet::FlagAtLeast("carnet_actions", absl::GetFlag(FLAGS_carnet_actions), 0),
                              carnet::FlagAtLeast("action", absl::GetFlag(FLAGS_action), -1),
                              carnet::FlagOneOf("carnet_rnn", absl::GetFlag(FLAGS_carnet_rnn), {"gru", "lstm"})});
  const absl::Status status = carnet::world_models::Run();
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
