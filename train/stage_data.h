// The data side of the real training stages: a recorded dataset (data/),
// split by log 70/15/15 with the run's "data/split" stream (SPEC 2.1), seen
// either as single frames of several cameras (the autoencoder and VAE
// pre-training view) or as windows of 5 frames (the recurrent stages and
// imitation), and served pass by pass through a data::Loader.
//
// A pass's batches depend only on (split, epoch): training epoch e is
// epoch e of a loader shuffled with the stage's shuffle stream; validation
// and test passes are in dataset order, or, when the stage caps evaluation
// (max_eval_batches), the same seeded random subset every epoch, so a capped
// evaluation still sees every log of its split.
#ifndef CARNET_TRAIN_STAGE_DATA_H_
#define CARNET_TRAIN_STAGE_DATA_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "data/action_classes.h"
#include "data/dataset.h"
#include "data/loader.h"
#include "data/splits.h"
#include "data/windows.h"
#include "train/stage.h"

namespace carnet::train {

enum class SampleView { kSingleFrames, kWindows };

struct StageDataOptions {
  std::string dataset;               // dataset directory
  SampleView view = SampleView::kWindows;
  std::vector<std::string> cameras;  // empty: every camera of the dataset
  data::WindowSpec window;           // kWindows only
  data::ActionClassOptions classes;
  int64_t max_examples = 0;  // per split, 0 = all; a cap keeps an evenly spaced subset
  bool verify = false;       // check every shard's checksum when opening
  int batch_size = 32;
  int image_size = 0;        // frames are resized to image_size x image_size (0: as stored)
  int max_eval_batches = 0;  // > 0: evaluation passes use a fixed seeded order
  uint64_t split_seed = 0;   // the run's "data/split" stream
  uint64_t shuffle_seed = 0;  // the stage's shuffle stream
};

class StageData {
 public:
  // Opens and checks the dataset; `where` (e.g. "stage \"ae\"") prefixes
  // errors, which name the dataset directory.
  static absl::StatusOr<std::unique_ptr<StageData>> Open(const StageDataOptions& options, const std::string& where);

  // Starts a pass; returns its number of batches.
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch);
  // The pass's next batch.
  absl::StatusOr<data::Batch> Next();

  // The samples of a split, and a one-pass loader over them in order (for
  // precomputing features).
  const std::vector<data::Window>& samples(Split split) const { return samples_[static_cast<int>(split)]; }
  absl::StatusOr<std::unique_ptr<data::Loader>> OrderedLoader(Split split, int batch_size) const;
  // One batch of (at most) `n` samples spaced evenly over the split: a view
  // of the whole split, not of its first episode (health checks).
  absl::StatusOr<std::unique_ptr<data::Loader>> SpacedLoader(Split split, int n) const;

  // {"train": {"logs", "steps", "windows", "window_action_classes"}, "val":
  // ..., "test": ...} of the dataset's splits (data/splits.h) as JSON at
  // `path`, written atomically: the class histograms of a run.
  absl::Status WriteSplitSummary(const std::string& path) const;

  const data::Dataset& dataset() const { return *dataset_; }
  const data::LogSplits& splits() const { return splits_; }
  const StageDataOptions& options() const { return options_; }

 private:
  StageData() = default;
  data::LoaderOptions LoaderOptionsFor(Split split) const;

  StageDataOptions options_;
  std::unique_ptr<data::Dataset> dataset_;
  data::LogSplits splits_;
  std::array<std::vector<data::Window>, 3> samples_;
  std::unique_ptr<data::Loader> loader_;  // the current pass's
  int64_t remaining_ = 0;
};

// The action class (SPEC 2.2) of every frame of a batch, from its raw
// sensors (B, T, 4): (B, T) int64.
at::Tensor FrameActionClasses(const at::Tensor& raw_sensors, const data::ActionClassOptions& classes);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_STAGE_DATA_H_
