// Feeds trainers batches of windows as float tensors, prepared ahead of time
// by background threads.
//
// Order: epoch e visits the samples in SeededPermutation(n,
// DeriveSeed(seed, "epoch_<e>")) (or in the given order when shuffle is
// off); batch k of the epoch is the k-th run of batch_size samples. A batch
// depends only on (samples, options, its global index), never on thread
// timing, so the sequence is bitwise reproducible for any num_threads, and a
// trainer resumes by saving position() and calling Seek() on a fresh loader.
//
// Memory: at most prefetch_batches batches are prepared ahead; their frame
// buffers come from a pool and return to it when the last tensor using them
// is freed. Memory is therefore bounded by prefetch_batches plus what the
// caller holds, independent of dataset size (frames are read with pread, so
// the page cache does not count against the process; the sample list costs
// 16 bytes per window).
//
// Resizing happens here, at load time (data/model_input.h: OpenCV INTER_AREA
// on the uint8 frame, then /255, as acting does): one stored dataset serves the 256x256 and the 64x64 CPU
// profiles, and downscaling costs less than the float conversion it saves. A
// derived smaller dataset would only pay off when I/O, not CPU, is the limit.
#ifndef CARNET_DATA_LOADER_H_
#define CARNET_DATA_LOADER_H_

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "data/action_classes.h"
#include "data/dataset.h"
#include "data/model_input.h"
#include "data/windows.h"

namespace carnet::data {

struct LoaderOptions {
  int batch_size = 32;
  WindowSpec window;  // num_frames 1 for the AE's single-frame view
  std::vector<std::string> sensors{kModelSensorNames.begin(), kModelSensorNames.end()};
  ActionClassOptions classes;
  bool shuffle = true;
  uint64_t seed = 0;       // e.g. seeds.Seed("data/loader/train")
  bool drop_last = true;   // false: the last batch of an epoch may be short (evaluation)
  int num_threads = 2;     // background threads preparing batches
  int prefetch_batches = 4;
  int out_width = 0, out_height = 0;  // 0: the dataset's size; else resize (INTER_AREA)
};

struct Batch {
  at::Tensor frames;   // (B, T, 1, H, W) float32 in [0, 1] (uint8 / 255)
  at::Tensor sensors;  // (B, T, S) float32, options.sensors order, raw values
  at::Tensor labels;   // (B) int64: ActionClass of each window's last frame
  std::vector<Window> windows;
  int64_t position = 0;  // global index of this batch; Seek(position + 1) resumes after it
  int64_t epoch = 0;
  int64_t index_in_epoch = 0;
};

class Loader {
 public:
  // `samples` (windows or single frames) must lie inside `dataset`, which
  // must outlive the loader. Starts the threads.
  static absl::StatusOr<std::unique_ptr<Loader>> Create(const Dataset& dataset, std::vector<Window> samples,
                                                        LoaderOptions options);
  ~Loader();
  Loader(const Loader&) = delete;
  Loader& operator=(const Loader&) = delete;

  // The batch at position(), then advances. Epochs follow each other without
  // end; use batches_per_epoch() to stop. A read error (e.g. a corrupted
  // shard) is returned here, naming the file, log and step.
  absl::StatusOr<Batch> Next();
  int64_t position() const;
  // Drops prepared batches and continues from global batch index `position`.
  absl::Status Seek(int64_t position);

  int64_t batches_per_epoch() const;
  int64_t num_samples() const;
  int out_width() const;
  int out_height() const;

 private:
  struct Impl;
  explicit Loader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace carnet::data

#endif  // CARNET_DATA_LOADER_H_
