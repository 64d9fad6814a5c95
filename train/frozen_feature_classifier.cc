#include "train/frozen_feature_classifier.h"

#include <torch/types.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "models/controller.h"

namespace carnet::train {

FrozenFeatureClassifier::FrozenFeatureClassifier(std::unique_ptr<StageData> data, FeaturesFn features, HeadFn head,
                                                 const std::vector<float>& class_weights, bool cache_features,
                                                 uint64_t shuffle_seed, c10::Device device)
    : data_(std::move(data)),
      features_(std::move(features)),
      head_(std::move(head)),
      class_weights_(class_weights.empty() ? at::Tensor() : torch::tensor(class_weights).to(device)),
      cache_features_(cache_features),
      shuffle_seed_(shuffle_seed),
      device_(device) {}

absl::StatusOr<const FrozenFeatureClassifier::Cached*> FrozenFeatureClassifier::CachedSplit(Split split) {
  std::unique_ptr<Cached>& slot = cache_[static_cast<int>(split)];
  if (slot != nullptr) return slot.get();
  torch::NoGradGuard no_grad;  // BeginPass(kTrain) runs outside the engine's evaluation guard
  ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->OrderedLoader(split, 64));
  std::vector<at::Tensor> features, labels;
  for (int64_t b = 0; b < loader->batches_per_epoch(); ++b) {
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    ASSIGN_OR_RETURN(at::Tensor f, features_(batch));
    features.push_back(f.detach());
    labels.push_back(batch.labels.to(device_));
  }
  slot = std::make_unique<Cached>(Cached{torch::cat(features), torch::cat(labels), 0.0});
  const at::Tensor counts = torch::bincount(slot->labels.to(torch::kCPU));
  slot->majority_rate = 100.0 * counts.max().item<double>() / static_cast<double>(slot->labels.size(0));
  return slot.get();
}

absl::StatusOr<int64_t> FrozenFeatureClassifier::BeginPass(Split split, int epoch) {
  if (!cache_features_) {
    pass_cache_ = nullptr;
    return data_->BeginPass(split, epoch);
  }
  ASSIGN_OR_RETURN(pass_cache_, CachedSplit(split));
  const bool train = split == Split::kTrain;
  const bool seeded_eval = !train && data_->options().max_eval_batches > 0;
  // The same orders as StageData's loader passes: shuffled per epoch for
  // training, a fixed seeded order for capped evaluation, else in order.
  const uint64_t seed = train ? shuffle_seed_ : DeriveSeed(shuffle_seed_, absl::StrCat("eval/", SplitName(split)));
  pass_batches_ = IndexBatches(pass_cache_->features.size(0), data_->options().batch_size, train || seeded_eval, seed,
                               train ? epoch : 0);
  next_ = 0;
  return static_cast<int64_t>(pass_batches_.size());
}

absl::StatusOr<BatchOutput> FrozenFeatureClassifier::NextBatch() {
  at::Tensor features, labels;
  if (pass_cache_ == nullptr) {
    ASSIGN_OR_RETURN(data::Batch batch, data_->Next());
    ASSIGN_OR_RETURN(features, features_(batch));
    labels = batch.labels.to(device_);
  } else {
    if (next_ >= pass_batches_.size()) return absl::OutOfRangeError("the pass has no more batches");
    const at::Tensor index = torch::tensor(pass_batches_[next_++], torch::kLong).to(device_);
    features = pass_cache_->features.index_select(0, index);
    labels = pass_cache_->labels.index_select(0, index);
  }
  const at::Tensor logits = head_(features);
  BatchOutput out;
  out.loss = models::ImitationLoss(logits, labels, class_weights_);
  out.count = labels.size(0);
  out.correct = logits.argmax(1).eq(labels).sum().item<int64_t>();
  if (pass_cache_ != nullptr) out.terms["majority_rate"] = pass_cache_->majority_rate;
  return out;
}

}  // namespace carnet::train
