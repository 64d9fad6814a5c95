#include "rl/prioritized_replay.h"

#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"

namespace carnet::rl {
namespace {

at::ScalarType DType(ObsStorage storage) {
  switch (storage) {
    case ObsStorage::kUint8:
      return at::kByte;
    case ObsStorage::kFloat16:
      return at::kHalf;
    case ObsStorage::kFloat32:
      break;
  }
  return at::kFloat;
}

std::vector<int64_t> WithLeading(int64_t n, const std::vector<int64_t>& shape) {
  std::vector<int64_t> s = {n};
  s.insert(s.end(), shape.begin(), shape.end());
  return s;
}

template <typename T>
at::Tensor VectorTensor(const std::vector<T>& v, at::ScalarType type) {
  return torch::from_blob(const_cast<T*>(v.data()), {static_cast<int64_t>(v.size())}, type).clone();
}

template <typename T>
absl::Status ReadVector(torch::serialize::InputArchive& archive, const std::string& key, at::ScalarType type,
                        std::vector<T>* out) {
  at::Tensor t;
  if (!archive.try_read(key, t)) return absl::DataLossError(absl::StrCat("replay checkpoint: missing '", key, "'"));
  if (t.scalar_type() != type || t.dim() != 1 || t.size(0) != static_cast<int64_t>(out->size())) {
    return absl::DataLossError(absl::StrCat("replay checkpoint: '", key, "' has shape ",
                                            absl::StrJoin(t.sizes().vec(), "x"), ", want ", out->size()));
  }
  std::memcpy(out->data(), t.contiguous().data_ptr(), out->size() * sizeof(T));
  return absl::OkStatus();
}

absl::StatusOr<int64_t> ReadInt(torch::serialize::InputArchive& archive, const std::string& key) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isInt()) {
    return absl::DataLossError(absl::StrCat("replay checkpoint: missing integer '", key, "'"));
  }
  return v.toInt();
}

}  // namespace

absl::StatusOr<ObsStorage> ParseObsStorage(absl::string_view name) {
  if (name == "uint8") return ObsStorage::kUint8;
  if (name == "float16") return ObsStorage::kFloat16;
  if (name == "float32") return ObsStorage::kFloat32;
  return absl::InvalidArgumentError(
      absl::StrCat("replay storage '", std::string(name), "': want uint8, float16 or float32"));
}

std::string ObsStorageName(ObsStorage storage) {
  switch (storage) {
    case ObsStorage::kUint8:
      return "uint8";
    case ObsStorage::kFloat16:
      return "float16";
    case ObsStorage::kFloat32:
      break;
  }
  return "float32";
}

absl::StatusOr<std::unique_ptr<PrioritizedReplay>> PrioritizedReplay::Create(const ReplayConfig& config,
                                                                              std::vector<int64_t> obs_shape,
                                                                              uint64_t seed) {
  if (config.capacity < 1) return absl::InvalidArgumentError(absl::StrCat("replay capacity ", config.capacity, " < 1"));
  if (!(config.alpha >= 0)) return absl::InvalidArgumentError(absl::StrCat("replay alpha ", config.alpha, " < 0"));
  for (double beta : {config.beta_start, config.beta_end}) {
    if (!(beta >= 0 && beta <= 1)) {
      return absl::InvalidArgumentError(absl::StrCat("replay beta ", beta, " outside [0, 1]"));
    }
  }
  if (!(config.priority_epsilon > 0)) {
    return absl::InvalidArgumentError(absl::StrCat("replay priority_epsilon ", config.priority_epsilon, " <= 0"));
  }
  for (int64_t d : obs_shape) {
    if (d < 1) return absl::InvalidArgumentError(absl::StrCat("replay obs_shape has dimension ", d));
  }
  std::unique_ptr<PrioritizedReplay> replay(new PrioritizedReplay(config, std::move(obs_shape), seed));
  std::fprintf(stderr, "%s\n", replay->Describe().c_str());
  return replay;
}

PrioritizedReplay::PrioritizedReplay(const ReplayConfig& config, std::vector<int64_t> obs_shape, uint64_t seed)
    : config_(config),
      obs_shape_(std::move(obs_shape)),
      actions_(config.capacity, 0),
      rewards_(config.capacity, 0.f),
      discounts_(config.capacity, 0.f),
      tree_(config.capacity),
      rng_(seed) {
  const auto options = torch::TensorOptions().dtype(DType(config.storage));
  obs_ = torch::zeros(WithLeading(config.capacity, obs_shape_), options);
  next_obs_ = torch::zeros(WithLeading(config.capacity, obs_shape_), options);
}

absl::Status PrioritizedReplay::Add(const Transition& t) {
  for (const at::Tensor* obs : {&t.obs, &t.next_obs}) {
    if (!obs->defined() || obs->sizes().vec() != obs_shape_) {
      return absl::InvalidArgumentError(
          absl::StrCat("replay Add: observation shape ", obs->defined() ? absl::StrJoin(obs->sizes().vec(), "x") : "none",
                       ", want ", absl::StrJoin(obs_shape_, "x")));
    }
    if (config_.storage == ObsStorage::kUint8 && obs->scalar_type() != at::kByte) {
      return absl::InvalidArgumentError("replay Add: uint8 storage takes uint8 observations (frames), got float");
    }
  }
  if (t.action < 0) return absl::InvalidArgumentError(absl::StrCat("replay Add: action ", t.action, " < 0"));
  obs_[next_].copy_(t.obs);
  next_obs_[next_].copy_(t.next_obs);
  actions_[next_] = t.action;
  rewards_[next_] = t.reward;
  discounts_[next_] = t.discount;
  tree_.Set(next_, std::pow(max_priority_, config_.alpha));
  next_ = (next_ + 1) % config_.capacity;
  size_ = std::min(size_ + 1, config_.capacity);
  return absl::OkStatus();
}

double PrioritizedReplay::Probability(int64_t index) const { return tree_.Get(index) / tree_.Total(); }

absl::StatusOr<ReplayBatch> PrioritizedReplay::Sample(int64_t batch_size, double beta) {
  if (size_ < 1) return absl::FailedPreconditionError("replay Sample: the buffer is empty");
  if (batch_size < 1) return absl::InvalidArgumentError(absl::StrCat("replay Sample: batch_size ", batch_size));
  ReplayBatch batch;
  batch.indices.resize(batch_size);
  std::vector<float> weights(batch_size), rewards(batch_size), discounts(batch_size);
  std::vector<int64_t> actions(batch_size);
  const double total = tree_.Total();
  const double segment = total / batch_size;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // The largest weight belongs to the least likely transition; dividing by
  // it keeps every weight in (0, 1].
  const double max_weight = std::pow(size_ * tree_.Min() / total, -beta);
  for (int64_t i = 0; i < batch_size; ++i) {
    const double mass = std::min((i + uniform(rng_)) * segment, total);
    const int64_t slot = tree_.FindPrefixSum(mass);
    batch.indices[i] = slot;
    weights[i] = static_cast<float>(std::pow(size_ * tree_.Get(slot) / total, -beta) / max_weight);
    actions[i] = actions_[slot];
    rewards[i] = rewards_[slot];
    discounts[i] = discounts_[slot];
  }
  const at::Tensor index = VectorTensor(batch.indices, at::kLong);
  batch.obs = obs_.index_select(0, index).to(at::kFloat);
  batch.next_obs = next_obs_.index_select(0, index).to(at::kFloat);
  batch.actions = VectorTensor(actions, at::kLong);
  batch.rewards = VectorTensor(rewards, at::kFloat);
  batch.discounts = VectorTensor(discounts, at::kFloat);
  batch.weights = VectorTensor(weights, at::kFloat);
  return batch;
}

absl::Status PrioritizedReplay::UpdatePriorities(const std::vector<int64_t>& indices,
                                                 const std::vector<double>& td_errors) {
  if (indices.size() != td_errors.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("replay UpdatePriorities: ", indices.size(), " indices but ", td_errors.size(), " errors"));
  }
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] < 0 || indices[k] >= size_ || !std::isfinite(td_errors[k])) {
      return absl::InvalidArgumentError(absl::StrCat("replay UpdatePriorities: slot ", indices[k], " (size ", size_,
                                                     ") with TD error ", td_errors[k]));
    }
    const double priority = std::abs(td_errors[k]) + config_.priority_epsilon;
    max_priority_ = std::max(max_priority_, priority);
    tree_.Set(indices[k], std::pow(priority, config_.alpha));
  }
  return absl::OkStatus();
}

double PrioritizedReplay::BetaAt(int64_t step) const {
  const double f = config_.beta_anneal_steps > 0
                       ? std::min(1.0, static_cast<double>(step) / config_.beta_anneal_steps)
                       : 1.0;
  return config_.beta_start + (config_.beta_end - config_.beta_start) * f;
}

int64_t PrioritizedReplay::MemoryBytes() const {
  const int64_t columns = config_.capacity * (sizeof(int64_t) + 2 * sizeof(float));
  return obs_.nbytes() + next_obs_.nbytes() + columns + tree_.MemoryBytes();
}

std::string PrioritizedReplay::Describe() const {
  return absl::StrFormat("prioritized replay: capacity %d, obs [%s] %s (obs + next_obs), alpha %g, %.2f MiB",
                         config_.capacity, absl::StrJoin(obs_shape_, "x"), ObsStorageName(config_.storage),
                         config_.alpha, MemoryBytes() / (1024.0 * 1024.0));
}

void PrioritizedReplay::SaveTo(torch::serialize::OutputArchive& archive) const {
  archive.write("capacity", c10::IValue(config_.capacity));
  archive.write("storage", c10::IValue(ObsStorageName(config_.storage)));
  archive.write("obs_shape", VectorTensor(obs_shape_, at::kLong));
  archive.write("obs", obs_);
  archive.write("next_obs", next_obs_);
  archive.write("actions", VectorTensor(actions_, at::kLong));
  archive.write("rewards", VectorTensor(rewards_, at::kFloat));
  archive.write("discounts", VectorTensor(discounts_, at::kFloat));
  std::vector<double> leaves(config_.capacity);
  for (int64_t i = 0; i < config_.capacity; ++i) leaves[i] = tree_.Get(i);
  archive.write("leaves", VectorTensor(leaves, at::kDouble));
  archive.write("max_priority", c10::IValue(max_priority_));
  archive.write("size", c10::IValue(size_));
  archive.write("next", c10::IValue(next_));
  std::ostringstream rng;
  rng << rng_;
  archive.write("rng", c10::IValue(rng.str()));
}

absl::Status PrioritizedReplay::LoadFrom(torch::serialize::InputArchive& archive) {
  ASSIGN_OR_RETURN(const int64_t capacity, ReadInt(archive, "capacity"));
  if (capacity != config_.capacity) {
    return absl::FailedPreconditionError(
        absl::StrCat("replay checkpoint: capacity ", capacity, " but this buffer has ", config_.capacity));
  }
  c10::IValue storage, max_priority, rng;
  if (!archive.try_read("storage", storage) || !storage.isString() ||
      storage.toStringRef() != ObsStorageName(config_.storage)) {
    return absl::FailedPreconditionError(absl::StrCat("replay checkpoint: storage '",
                                                      storage.isString() ? storage.toStringRef() : "?",
                                                      "' but this buffer stores ", ObsStorageName(config_.storage)));
  }
  std::vector<int64_t> shape(obs_shape_.size());
  absl::Status s = ReadVector(archive, "obs_shape", at::kLong, &shape);
  if (!s.ok() || shape != obs_shape_) {
    return absl::FailedPreconditionError(
        absl::StrCat("replay checkpoint: obs_shape differs from this buffer's [", absl::StrJoin(obs_shape_, "x"), "]"));
  }
  at::Tensor obs, next_obs;
  if (!archive.try_read("obs", obs) || !archive.try_read("next_obs", next_obs) ||
      obs.sizes() != obs_.sizes() || next_obs.sizes() != next_obs_.sizes() ||
      obs.scalar_type() != obs_.scalar_type() || next_obs.scalar_type() != next_obs_.scalar_type()) {
    return absl::DataLossError("replay checkpoint: 'obs' / 'next_obs' missing or of the wrong shape or type");
  }
  // Read everything before changing anything: a failed load leaves the buffer as it was.
  std::vector<double> leaves(config_.capacity);
  std::vector<int64_t> actions(config_.capacity);
  std::vector<float> rewards(config_.capacity), discounts(config_.capacity);
  RETURN_IF_ERROR(ReadVector(archive, "actions", at::kLong, &actions));
  RETURN_IF_ERROR(ReadVector(archive, "rewards", at::kFloat, &rewards));
  RETURN_IF_ERROR(ReadVector(archive, "discounts", at::kFloat, &discounts));
  RETURN_IF_ERROR(ReadVector(archive, "leaves", at::kDouble, &leaves));
  ASSIGN_OR_RETURN(const int64_t size, ReadInt(archive, "size"));
  ASSIGN_OR_RETURN(const int64_t next, ReadInt(archive, "next"));
  if (size < 0 || size > capacity || next < 0 || next >= capacity) {
    return absl::DataLossError(absl::StrCat("replay checkpoint: size ", size, " / next ", next, " outside capacity ", capacity));
  }
  if (!archive.try_read("max_priority", max_priority) || !max_priority.isDouble() ||
      !archive.try_read("rng", rng) || !rng.isString()) {
    return absl::DataLossError("replay checkpoint: missing 'max_priority' or 'rng'");
  }
  obs_.copy_(obs);
  next_obs_.copy_(next_obs);
  actions_ = std::move(actions);
  rewards_ = std::move(rewards);
  discounts_ = std::move(discounts);
  size_ = size;
  next_ = next;
  max_priority_ = max_priority.toDouble();
  tree_ = SumTree(config_.capacity);
  for (int64_t i = 0; i < size_; ++i) tree_.Set(i, leaves[i]);
  std::istringstream rng_state(rng.toStringRef());
  rng_state >> rng_;
  return absl::OkStatus();
}

}  // namespace carnet::rl
