#include "train/toy_stage.h"

#include <torch/nn.h>

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/pt_file.h"
#include "core/status_macros.h"

namespace carnet::train {
namespace {

struct ToyMlpImpl : torch::nn::Module {
  ToyMlpImpl(int inputs, int hidden, int outputs)
      : l1(register_module("l1", torch::nn::Linear(inputs, hidden))),
        bn(register_module("bn", torch::nn::BatchNorm1d(hidden))),
        l2(register_module("l2", torch::nn::Linear(hidden, outputs))) {}
  at::Tensor forward(const at::Tensor& x) { return l2(torch::tanh(bn(l1(x)))); }
  torch::nn::Linear l1;
  torch::nn::BatchNorm1d bn;
  torch::nn::Linear l2;
};
TORCH_MODULE(ToyMlp);

class ToyStage : public Stage {
 public:
  ToyStage(bool classification, at::Tensor x, at::Tensor y, const Json& options, int batch_size,
           uint64_t shuffle_seed, c10::Device device)
      : classification_(classification),
        batch_size_(batch_size),
        shuffle_seed_(shuffle_seed),
        x_(x.to(device)),
        y_(y.to(device)),
        model_(static_cast<int>(x.size(1)), options.at("hidden").get<int>(),
               classification ? options.at("classes").get<int>() : 1),
        frozen_(options.at("frozen").get<std::vector<std::string>>()),
        poison_(options.at("poison").get<std::string>()),
        poison_after_(options.at("poison_after_batches").get<int64_t>()) {
    model_->to(device);
    const int64_t n = x.size(0);
    split_begin_[0] = 0;
    split_begin_[1] = n * 70 / 100;
    split_begin_[2] = n * 85 / 100;
    split_begin_[3] = n;
  }

  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  std::vector<std::string> frozen_prefixes() const override { return frozen_; }
  bool selects_by_accuracy() const override { return classification_; }
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override {
    const int s = static_cast<int>(split);
    split_ = split;
    batches_ = IndexBatches(split_begin_[s + 1] - split_begin_[s], batch_size_, split == Split::kTrain,
                            shuffle_seed_, epoch);
    next_ = 0;
    return static_cast<int64_t>(batches_.size());
  }

  absl::StatusOr<BatchOutput> NextBatch() override {
    if (next_ >= batches_.size()) return absl::OutOfRangeError("toy stage: the pass has no more batches");
    const Split split = split_;
    const std::vector<int64_t>& indices = batches_[next_++];
    std::vector<int64_t> rows(indices);
    for (int64_t& r : rows) r += split_begin_[static_cast<int>(split)];
    const at::Tensor index = torch::tensor(rows, torch::kLong).to(x_.device());
    const at::Tensor out = model_->forward(x_.index_select(0, index));
    const at::Tensor target = y_.index_select(0, index);
    BatchOutput result;
    result.count = static_cast<int64_t>(indices.size());
    if (classification_) {
      result.loss = torch::nn::functional::cross_entropy(out, target);
      result.correct = out.argmax(1).eq(target).sum().item<int64_t>();
    } else {
      result.loss = torch::mse_loss(out, target);
      result.terms["mae"] = (out - target).abs().mean().item<double>();
    }
    if (split == Split::kTrain && poison_ != "none" && ++train_batches_ > poison_after_) {
      if (poison_ == "loss") {
        result.loss = result.loss * std::numeric_limits<float>::quiet_NaN();
      } else {  // "grad": the value stays finite, d sqrt(t)/dt at t = 0 is not
        const at::Tensor zero = (model_->l2->weight - model_->l2->weight.detach()).sum();
        result.loss = result.loss + 0 * torch::sqrt(zero);
      }
    }
    return result;
  }

 private:
  bool classification_;
  int batch_size_;
  uint64_t shuffle_seed_;
  at::Tensor x_, y_;
  ToyMlp model_;
  std::vector<std::string> frozen_;
  std::string poison_;
  int64_t poison_after_;
  int64_t train_batches_ = 0;
  int64_t split_begin_[4];
  Split split_ = Split::kTrain;
  std::vector<std::vector<int64_t>> batches_;
  size_t next_ = 0;
};

// Synthetic data: x ~ N(0, I); y = sin(x.w1) + 0.5 x.w2 + noise with
// x.w ~ N(0, 1) (variance of y about 0.68), or the class argmax(x W).
void MakeSynthetic(bool classification, const Json& o, uint64_t seed, at::Tensor* x, at::Tensor* y) {
  auto gen = at::detail::createCPUGenerator(seed);
  const int64_t n = o.at("examples").get<int64_t>(), d = o.at("inputs").get<int64_t>();
  *x = at::randn({n, d}, gen);
  if (classification) {
    const at::Tensor w = at::randn({d, o.at("classes").get<int64_t>()}, gen);
    *y = x->matmul(w).argmax(1);
  } else {
    const at::Tensor w = at::randn({d, 2}, gen) / std::sqrt(static_cast<double>(d));  // x.w ~ N(0, 1)
    const at::Tensor p = x->matmul(w);
    *y = (torch::sin(p.select(1, 0)) + 0.5 * p.select(1, 1)).unsqueeze(1) +
         o.at("noise").get<double>() * at::randn({n, 1}, gen);
  }
}

absl::Status LoadToyDataset(bool classification, const std::string& path, at::Tensor* x, at::Tensor* y) {
  ASSIGN_OR_RETURN(TensorDict dict, LoadTensorDict(path));
  ASSIGN_OR_RETURN(*x, GetTensor(dict, "x", path));
  ASSIGN_OR_RETURN(*y, GetTensor(dict, "y", path));
  const bool y_ok = classification ? (y->dim() == 1 && y->scalar_type() == at::kLong)
                                   : (y->dim() == 2 && y->size(1) == 1 && y->scalar_type() == at::kFloat);
  if (x->dim() != 2 || x->scalar_type() != at::kFloat || !y_ok || y->size(0) != x->size(0) || x->size(0) < 20) {
    return absl::DataLossError(absl::StrCat(path, ": expected x (N,inputs) float and y ",
                                            classification ? "(N) int64" : "(N,1) float", " with N >= 20, got x ",
                                            c10::str(x->sizes()), " y ", c10::str(y->sizes())));
  }
  return absl::OkStatus();
}

StageKind ToyKind(bool classification) {
  StageKind kind;
  kind.name = classification ? "toy_classification" : "toy_regression";
  kind.defaults = MakeStageDefaults(
      Json{{"batch_size", 16}, {"epochs", 20}, {"patience_lr", 3}, {"patience_es", 6},
           {"optimizer", {{"lr", 1e-2}, {"weight_decay", 0.0}}}},
      Json::parse(R"({"examples": 400, "inputs": 4, "hidden": 16, "classes": 3, "noise": 0.05,
                      "frozen": {"$array_of": "string", "default": []},
                      "poison": "none", "poison_after_batches": 0})"));
  kind.create = [classification](const StageContext& ctx) -> absl::StatusOr<std::unique_ptr<Stage>> {
    const Json& o = ctx.stage->options;
    const std::string where = absl::StrCat("stage \"", ctx.stage->name, "\" options");
    const std::string poison = o.at("poison").get<std::string>();
    if (poison != "none" && poison != "loss" && poison != "grad") {
      return absl::InvalidArgumentError(absl::StrCat(where, ".poison: \"", poison, "\" is not none, loss or grad"));
    }
    if (o.at("examples").get<int64_t>() < 20 || o.at("inputs").get<int>() < 1 || o.at("hidden").get<int>() < 1 ||
        o.at("classes").get<int>() < 2) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": need examples >= 20, inputs, hidden >= 1, classes >= 2"));
    }
    at::Tensor x, y;
    const std::string dataset = ctx.run->data.at("dataset").get<std::string>();
    if (dataset.empty()) {
      MakeSynthetic(classification, o, ctx.seeds->Seed("data"), &x, &y);
    } else {
      RETURN_IF_ERROR(LoadToyDataset(classification, dataset, &x, &y));
    }
    return std::unique_ptr<Stage>(new ToyStage(classification, x, y, o, ctx.stage->batch_size, ctx.shuffle_seed,
                                                ctx.device));
  };
  return kind;
}

}  // namespace

absl::Status RegisterToyStages(StageRegistry& registry) {
  RETURN_IF_ERROR(registry.Add(ToyKind(/*classification=*/false)));
  return registry.Add(ToyKind(/*classification=*/true));
}

}  // namespace carnet::train
