#include "train/stage_data.h"

#include <torch/types.h>

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "data/model_input.h"
#include "data/splits.h"

namespace carnet::train {
namespace {

const std::vector<int>& LogsOf(const data::LogSplits& splits, Split split) {
  switch (split) {
    case Split::kTrain:
      return splits.train;
    case Split::kValidation:
      return splits.val;
    case Split::kTest:
      break;
  }
  return splits.test;
}

// At most `cap` samples, evenly spaced over the list (so every log of the
// split keeps some).
std::vector<data::Window> Subsample(std::vector<data::Window> samples, int64_t cap) {
  const int64_t n = static_cast<int64_t>(samples.size());
  if (cap <= 0 || n <= cap) return samples;
  std::vector<data::Window> kept;
  kept.reserve(cap);
  for (int64_t i = 0; i < cap; ++i) kept.push_back(samples[i * n / cap]);
  return kept;
}

}  // namespace

absl::StatusOr<std::unique_ptr<StageData>> StageData::Open(const StageDataOptions& options, const std::string& where) {
  if (options.dataset.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": data.dataset is empty: give a dataset directory"));
  }
  std::unique_ptr<StageData> d(new StageData());
  d->options_ = options;
  auto dataset = data::Dataset::Open(options.dataset);
  if (!dataset.ok()) {
    return absl::Status(dataset.status().code(),
                        absl::StrCat(where, ": dataset ", options.dataset, ": ", dataset.status().message()));
  }
  d->dataset_ = std::move(*dataset);
  if (options.verify) RETURN_IF_ERROR(d->dataset_->VerifyAll());
  const data::Dataset& ds = *d->dataset_;
  const data::DatasetSchema& schema = ds.schema();
  for (const char* sensor : data::kModelSensorNames) {
    if (!ds.SensorIndex(sensor).ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": dataset ", options.dataset, " has no sensor \"", sensor, "\""));
    }
  }
  if (schema.width != schema.height) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": dataset ", options.dataset, " frames are ", schema.width,
                                                   "x", schema.height, "; the models take square images"));
  }
  if (options.image_size > 0 && options.image_size > schema.width) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": dataset ", options.dataset, " frames are ", schema.width,
                                                   "x", schema.height, ", smaller than the model's input ",
                                                   options.image_size, "x", options.image_size));
  }
  if (ds.num_logs() < 3) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": dataset ", options.dataset, " has ", ds.num_logs(),
                                                   " logs; splitting by log needs at least 3"));
  }
  const std::vector<std::string> cameras = options.cameras.empty() ? schema.cameras : options.cameras;
  std::vector<int> camera_indices;
  for (const std::string& camera : cameras) {
    auto index = ds.CameraIndex(camera);
    if (!index.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": dataset ", options.dataset, " has no camera \"", camera,
                                                     "\" (it has ", absl::StrJoin(schema.cameras, ", "), ")"));
    }
    camera_indices.push_back(*index);
  }
  ASSIGN_OR_RETURN(d->splits_, data::SplitLogs(ds.num_logs(), options.split_seed));
  const std::vector<int64_t> lengths = ds.LogLengths();
  for (Split split : {Split::kTrain, Split::kValidation, Split::kTest}) {
    std::vector<data::Window> samples;
    if (options.view == SampleView::kSingleFrames) {
      ASSIGN_OR_RETURN(samples, data::MakeSingleFrames(lengths, LogsOf(d->splits_, split), camera_indices));
    } else {
      for (int camera : camera_indices) {
        ASSIGN_OR_RETURN(std::vector<data::Window> w,
                         data::MakeWindows(lengths, LogsOf(d->splits_, split), options.window, camera));
        samples.insert(samples.end(), w.begin(), w.end());
      }
    }
    samples = Subsample(std::move(samples), options.max_examples);
    const int64_t needed = split == Split::kTrain ? 2 : 1;  // batch norm needs two training examples
    if (static_cast<int64_t>(samples.size()) < needed) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": dataset ", options.dataset, ": the ", SplitName(split),
                                                     " split has ", samples.size(), " samples (logs ",
                                                     absl::StrJoin(LogsOf(d->splits_, split), ","), ")"));
    }
    d->samples_[static_cast<int>(split)] = std::move(samples);
  }
  return d;
}

data::LoaderOptions StageData::LoaderOptionsFor(Split split) const {
  data::LoaderOptions o;
  o.batch_size = options_.batch_size;
  o.window = options_.view == SampleView::kSingleFrames ? data::WindowSpec{1, 1} : options_.window;
  o.classes = options_.classes;
  o.out_width = o.out_height = options_.image_size;
  if (split == Split::kTrain) {
    o.shuffle = true;
    o.drop_last = true;
    o.seed = options_.shuffle_seed;
  } else {
    o.shuffle = options_.max_eval_batches > 0;
    o.drop_last = false;
    o.seed = DeriveSeed(options_.shuffle_seed, absl::StrCat("eval/", SplitName(split)));
  }
  return o;
}

absl::StatusOr<int64_t> StageData::BeginPass(Split split, int epoch) {
  loader_.reset();  // its threads stop before the next loader's start
  data::LoaderOptions o = LoaderOptionsFor(split);
  ASSIGN_OR_RETURN(loader_, data::Loader::Create(*dataset_, samples(split), o));
  const int64_t batches = loader_->batches_per_epoch();
  // Training epoch e is the loader's epoch e; evaluation is always epoch 0.
  if (split == Split::kTrain && epoch > 0) RETURN_IF_ERROR(loader_->Seek(batches * epoch));
  remaining_ = batches;
  return batches;
}

absl::StatusOr<data::Batch> StageData::Next() {
  if (loader_ == nullptr || remaining_ <= 0) return absl::OutOfRangeError("the pass has no more batches");
  --remaining_;
  return loader_->Next();
}

absl::StatusOr<std::unique_ptr<data::Loader>> StageData::OrderedLoader(Split split, int batch_size) const {
  data::LoaderOptions o = LoaderOptionsFor(split);
  o.batch_size = batch_size;
  o.shuffle = false;
  o.drop_last = false;
  return data::Loader::Create(*dataset_, samples(split), o);
}

absl::StatusOr<std::unique_ptr<data::Loader>> StageData::SpacedLoader(Split split, int n) const {
  const std::vector<data::Window>& all = samples(split);
  std::vector<data::Window> spaced;
  const size_t count = std::min(all.size(), static_cast<size_t>(std::max(n, 1)));
  for (size_t i = 0; i < count; ++i) spaced.push_back(all[i * all.size() / count]);
  data::LoaderOptions o = LoaderOptionsFor(split);
  o.batch_size = static_cast<int>(std::max<size_t>(count, 1));
  o.shuffle = false;
  o.drop_last = false;
  return data::Loader::Create(*dataset_, spaced, o);
}

absl::Status StageData::WriteSplitSummary(const std::string& path) const {
  std::vector<data::SplitSummary> summaries;
  for (Split split : {Split::kTrain, Split::kValidation, Split::kTest}) {
    ASSIGN_OR_RETURN(data::SplitSummary s, data::SummarizeSplit(*dataset_, split == Split::kValidation ? "val" : SplitName(split),
                                                                LogsOf(splits_, split), options_.window, options_.classes));
    summaries.push_back(std::move(s));
  }
  return WriteFileAtomically(path, data::SplitSummariesToJson(summaries) + "\n");
}

at::Tensor FrameActionClasses(const at::Tensor& raw_sensors, const data::ActionClassOptions& classes) {
  const at::Tensor s = raw_sensors.to(torch::kCPU).contiguous();
  const int64_t b = s.size(0), t = s.size(1), width = s.size(2);
  at::Tensor out = torch::empty({b, t}, torch::kLong);
  const float* p = s.data_ptr<float>();
  int64_t* o = out.data_ptr<int64_t>();
  for (int64_t i = 0; i < b * t; ++i) {
    o[i] = data::ActionClass(p[i * width + 0], p[i * width + 1], p[i * width + 2], classes);
  }
  return out.to(raw_sensors.device());
}

}  // namespace carnet::train
