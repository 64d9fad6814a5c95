// The pass logic shared by the two imitation stages (CARNet's controller and
// World Models' controller): a classifier head on the features of a frozen
// backbone, trained with cross-entropy against each window's action class
// (SPEC 1.4) and selected by validation accuracy.
//
// The backbone is frozen and in eval mode, so a window's features never
// change during the stage: by default they are computed once per split (the
// first time a pass needs them, after the warm start) and every epoch then
// costs only the head. With caching off, every batch runs the backbone.
// With caching, every pass also reports the term "majority_rate": the share
// of the split's most frequent class, the bar an imitation run must clear.
#ifndef CARNET_TRAIN_FROZEN_FEATURE_CLASSIFIER_H_
#define CARNET_TRAIN_FROZEN_FEATURE_CLASSIFIER_H_

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "data/loader.h"
#include "train/health.h"
#include "train/stage.h"
#include "train/stage_data.h"

namespace carnet::train {

class FrozenFeatureClassifier {
 public:
  // The backbone's features of a batch (B, F), computed without gradients.
  using FeaturesFn = std::function<absl::StatusOr<at::Tensor>(const data::Batch& batch)>;
  // The head's logits (B, classes) of features (B, F).
  using HeadFn = std::function<at::Tensor(const at::Tensor& features)>;

  // `class_weights`: one per action class for the cross-entropy; none (empty)
  // is the reference code's unweighted loss.
  FrozenFeatureClassifier(std::unique_ptr<StageData> data, FeaturesFn features, HeadFn head,
                          const std::vector<float>& class_weights, bool cache_features, uint64_t shuffle_seed,
                          c10::Device device);

  absl::StatusOr<int64_t> BeginPass(Split split, int epoch);
  absl::StatusOr<BatchOutput> NextBatch();

  StageData& data() { return *data_; }

 private:
  struct Cached {
    at::Tensor features, labels;  // (N, F), (N) on the device
    double majority_rate = 0;     // % of the most frequent label: what answering it always would score
  };
  absl::StatusOr<const Cached*> CachedSplit(Split split);

  std::unique_ptr<StageData> data_;
  FeaturesFn features_;
  HeadFn head_;
  at::Tensor class_weights_;
  bool cache_features_;
  uint64_t shuffle_seed_;
  c10::Device device_;
  std::array<std::unique_ptr<Cached>, 3> cache_;
  const Cached* pass_cache_ = nullptr;
  std::vector<std::vector<int64_t>> pass_batches_;
  size_t next_ = 0;
};

// The Stage side of a controller kind, over Base (a Stage that holds the
// model): every pass is its classifier's, the epoch is chosen by validation
// accuracy, the health check is the majority-class bar, and the artifact is
// the split summary. The derived stage makes `classifier_` in its
// constructor, where its features and head are known.
template <typename Base>
class ClassifierStage : public Base {
 public:
  using Base::Base;
  bool selects_by_accuracy() const override { return true; }
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override { return classifier_->BeginPass(split, epoch); }
  absl::StatusOr<BatchOutput> NextBatch() override { return classifier_->NextBatch(); }
  absl::Status WriteArtifacts(const std::string& run_dir) override {
    return classifier_->data().WriteSplitSummary(run_dir + "/splits.json");
  }
  absl::StatusOr<std::vector<HealthCheck>> Health(const Json& best) override { return ClassifierHealth(best); }

 protected:
  std::unique_ptr<FrozenFeatureClassifier> classifier_;
};

}  // namespace carnet::train

#endif  // CARNET_TRAIN_FROZEN_FEATURE_CLASSIFIER_H_
