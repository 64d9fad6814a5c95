#include "train/engine.h"

#include <sys/stat.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/atomic_file.h"
#include "core/process_time.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "core/torch_runtime.h"
#include "models/fast_layers.h"
#include "models/freeze.h"
#include "train/run_dir.h"
#include "train/stage_store.h"

namespace carnet::train {
namespace {

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// ---- checkpoint (de)serialisation ------------------------------------------

void WriteDict(torch::serialize::OutputArchive& archive, const std::string& key, const TensorDict& dict) {
  c10::List<std::string> names;
  c10::List<at::Tensor> tensors;
  for (const auto& [name, tensor] : dict) {
    names.push_back(name);
    tensors.push_back(tensor.detach().cpu());
  }
  archive.write(key + "_names", c10::IValue(names));
  archive.write(key + "_tensors", c10::IValue(tensors));
}

TensorDict ReadDict(torch::serialize::InputArchive& archive, const std::string& key) {
  c10::IValue names, tensors;
  archive.read(key + "_names", names);
  archive.read(key + "_tensors", tensors);
  TensorDict dict;
  const auto name_list = names.toList();
  const auto tensor_list = tensors.toTensorList();
  for (size_t i = 0; i < name_list.size(); ++i) dict[name_list.get(i).toStringRef()] = tensor_list.get(i);
  return dict;
}

std::string ArchiveBytes(torch::serialize::OutputArchive& archive) {
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

// Writes `bytes` atomically; the fault hook fires half-way, so a test can
// kill the process with a half-written temporary on disk.
absl::Status WriteWithHook(const std::string& path, const std::string& bytes, const EngineOptions& options,
                           const std::string& point) {
  ASSIGN_OR_RETURN(AtomicFileWriter writer, AtomicFileWriter::Open(path));
  const size_t half = bytes.size() / 2;
  RETURN_IF_ERROR(writer.Write(std::string_view(bytes).substr(0, half)));
  if (options.fault_hook) options.fault_hook(point);
  RETURN_IF_ERROR(writer.Write(std::string_view(bytes).substr(half)));
  return writer.Commit();
}

absl::StatusOr<torch::serialize::InputArchive> OpenArchive(const std::string& path, const c10::Device& device) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in, device);
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": unreadable checkpoint: ", e.what()));
  }
  return archive;
}

std::string ReadString(torch::serialize::InputArchive& archive, const std::string& key) {
  c10::IValue v;
  archive.read(key, v);
  return v.toStringRef();
}

at::Tensor TorchRngState() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get_state();
}

void SetTorchRngState(const at::Tensor& state) {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(state);
}

// ---- one stage --------------------------------------------------------------

// Averages of one pass over a split.
struct PassMetrics {
  double loss = 0;
  std::optional<double> accuracy;  // percent
  std::map<std::string, double> terms;
  int64_t batches = 0;
};

class PassAccumulator {
 public:
  void Add(const BatchOutput& out, double loss) {
    loss_sum_ += loss * out.count;
    count_ += out.count;
    if (out.correct >= 0) correct_ += out.correct, has_accuracy_ = true;
    for (const auto& [name, value] : out.terms) terms_[name] += value * out.count;
    ++batches_;
  }
  double mean_loss() const { return count_ > 0 ? loss_sum_ / count_ : 0.0; }
  PassMetrics Result() const {
    PassMetrics m;
    m.loss = mean_loss();
    if (has_accuracy_ && count_ > 0) m.accuracy = 100.0 * correct_ / count_;
    for (const auto& [name, sum] : terms_) m.terms[name] = sum / count_;
    m.batches = batches_;
    return m;
  }

 private:
  double loss_sum_ = 0;
  int64_t count_ = 0, correct_ = 0, batches_ = 0;
  bool has_accuracy_ = false;
  std::map<std::string, double> terms_;
};

Json MetricsJson(const PassMetrics& m) {
  Json j{{"loss", m.loss}};
  if (m.accuracy) j["accuracy"] = *m.accuracy;
  for (const auto& [name, value] : m.terms) j[name] = value;  // e.g. the joint stage's test "ms_ssim"
  return j;
}

// Where a stage trains: in its run directory, or in a shared stage entry
// (train/stage_store.h), whose checkpoints carry the stage's key instead of
// the run's spec hash.
struct StageFiles {
  std::string last, final, artifacts_dir, owner_hash;
};

StageFiles RunStageFiles(const RunSpec& run, const RunDirectory& dir, size_t index, const StageSpec& spec) {
  return {dir.CheckpointFile(absl::StrCat(index, "_", spec.name, ".last.pt")),
          dir.CheckpointFile(absl::StrCat(index, "_", spec.name, ".final.pt")), dir.path(), run.Hash()};
}

class StageTrainer {
 public:
  StageTrainer(const StageSpec& spec, StageFiles files, Stage& stage, uint64_t torch_seed, c10::Device device,
               RunDirectory& dir, const EngineOptions& options, std::vector<Json> earlier_rows)
      : spec_(spec),
        stage_(stage),
        model_(stage.model()),
        torch_seed_(torch_seed),
        device_(device),
        dir_(dir),
        options_(options),
        earlier_rows_(std::move(earlier_rows)),
        last_path_(files.last),
        final_path_(files.final),
        artifacts_dir_(files.artifacts_dir),
        owner_hash_(files.owner_hash) {}

  // Trains (or resumes) the stage and leaves final.pt (best weights, the
  // stage's result entry, its metric rows). The model holds the best
  // epoch's weights afterwards.
  absl::Status Run();

 private:
  struct Schedule {
    int next_epoch = 0;  // 0-based epoch to run next (the loader position)
    int64_t next_step = 0;
    double lr = 0;
    Json best_metric;  // null until the first epoch
    int best_epoch = 0;  // 1-based
    Json best_val;
    int since_best = 0;
    int since_lr_change = 0;
    bool stopped = false;
    std::vector<Json> rows;
  };

  void Freeze();
  void SetTrainMode();
  void MakeOptimizer(double lr);
  // *step_seconds: the wall time of the epoch's training steps alone.
  absl::StatusOr<PassMetrics> TrainEpoch(int epoch, std::unique_ptr<Progress>* progress, double* step_seconds);
  // A validation or test pass: at most max_eval_batches batches (a seeded
  // subset, the same every epoch) unless `whole_split`.
  absl::StatusOr<PassMetrics> Evaluate(Split split, int epoch, bool whole_split = false);
  absl::Status WriteCheckpoint(int epoch);
  absl::Status LoadCheckpoint();
  absl::Status CheckFrozenUnchanged() const;
  Json ScheduleJson() const;
  bool StopRequested() const { return options_.stop != nullptr && options_.stop->load(); }
  absl::Status Stopped(int epoch, int64_t step) const {
    return absl::CancelledError(absl::StrCat("stopped on request after ", Where(epoch + 1, step),
                                             "; started again, the run resumes at epoch ", schedule_.next_epoch + 1));
  }
  std::string Where(int epoch, int64_t step) const {
    return absl::StrCat("stage \"", spec_.name, "\" (", spec_.kind, "), epoch ", epoch, ", step ", step);
  }

  const StageSpec& spec_;
  Stage& stage_;
  std::shared_ptr<torch::nn::Module> model_;
  uint64_t torch_seed_;
  c10::Device device_;
  RunDirectory& dir_;
  const EngineOptions& options_;
  std::vector<Json> earlier_rows_;
  std::string last_path_, final_path_, artifacts_dir_, owner_hash_;
  std::vector<std::string> frozen_;
  std::vector<at::Tensor> trainable_;
  TensorDict frozen_snapshot_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  Schedule schedule_;
  TensorDict best_state_;
};

void StageTrainer::Freeze() {
  frozen_ = stage_.frozen_prefixes();
  trainable_ = models::FreezeParametersUnder(*model_, frozen_);
  for (const auto& [name, tensor] : ModuleState(*model_)) {
    if (models::UnderPrefix(name, frozen_)) frozen_snapshot_[name] = tensor.detach().clone();
  }
}

void StageTrainer::SetTrainMode() { models::TrainExceptUnder(*model_, frozen_); }

void StageTrainer::MakeOptimizer(double lr) {
  optimizer_ = std::make_unique<torch::optim::Adam>(
      trainable_, torch::optim::AdamOptions(lr).weight_decay(spec_.optimizer.weight_decay));
}

absl::Status StageTrainer::CheckFrozenUnchanged() const {
  const TensorDict now = ModuleState(*model_);
  for (const auto& [name, before] : frozen_snapshot_) {
    if (!torch::equal(before, now.at(name))) {
      return absl::InternalError(absl::StrCat("stage \"", spec_.name, "\": frozen tensor \"", name, "\" changed"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<PassMetrics> StageTrainer::TrainEpoch(int epoch, std::unique_ptr<Progress>* progress,
                                                     double* step_seconds) {
  SetTrainMode();  // before BeginPass: a stage may run its frozen parts there (feature caches)
  ASSIGN_OR_RETURN(int64_t num_batches, stage_.BeginPass(Split::kTrain, epoch));
  if (spec_.max_train_batches > 0) num_batches = std::min(num_batches, spec_.max_train_batches);
  if (num_batches <= 0) return absl::FailedPreconditionError(absl::StrCat(Where(epoch + 1, 0), ": no training data"));
  PassAccumulator acc;
  *progress = std::make_unique<Progress>(absl::StrFormat("%s epoch %d/%d", spec_.name, epoch + 1, spec_.epochs),
                                        num_batches, "batch");
  const double steps_start = MonotonicSeconds();
  for (int64_t step = 0; step < num_batches; ++step) {
    optimizer_->zero_grad();
    ASSIGN_OR_RETURN(BatchOutput out, stage_.NextBatch());
    const double loss = out.loss.item<double>();
    if (!std::isfinite(loss)) {
      return absl::InternalError(absl::StrCat(Where(epoch + 1, step + 1), ": loss is ", loss,
                                              "; stopped, the last good checkpoint is kept"));
    }
    out.loss.backward();
    for (size_t i = 0; i < trainable_.size(); ++i) {
      const at::Tensor& g = trainable_[i].grad();
      if (g.defined() && !torch::isfinite(g).all().item<bool>()) {
        return absl::InternalError(absl::StrCat(Where(epoch + 1, step + 1), ": gradient of parameter ", i,
                                                " holds NaN or Inf; stopped, the last good checkpoint is kept"));
      }
    }
    optimizer_->step();
    acc.Add(out, loss);
    (*progress)->Update(step + 1, absl::StrFormat("loss %.5f", acc.mean_loss()));
    if (options_.fault_hook) options_.fault_hook(absl::StrCat("step:", spec_.name, ":", epoch + 1, ":", step + 1));
    if (StopRequested()) return Stopped(epoch, step + 1);
  }
  *step_seconds = MonotonicSeconds() - steps_start;
  return acc.Result();
}

absl::StatusOr<PassMetrics> StageTrainer::Evaluate(Split split, int epoch, bool whole_split) {
  torch::NoGradGuard no_grad;
  model_->eval();
  ASSIGN_OR_RETURN(int64_t num_batches, stage_.BeginPass(split, 0));
  if (spec_.max_eval_batches > 0 && !whole_split) num_batches = std::min(num_batches, spec_.max_eval_batches);
  if (num_batches <= 0) {
    return absl::FailedPreconditionError(absl::StrCat(Where(epoch, 0), ": the ", SplitName(split), " split is empty"));
  }
  PassAccumulator acc;
  for (int64_t step = 0; step < num_batches; ++step) {
    ASSIGN_OR_RETURN(BatchOutput out, stage_.NextBatch());
    const double loss = out.loss.item<double>();
    if (!std::isfinite(loss)) {
      return absl::InternalError(absl::StrCat(Where(epoch, 0), ": ", SplitName(split), " loss is ", loss));
    }
    acc.Add(out, loss);
  }
  return acc.Result();
}

Json StageTrainer::ScheduleJson() const {
  const Schedule& s = schedule_;
  return Json{{"next_epoch", s.next_epoch}, {"next_step", s.next_step}, {"lr", s.lr},
              {"best_metric", s.best_metric}, {"best_epoch", s.best_epoch}, {"best_val", s.best_val},
              {"since_best", s.since_best}, {"since_lr_change", s.since_lr_change}, {"stopped", s.stopped},
              {"rows", s.rows}};
}

absl::Status StageTrainer::WriteCheckpoint(int epoch) {
  torch::serialize::OutputArchive archive;
  WriteDict(archive, "model", ModuleState(*model_));
  WriteDict(archive, "best", best_state_);
  torch::serialize::OutputArchive optimizer;
  optimizer_->save(optimizer);
  archive.write("optimizer", optimizer);
  archive.write("torch_rng", TorchRngState(), /*is_buffer=*/true);
  archive.write("schedule", c10::IValue(ScheduleJson().dump()));
  archive.write("spec_hash", c10::IValue(owner_hash_));
  return WriteWithHook(last_path_, ArchiveBytes(archive), options_, absl::StrCat("checkpoint:", spec_.name, ":", epoch));
}

absl::Status StageTrainer::LoadCheckpoint() {
  ASSIGN_OR_RETURN(auto archive, OpenArchive(last_path_, device_));
  if (ReadString(archive, "spec_hash") != owner_hash_) {
    return absl::FailedPreconditionError(absl::StrCat(last_path_, ": written by another spec"));
  }
  RETURN_IF_ERROR(LoadModuleState(*model_, ReadDict(archive, "model"), "", last_path_));
  best_state_ = ReadDict(archive, "best");
  const Json s = Json::parse(ReadString(archive, "schedule"));
  schedule_.next_epoch = s.at("next_epoch");
  schedule_.next_step = s.at("next_step");
  schedule_.lr = s.at("lr");
  schedule_.best_metric = s.at("best_metric");
  schedule_.best_epoch = s.at("best_epoch");
  schedule_.best_val = s.at("best_val");
  schedule_.since_best = s.at("since_best");
  schedule_.since_lr_change = s.at("since_lr_change");
  schedule_.stopped = s.at("stopped");
  schedule_.rows = s.at("rows").get<std::vector<Json>>();
  MakeOptimizer(schedule_.lr);
  torch::serialize::InputArchive optimizer;
  archive.read("optimizer", optimizer);
  optimizer_->load(optimizer);
  at::Tensor rng;
  archive.read("torch_rng", rng, /*is_buffer=*/true);
  SetTorchRngState(rng);
  return absl::OkStatus();
}

absl::Status StageTrainer::Run() {
  const double sitting_wall = MonotonicSeconds(), sitting_cpu = ProcessCpuSeconds(), load_start = LoadAverage1m();
  Freeze();
  if (trainable_.empty()) return absl::InvalidArgumentError(absl::StrCat("stage \"", spec_.name, "\": nothing to train"));
  const bool by_accuracy = stage_.selects_by_accuracy();
  if (FileExists(last_path_)) {
    RETURN_IF_ERROR(LoadCheckpoint());
    RETURN_IF_ERROR(CheckFrozenUnchanged());  // the checkpoint must agree with the warm start
    std::vector<Json> rows = earlier_rows_;
    rows.insert(rows.end(), schedule_.rows.begin(), schedule_.rows.end());
    RETURN_IF_ERROR(dir_.WriteMetrics(rows));
    std::fprintf(stderr, "%s: resuming at epoch %d from %s\n", spec_.name.c_str(), schedule_.next_epoch + 1,
                 last_path_.c_str());
  } else {
    SeedTorch(torch_seed_);
    schedule_.lr = spec_.optimizer.lr;
    MakeOptimizer(schedule_.lr);
  }
  while (!schedule_.stopped && schedule_.next_epoch < spec_.epochs) {
    const int epoch = schedule_.next_epoch;
    if (StopRequested()) return Stopped(epoch, 0);
    const double start = MonotonicSeconds();
    std::unique_ptr<Progress> progress;
    double step_seconds = 0;
    ASSIGN_OR_RETURN(PassMetrics train, TrainEpoch(epoch, &progress, &step_seconds));
    const double eval_start = MonotonicSeconds();
    ASSIGN_OR_RETURN(PassMetrics val, Evaluate(Split::kValidation, epoch + 1));
    const double eval_seconds = MonotonicSeconds() - eval_start;
    const double seconds = MonotonicSeconds() - start;
    if (by_accuracy && !val.accuracy) {
      return absl::InternalError(absl::StrCat("stage \"", spec_.name, "\" selects by accuracy but reports none"));
    }
    const double metric = by_accuracy ? *val.accuracy : val.loss;
    const double margin = spec_.min_improvement;
    const bool improved =
        schedule_.best_metric.is_null() ||
        (by_accuracy ? metric > schedule_.best_metric.get<double>() * (1 + margin)
                     : metric < schedule_.best_metric.get<double>() - margin * std::abs(schedule_.best_metric.get<double>()));
    Json row{{"stage", spec_.name}, {"epoch", epoch + 1}, {"train_loss", train.loss}, {"val_loss", val.loss},
             {"val_metric", metric}, {"lr", schedule_.lr}, {"epoch_seconds", seconds},
             {"step_seconds", step_seconds}, {"eval_seconds", eval_seconds}};
    if (train.accuracy) row["train_accuracy"] = *train.accuracy;
    if (val.accuracy) row["val_accuracy"] = *val.accuracy;
    for (const auto& [name, v] : train.terms) row["train_" + name] = v;
    for (const auto& [name, v] : val.terms) row["val_" + name] = v;
    schedule_.rows.push_back(row);
    if (improved) {
      schedule_.best_metric = metric;
      schedule_.best_epoch = epoch + 1;
      schedule_.best_val = Json{{"val_loss", val.loss}};
      if (val.accuracy) schedule_.best_val["val_accuracy"] = *val.accuracy;
      best_state_.clear();
      for (const auto& [name, t] : ModuleState(*model_)) best_state_[name] = t.detach().clone();
      schedule_.since_best = 0;
      schedule_.since_lr_change = 0;
    } else {
      ++schedule_.since_best;
      ++schedule_.since_lr_change;
    }
    if (schedule_.since_lr_change >= spec_.patience_lr) {
      schedule_.lr *= spec_.optimizer.lr_factor;
      schedule_.since_lr_change = 0;
      if (spec_.optimizer.recreate_on_plateau) {
        MakeOptimizer(schedule_.lr);
      } else {
        for (auto& group : optimizer_->param_groups()) {
          static_cast<torch::optim::AdamOptions&>(group.options()).lr(schedule_.lr);
        }
      }
    }
    schedule_.stopped = schedule_.since_best >= spec_.patience_es;
    schedule_.next_epoch = epoch + 1;
    // One line per epoch; the stage ETA assumes it runs all its epochs.
    progress->Finish(absl::StrFormat(
        "train %.5f, val %.5f%s, lr %.3g%s, epoch %.2f s, stage ETA %.0f s", train.loss, val.loss,
        val.accuracy ? absl::StrFormat(", val acc %.2f%%", *val.accuracy) : "", row.at("lr").get<double>(),
        improved ? " (best)" : "", seconds,
        schedule_.stopped ? 0.0 : seconds * (spec_.epochs - schedule_.next_epoch)));
    RETURN_IF_ERROR(WriteCheckpoint(epoch + 1));
    std::vector<Json> rows = earlier_rows_;
    rows.insert(rows.end(), schedule_.rows.begin(), schedule_.rows.end());
    RETURN_IF_ERROR(dir_.WriteMetrics(rows));
    if (options_.fault_hook) options_.fault_hook(absl::StrCat("epoch_end:", spec_.name, ":", epoch + 1));
  }
  RETURN_IF_ERROR(CheckFrozenUnchanged());
  RETURN_IF_ERROR(LoadModuleState(*model_, best_state_, "", "best epoch"));
  // The chosen epoch on every window of the test split: the number verdicts
  // rest on must not depend on the per-epoch cap.
  ASSIGN_OR_RETURN(PassMetrics test, Evaluate(Split::kTest, schedule_.best_epoch, /*whole_split=*/true));
  std::vector<HealthCheck> health;
  {
    model_->eval();
    torch::NoGradGuard no_grad;
    RETURN_IF_ERROR(stage_.WriteArtifacts(artifacts_dir_));
    ASSIGN_OR_RETURN(health, stage_.Health(schedule_.rows.at(schedule_.best_epoch - 1)));
  }
  Json result{{"name", spec_.name},
              {"kind", spec_.kind},
              {"best_epoch", schedule_.best_epoch},
              {"epochs_run", schedule_.next_epoch},
              {"stopped_early", schedule_.stopped},
              {"best", schedule_.best_val},
              {"test", MetricsJson(test)}};
  for (const HealthCheck& c : health) {
    result["health"][c.name] = Json{{"value", c.value}, {"bound", c.bound}, {"at_least", c.at_least},
                                    {"ok", c.ok()}, {"what", c.what}};
  }
  torch::serialize::OutputArchive archive;
  WriteDict(archive, "best", best_state_);
  archive.write("result", c10::IValue(result.dump()));
  archive.write("rows", c10::IValue(Json(schedule_.rows).dump()));
  archive.write("spec_hash", c10::IValue(owner_hash_));
  RETURN_IF_ERROR(WriteWithHook(final_path_, ArchiveBytes(archive), options_, "final:" + spec_.name));
  std::remove(last_path_.c_str());
  // Where the time went (run.json, not the results): the epochs' sums cover
  // every sitting of a resumed stage; CPU against wall time and the load
  // say whether a slow stage was the code or a shared machine.
  double epoch_seconds = 0, step_seconds = 0, eval_seconds = 0;
  for (const Json& row : schedule_.rows) {
    epoch_seconds += row.value("epoch_seconds", 0.0);
    step_seconds += row.value("step_seconds", 0.0);
    eval_seconds += row.value("eval_seconds", 0.0);
  }
  return dir_.RecordStageTimes(
      spec_.name, Json{{"epochs", schedule_.rows.size()},
                       {"epoch_seconds", epoch_seconds},
                       {"step_seconds", step_seconds},
                       {"eval_seconds", eval_seconds},
                       {"last_sitting_wall_seconds", MonotonicSeconds() - sitting_wall},
                       {"last_sitting_cpu_seconds", ProcessCpuSeconds() - sitting_cpu},
                       {"load_average_start", load_start},
                       {"load_average_end", LoadAverage1m()}});
}

// ---- the run ----------------------------------------------------------------

absl::StatusOr<c10::Device> ResolveDevice(const RunSpec& spec) {
  if (spec.device == "cuda") {
    if (!CudaAvailable()) {
      return absl::FailedPreconditionError(
          "device: \"cuda\" requested but the linked LibTorch has no usable CUDA device");
    }
    return c10::Device(c10::DeviceType::CUDA, 0);
  }
  return c10::Device(c10::DeviceType::CPU);
}

struct FinishedStage {
  Json result;
  TensorDict best;
  std::vector<Json> rows;
};

// `owners`: the run's spec hash and the stage's key (a shared stage's final.pt).
absl::StatusOr<FinishedStage> LoadFinal(const std::string& path, const std::vector<std::string>& owners) {
  ASSIGN_OR_RETURN(auto archive, OpenArchive(path, c10::Device(c10::DeviceType::CPU)));
  FinishedStage f;
  // A readable archive with a missing or damaged record is damage too, not an exception.
  try {
    const std::string owner = ReadString(archive, "spec_hash");
    if (std::find(owners.begin(), owners.end(), owner) == owners.end()) {
      return absl::FailedPreconditionError(absl::StrCat(path, ": written by another spec"));
    }
    f.result = Json::parse(ReadString(archive, "result"), nullptr, /*allow_exceptions=*/false);
    const Json rows = Json::parse(ReadString(archive, "rows"), nullptr, /*allow_exceptions=*/false);
    if (!f.result.is_object() || !rows.is_array()) {
      return absl::DataLossError(absl::StrCat(path, ": damaged: \"result\" or \"rows\" is not JSON of its shape"));
    }
    f.rows = rows.get<std::vector<Json>>();
    f.best = ReadDict(archive, "best");
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": damaged: ", e.what()));
  }
  return f;
}

// Stage `s` from the shared store: trained in its entry, under the entry's
// lock, unless another run has finished it (a killed trainer's checkpoint is
// resumed by whoever takes the lock next); then linked into this run. True
// when this process trained it.
absl::StatusOr<bool> TrainShared(const StageEntry& entry, const Json& key_document, const StageSpec& s, Stage& stage,
                                 uint64_t torch_seed, c10::Device device, RunDirectory& dir,
                                 const EngineOptions& options, const std::vector<Json>& rows,
                                 const std::string& run_final) {
  bool trained = false;
  if (!entry.Finished()) {
    ASSIGN_OR_RETURN(auto lock, entry.Acquire(key_document));
    if (!entry.Finished()) {
      StageFiles files{entry.last_path(), entry.final_path(), entry.artifacts_dir(), entry.key()};
      StageTrainer trainer(s, files, stage, torch_seed, device, dir, options, rows);
      RETURN_IF_ERROR(trainer.Run());
      trained = true;
    }
  }
  RETURN_IF_ERROR(entry.CopyArtifactsTo(dir.path()));
  RETURN_IF_ERROR(entry.LinkFinalTo(run_final));
  return trained;
}

// run.json's "shared_stages": which stored entry each shared stage came from.
absl::Status RecordSharedStage(const RunDirectory& dir, const std::string& stage, const StageEntry& entry,
                               bool trained) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(dir.File("run.json")));
  Json record = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!record.is_object()) return absl::DataLossError(absl::StrCat(dir.File("run.json"), ": not a JSON object"));
  record["shared_stages"][stage] = Json{{"key", entry.key()}, {"entry", entry.path()}, {"trained", trained}};
  return WriteFileAtomically(dir.File("run.json"), record.dump(2) + "\n");
}

// The kind of the stage named `name` (init_from names an earlier stage).
std::string SourceKind(const RunSpec& spec, const std::string& name) {
  for (const StageSpec& s : spec.stages) {
    if (s.name == name) return s.kind;
  }
  return "";
}

Json Headline(const Json& stage_result) {
  Json m = Json::object();
  const Json& best = stage_result.at("best");
  const Json& test = stage_result.at("test");
  m["val_loss"] = best.at("val_loss");
  m["test_loss"] = test.at("loss");
  if (best.contains("val_accuracy")) m["val_accuracy"] = best.at("val_accuracy");
  if (test.contains("accuracy")) m["test_accuracy"] = test.at("accuracy");
  return m;
}

}  // namespace

absl::StatusOr<TensorDict> LoadFinishedStageWeights(const std::string& run_dir, const std::string& stage_name) {
  const std::string spec_path = run_dir + "/spec.json";
  ASSIGN_OR_RETURN(std::string spec_text, ReadFile(spec_path));
  // A damaged spec.json (cut, emptied, edited) is a value, not an exception.
  const Json spec = Json::parse(spec_text, nullptr, /*allow_exceptions=*/false);
  if (spec.is_discarded() || !spec.is_object() || !spec.contains("stages") || !spec["stages"].is_array()) {
    return absl::DataLossError(
        absl::StrCat(spec_path, ": damaged: not a JSON object with a \"stages\" list (train the run again)"));
  }
  const Json& stages = spec["stages"];
  for (size_t i = 0; i < stages.size(); ++i) {
    if (!stages[i].is_object() || !stages[i].contains("name") || !stages[i]["name"].is_string()) {
      return absl::DataLossError(absl::StrCat(spec_path, ": damaged: stages[", i, "] has no string \"name\""));
    }
    if (stages[i]["name"] != stage_name) continue;
    const std::string path = absl::StrCat(run_dir, "/checkpoints/", i, "_", stage_name, ".final.pt");
    absl::StatusOr<torch::serialize::InputArchive> archive = OpenArchive(path, c10::Device(c10::DeviceType::CPU));
    absl::StatusOr<TensorDict> best = absl::UnknownError("unread");
    if (!archive.ok()) {
      best = archive.status();
    } else {
      try {
        best = ReadDict(*archive, "best");
      } catch (const std::exception& e) {
        best = absl::DataLossError(absl::StrCat(path, ": damaged: ", e.what()));
      }
    }
    if (best.ok() || best.status().code() != absl::StatusCode::kDataLoss) return best;
    // A shared stage: run.json names the store entry the file is a link of.
    absl::StatusOr<std::string> record_text = ReadFile(run_dir + "/run.json");
    const Json record = record_text.ok() ? Json::parse(*record_text, nullptr, /*allow_exceptions=*/false) : Json();
    const Json* entry = record.is_object() ? &record : nullptr;
    for (const char* key : {"shared_stages", stage_name.c_str(), "entry"}) {
      entry = entry != nullptr && entry->is_object() && entry->contains(key) ? &(*entry)[key] : nullptr;
    }
    if (entry != nullptr && entry->is_string() &&
        SameFile(entry->get<std::string>() + "/checkpoints/final.pt", path)) {
      return DamagedStoredStage(entry->get<std::string>(), stage_name, path, best.status());
    }
    return best;
  }
  return absl::NotFoundError(absl::StrCat(run_dir, "/spec.json has no stage \"", stage_name, "\""));
}

absl::StatusOr<RunOutcome> RunTraining(const RunSpec& spec, const StageRegistry& registry,
                                       const EngineOptions& options) {
  RunOutcome outcome;
  outcome.run_dir = options.out_dir + "/" + spec.RunName();
  const RunIdentity identity{"spec.json", spec.resolved.dump(2) + "\n"};
  ASSIGN_OR_RETURN(std::optional<Json> finished, ReadFinishedResult(outcome.run_dir, identity));
  if (finished.has_value()) {
    outcome.already_finished = true;
    outcome.result = std::move(*finished);
    if (outcome.result.value("spec_hash", "") != spec.Hash()) {
      return absl::FailedPreconditionError(absl::StrCat(outcome.run_dir, "/result.json belongs to another spec"));
    }
    return outcome;
  }

  // Everything checkable is checked before the run directory exists.
  ASSIGN_OR_RETURN(const c10::Device device, ResolveDevice(spec));
  SetTorchThreads(spec.threads);
  models::SetFastLayers(spec.fast_layers);  // before the stages build their modules
  SeedTree seeds(spec.seed);
  std::vector<std::unique_ptr<Stage>> stages;
  for (const StageSpec& s : spec.stages) {
    const StageKind* kind = registry.Find(s.kind);
    if (kind == nullptr) return absl::InvalidArgumentError(absl::StrCat("stage \"", s.name, "\": unknown kind ", s.kind));
    SeedTorch(seeds.Seed("stage/" + s.name + "/init"));
    StageContext context{&spec, &s, device, &seeds, seeds.Seed("stage/" + s.name + "/shuffle")};
    ASSIGN_OR_RETURN(std::unique_ptr<Stage> stage, kind->create(context));
    stages.push_back(std::move(stage));
  }
  for (size_t i = 0; i < spec.stages.size(); ++i) {
    const StageSpec& s = spec.stages[i];
    if (s.init_from.empty()) continue;
    size_t from = 0;
    while (spec.stages[from].name != s.init_from) ++from;
    RETURN_IF_ERROR(CheckModuleState(*stages[i]->model(), ModuleState(*stages[from]->model()),
                                     stages[i]->warm_start_prefix(spec.stages[from].kind),
                                     absl::StrCat("stage \"", s.name, "\" init_from \"", s.init_from, "\"")));
  }

  // Each stage's key: what its outputs depend on (train/stage_store.h).
  std::vector<Json> key_documents;
  std::vector<std::string> keys;
  for (size_t i = 0; i < spec.stages.size(); ++i) {
    ASSIGN_OR_RETURN(Json doc, StageKeyDocument(spec.resolved, i));
    keys.push_back(StageKey(doc));
    key_documents.push_back(std::move(doc));
  }

  ASSIGN_OR_RETURN(std::unique_ptr<RunDirectory> dir, RunDirectory::Start(outcome.run_dir, identity));
  for (const StageSpec& s : spec.stages) seeds.Seed("stage/" + s.name + "/torch");  // logged before use
  RETURN_IF_ERROR(dir->WriteRunRecord(Json{{"run", spec.RunName()},
                                           {"spec_hash", spec.Hash()},
                                           {"seed", spec.seed},
                                           {"sub_seeds", seeds.derived()},
                                           {"threads", spec.threads},
                                           {"fast_layers", spec.fast_layers},
                                           {"device", spec.device}}));

  std::map<std::string, TensorDict> finished_weights;
  std::vector<Json> rows, stage_results;
  for (size_t i = 0; i < spec.stages.size(); ++i) {
    const StageSpec& s = spec.stages[i];
    Stage& stage = *stages[i];
    const StageFiles files = RunStageFiles(spec, *dir, i, s);
    bool linked_now = false;  // from the store by this process (a link, or a copy across filesystems)
    if (FileExists(files.final)) {
      std::remove(files.last.c_str());  // a kill between final.pt and this removal
    } else {
      if (!s.init_from.empty()) {
        RETURN_IF_ERROR(LoadModuleState(*stage.model(), finished_weights.at(s.init_from),
                                        stage.warm_start_prefix(SourceKind(spec, s.init_from)),
                                        absl::StrCat("stage \"", s.name, "\" init_from \"", s.init_from, "\"")));
      }
      const uint64_t torch_seed = seeds.Seed("stage/" + s.name + "/torch");
      bool trained = true;
      if (options.stage_store.empty()) {
        StageTrainer trainer(s, files, stage, torch_seed, device, *dir, options, rows);
        RETURN_IF_ERROR(trainer.Run());
      } else {
        const StageEntry entry(options.stage_store, s.kind, keys[i]);
        ASSIGN_OR_RETURN(trained, TrainShared(entry, key_documents[i], s, stage, torch_seed, device, *dir,
                                              options, rows, files.final));
        RETURN_IF_ERROR(RecordSharedStage(*dir, s.name, entry, trained));
        linked_now = true;
      }
      if (trained) RETURN_IF_ERROR(dir->RecordPeakRss(s.name));
    }
    // Read back what was written, so resumed, reused and uninterrupted runs
    // assemble result.json from the same bytes.
    absl::StatusOr<FinishedStage> loaded = LoadFinal(files.final, {spec.Hash(), keys[i]});
    if (!loaded.ok() && loaded.status().code() == absl::StatusCode::kDataLoss && !options.stage_store.empty()) {
      // Damage in a shared stage is the store entry's: the run's file is its hard link.
      const StageEntry entry(options.stage_store, s.kind, keys[i]);
      if (linked_now || entry.IsLinkedAs(files.final)) {
        return DamagedStoredStage(entry.path(), s.name, files.final, loaded.status());
      }
    }
    if (!loaded.ok()) return loaded.status();
    FinishedStage f = *std::move(loaded);
    RETURN_IF_ERROR(LoadModuleState(*stage.model(), f.best, "", files.final));
    finished_weights[s.name] = std::move(f.best);
    rows.insert(rows.end(), f.rows.begin(), f.rows.end());
    stage_results.push_back(std::move(f.result));
  }
  RETURN_IF_ERROR(dir->WriteMetrics(rows));

  outcome.result = Json{{"run", spec.RunName()},
                        {"spec_hash", spec.Hash()},
                        {"seed", spec.seed},
                        {"status", "finished"},
                        {"stages", stage_results},
                        {"metrics", Headline(stage_results.back())}};
  if (options.fault_hook) options.fault_hook("result");
  RETURN_IF_ERROR(dir->WriteResult(outcome.result));
  return outcome;
}

}  // namespace carnet::train
