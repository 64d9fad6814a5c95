// MS-SSIM speed: forward and forward+backward of MsSsimLoss for the reference
// implementation (torch ops + autograd) and the fast CPU one, as one JSON line.
//   bazel run -c opt //benchmarks:ms_ssim -- --n=40 --size=256 --threads=2
// Inputs are --n single-channel images and noisy copies (seeded); each figure
// is the median over --reps timed calls after one warm-up call, as wall time
// (*_ms) and as this process's CPU time, all threads (*_cpu_ms): on a shared,
// oversubscribed machine the CPU time is the steadier figure.
#include "losses/ms_ssim.h"

#include <ATen/Parallel.h>
#include <malloc.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "core/process_memory.h"
#include "core/torch_runtime.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, n, 40, "images per call (e.g. 8 windows x 5 frames)");
ABSL_FLAG(int, size, 256, "image side");
ABSL_FLAG(int, threads, 2, "intra-op threads");
ABSL_FLAG(int, levels, 0, "pyramid levels (0: the most the size allows)");
ABSL_FLAG(int, reps, 5, "timed calls per figure (the median is reported)");
ABSL_FLAG(int, reference_reps, 3, "timed calls per reference figure (it is slow)");
ABSL_FLAG(uint64_t, seed, 1, "seed of the random inputs");
ABSL_FLAG(bool, keep_freed_memory, false,
          "keep freed blocks up to 32 MiB in the malloc heap instead of returning them to the OS "
          "(mallopt): on this VM the page faults of fresh mmap'd tensors are a large cost");

namespace {

using carnet::losses::MsSsimImplementation;
using carnet::losses::MsSsimOptions;

// User + system CPU milliseconds of this process (all threads) so far.
double CpuMs() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-3 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Median {
  double wall_ms, cpu_ms;
};

Median MedianMs(int reps, const std::function<void()>& call) {
  call();  // warm-up: allocations, lazy initialisation
  std::vector<double> wall, cpu;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = CpuMs();
    call();
    cpu.push_back(CpuMs() - cpu_start);
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

struct Timing {
  Median forward, forward_backward;
};

Timing Time(const at::Tensor& x, const at::Tensor& y, MsSsimOptions options, int reps) {
  Timing t;
  t.forward = MedianMs(reps, [&] {
    torch::NoGradGuard no_grad;
    carnet::losses::MsSsimLoss(x, y, options).item<float>();
  });
  t.forward_backward = MedianMs(reps, [&] {
    const at::Tensor yg = y.detach().requires_grad_(true);
    carnet::losses::MsSsimLoss(x, yg, options).backward();
  });
  return t;
}

double LoadAverage() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("ms_ssim",
                           {carnet::FlagAtLeast("n", absl::GetFlag(FLAGS_n), 1),
                            carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 11, 4096),
                            carnet::FlagInRange("threads", absl::GetFlag(FLAGS_threads), 1, 256),
                            carnet::FlagInRange("levels", absl::GetFlag(FLAGS_levels), 0, 5),
                            carnet::FlagAtLeast("reps", absl::GetFlag(FLAGS_reps), 1),
                            carnet::FlagAtLeast("reference_reps", absl::GetFlag(FLAGS_reference_reps), 1)});
  const int n = absl::GetFlag(FLAGS_n), size = absl::GetFlag(FLAGS_size);
  if (absl::GetFlag(FLAGS_keep_freed_memory)) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
  carnet::SetTorchThreads(absl::GetFlag(FLAGS_threads));
  carnet::SeedTorch(absl::GetFlag(FLAGS_seed));
  MsSsimOptions options;
  options.levels = absl::GetFlag(FLAGS_levels) > 0 ? absl::GetFlag(FLAGS_levels)
                                                   : carnet::losses::MaxLevelsFor(size, size);
  const at::Tensor x = torch::rand({n, 1, size, size});
  const at::Tensor y = (x + 0.1 * torch::randn({n, 1, size, size})).clamp(0, 1);
  const absl::Status valid = carnet::losses::CheckMsSsimInputs(x, y, options);
  if (!valid.ok()) {
    std::fprintf(stderr, "ms_ssim benchmark: %s\n", std::string(valid.message()).c_str());
    return 1;
  }

  options.implementation = MsSsimImplementation::kFast;
  const Timing fast = Time(x, y, options, absl::GetFlag(FLAGS_reps));
  options.implementation = MsSsimImplementation::kReference;
  const Timing reference = Time(x, y, options, absl::GetFlag(FLAGS_reference_reps));

  nlohmann::json line = {
      {"benchmark", "ms_ssim"},
      {"peak_rss_mib", carnet::PeakRssMiB()},
      {"n", n},
      {"size", size},
      {"levels", options.levels},
      {"threads", carnet::TorchThreads()},
      {"keep_freed_memory", absl::GetFlag(FLAGS_keep_freed_memory)},
      {"reference_forward_ms", reference.forward.wall_ms},
      {"reference_forward_backward_ms", reference.forward_backward.wall_ms},
      {"fast_forward_ms", fast.forward.wall_ms},
      {"fast_forward_backward_ms", fast.forward_backward.wall_ms},
      {"reference_forward_cpu_ms", reference.forward.cpu_ms},
      {"reference_forward_backward_cpu_ms", reference.forward_backward.cpu_ms},
      {"fast_forward_cpu_ms", fast.forward.cpu_ms},
      {"fast_forward_backward_cpu_ms", fast.forward_backward.cpu_ms},
      {"speedup_forward", reference.forward.wall_ms / fast.forward.wall_ms},
      {"speedup_forward_backward",
       reference.forward_backward.wall_ms / fast.forward_backward.wall_ms},
      {"speedup_forward_backward_cpu",
       reference.forward_backward.cpu_ms / fast.forward_backward.cpu_ms},
      {"load_average", LoadAverage()},
  };
  std::printf("%s\n", line.dump().c_str());
  return 0;
}
