// Loader throughput: windows per second delivered by data/loader.h, and the
// process's peak resident memory, as one JSON line.
//   bazel run -c opt //benchmarks:loader -- DIR [--batch_size=32 --threads=2 ...]
// Without DIR it first writes a synthetic dataset (one 256x256 camera,
// --synthetic_steps steps; default 1 GiB of frames, larger than the loader's
// buffers) into a temporary directory and removes it afterwards. The
// dataset is then in the page cache: this measures the CPU side of the
// pipeline (read, convert to float, assemble batches), which is what must
// keep up with training.
#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/flag_checks.h"
#include "core/process_memory.h"
#include "core/progress.h"
#include "data/dataset.h"
#include "data/loader.h"
#include "data/synthetic.h"
#include "data/windows.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, batch_size, 32, "windows per batch");
ABSL_FLAG(int, threads, 2, "loader threads");
ABSL_FLAG(int, prefetch, 4, "batches prepared ahead");
ABSL_FLAG(int, frames, 5, "frames per window");
ABSL_FLAG(int, delta, 4, "steps between frames");
ABSL_FLAG(int, size, 0, "output frame size (0: the dataset's)");
ABSL_FLAG(int, batches, 300, "batches to time (after 10 warm-up batches)");
ABSL_FLAG(std::string, camera, "front", "camera of the windows");
ABSL_FLAG(int, synthetic_steps, 16384, "steps of the synthetic dataset written when no DIR is given");

namespace {

void RemoveDataset(const std::string& dir) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") std::remove((dir + "/" + n).c_str());
  }
  closedir(d);
  rmdir(dir.c_str());
}

// User + system CPU seconds of this process (all threads) so far.
double CpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double LoadAverage() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "loader benchmark: %s\n", std::string(s.message()).c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("loader",
                           {carnet::FlagAtLeast("batch_size", absl::GetFlag(FLAGS_batch_size), 1),
                            carnet::FlagInRange("threads", absl::GetFlag(FLAGS_threads), 1, 256),
                            carnet::FlagAtLeast("prefetch", absl::GetFlag(FLAGS_prefetch), 1),
                            carnet::FlagAtLeast("frames", absl::GetFlag(FLAGS_frames), 1),
                            carnet::FlagAtLeast("delta", absl::GetFlag(FLAGS_delta), 1),
                            carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 0, 4096),
                            carnet::FlagAtLeast("batches", absl::GetFlag(FLAGS_batches), 1),
                            carnet::FlagNonEmpty("camera", absl::GetFlag(FLAGS_camera)),
                            carnet::FlagAtLeast("synthetic_steps", absl::GetFlag(FLAGS_synthetic_steps), 1)});
  std::string dir;
  bool synthetic = false;
  if (args.size() >= 2) {
    dir = args[1];
  } else {
    char tmpl[] = "/tmp/carnet_loader_bench_XXXXXX";
    if (mkdtemp(tmpl) == nullptr) return Fail(absl::InternalError("mkdtemp failed"));
    dir = tmpl;
    synthetic = true;
    carnet::data::SyntheticOptions o;
    o.width = o.height = 256;
    o.num_logs = 16;
    o.steps_per_log = std::max(17, absl::GetFlag(FLAGS_synthetic_steps) / o.num_logs);
    std::fprintf(stderr, "writing a synthetic dataset (%d x %d steps, 256x256) to %s\n", o.num_logs, o.steps_per_log,
                 dir.c_str());
    if (absl::Status s = carnet::data::WriteSyntheticDataset(dir, o); !s.ok()) return Fail(s);
  }
  auto ds = carnet::data::Dataset::Open(dir);
  if (!ds.ok()) return Fail(ds.status());
  auto camera = (*ds)->CameraIndex(absl::GetFlag(FLAGS_camera));
  if (!camera.ok()) return Fail(camera.status());
  std::vector<int> logs;
  for (int l = 0; l < (*ds)->num_logs(); ++l) logs.push_back(l);
  carnet::data::LoaderOptions o;
  o.batch_size = absl::GetFlag(FLAGS_batch_size);
  o.num_threads = absl::GetFlag(FLAGS_threads);
  o.prefetch_batches = absl::GetFlag(FLAGS_prefetch);
  o.window = {absl::GetFlag(FLAGS_frames), absl::GetFlag(FLAGS_delta)};
  o.out_width = o.out_height = absl::GetFlag(FLAGS_size);
  o.seed = 1;
  auto windows = carnet::data::MakeWindows((*ds)->LogLengths(), logs, o.window, *camera);
  if (!windows.ok()) return Fail(windows.status());
  const int64_t num_windows = static_cast<int64_t>(windows->size());
  const double rss_before_loader = carnet::RssMiB();  // libraries, dataset index: no batches yet
  auto loader = carnet::data::Loader::Create(**ds, std::move(*windows), o);
  if (!loader.ok()) return Fail(loader.status());

  const int batches = absl::GetFlag(FLAGS_batches);
  double checksum = 0;  // touch every batch so nothing is optimised away
  for (int k = 0; k < 10; ++k) {
    auto b = (*loader)->Next();
    if (!b.ok()) return Fail(b.status());
  }
  carnet::Progress progress("loader", batches, "batches", 30.0);
  const double cpu_start = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  int64_t delivered = 0;
  for (int k = 0; k < batches; ++k) {
    auto b = (*loader)->Next();
    if (!b.ok()) return Fail(b.status());
    checksum += b->frames.data_ptr<float>()[k % 1000];
    delivered += b->frames.size(0);
    progress.Update(k + 1);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = CpuSeconds() - cpu_start;
  progress.Finish();
  const int out_size = (*loader)->out_width();
  const double dataset_mib = static_cast<double>((*ds)->total_steps()) * (*ds)->layout().record_bytes / (1 << 20);
  const double batch_mib = 4.0 * o.batch_size * o.window.num_frames * out_size * out_size / (1 << 20);
  nlohmann::json out = {
      {"benchmark", "loader"},
      {"windows_per_s", delivered / seconds},
      {"peak_rss_mib", carnet::PeakRssMiB()},
      {"rss_before_loader_mib", rss_before_loader},
      // CPU the whole process spent per window: on a busy machine the wall
      // rate understates what 2 free cores give (about 2 * this).
      {"windows_per_cpu_s", delivered / cpu},
      {"load_average_1min", LoadAverage()},
      {"dataset_mib", dataset_mib},
      {"dataset_windows", num_windows},
      {"batch_mib", batch_mib},
      {"buffer_mib_bound", batch_mib * (o.prefetch_batches + o.num_threads + 2)},
      {"batch_size", o.batch_size},
      {"frames", o.window.num_frames},
      {"size", out_size},
      {"threads", o.num_threads},
      {"prefetch", o.prefetch_batches},
      {"hardware_threads", static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN))},
      {"batches_timed", batches},
      {"synthetic", synthetic},
      {"checksum", checksum},
  };
  std::printf("%s\n", out.dump().c_str());
  loader->reset();
  ds->reset();
  if (synthetic) RemoveDataset(dir);
  return 0;
}
