#include "tools/parity.h"

#include <dirent.h>
#include <torch/nn.h>
#include <torch/utils.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/golden_tolerance.h"
#include "core/pt_file.h"
#include "core/status_macros.h"
#include "losses/ms_ssim.h"
#include "models/autoencoder.h"
#include "models/carnet.h"
#include "models/carnet_loss.h"
#include "models/controller.h"
#include "models/state_dict.h"

namespace carnet::tools {
namespace {

using carnet::TensorDict;

std::string BaseName(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Collects the checks of one file; `Compare` skips outputs the file lacks
// (fixtures may carry a subset, e.g. no `_train` outputs).
class FileChecker {
 public:
  FileChecker(std::string file, const TensorDict& dict) : file_(std::move(file)), dict_(dict) {}

  // `suffix` tells apart several checks of one output (e.g. two
  // implementations). A relative tolerance scales with the expected
  // tensor's largest magnitude (gradients).
  void Compare(const std::string& key, const at::Tensor& actual, const GoldenTolerance& tolerance,
               const std::string& suffix = "") {
    auto it = dict_.find(key);
    if (it == dict_.end()) return;
    const double bound =
        tolerance.relative ? tolerance.bound * std::max(it->second.abs().max().item<double>(), 1e-30) : tolerance.bound;
    ParityCheck c{file_, key + suffix, 0, bound, false, "", tolerance.why};
    const at::Tensor expected = it->second.detach().to(torch::kFloat64);
    if (!actual.defined() || !actual.sizes().equals(expected.sizes())) {
      c.max_abs_error = INFINITY;
      c.note = absl::StrCat("shape (", actual.defined() ? absl::StrJoin(actual.sizes(), ",") : "undefined",
                            ") vs expected (", absl::StrJoin(expected.sizes(), ","), ")");
    } else {
      c.max_abs_error = (actual.detach().to(torch::kFloat64) - expected).abs().max().item<double>();
      c.pass = std::isfinite(c.max_abs_error) && c.max_abs_error <= bound;
    }
    checks_.push_back(c);
  }

  void CompareCount(const std::string& key, int64_t actual) {
    auto it = dict_.find(key);
    if (it == dict_.end()) return;
    const int64_t expected = it->second.item<int64_t>();
    ParityCheck c{file_, key, static_cast<double>(std::llabs(actual - expected)), 0, actual == expected,
                  absl::StrCat("ours ", actual, ", reference ", expected), "a count: exact"};
    checks_.push_back(c);
  }

  void Fail(const std::string& why) { checks_.push_back({file_, "(run)", INFINITY, 0, false, why, ""}); }

  std::vector<ParityCheck> checks() && { return std::move(checks_); }

 private:
  std::string file_;
  const TensorDict& dict_;
  std::vector<ParityCheck> checks_;
};

// The built-in architecture for a state dict: `<prefix>_<H>_<L>` with H the
// input side and L the in-channels of the first decoder layer.
absl::StatusOr<models::Architecture> FindArchitecture(const TensorDict& params, const std::string& ae_prefix,
                                                      const std::string& family, const at::Tensor& input) {
  ASSIGN_OR_RETURN(at::Tensor first_decoder, GetTensor(params, ae_prefix + "decoder.0.weight", "state dict"));
  const std::string name = absl::StrCat(family, "_", input.size(-1), "_", first_decoder.size(0));
  return models::BuiltinArchitecture(name);
}

// GRU or LSTM from the gate rows of weight_ih (3 or 4 times the hidden size).
absl::StatusOr<models::RecurrentKind> FindRecurrent(const TensorDict& params, const std::string& prefix) {
  ASSIGN_OR_RETURN(at::Tensor ih, GetTensor(params, prefix + "rnn.weight_ih_l0", "state dict"));
  ASSIGN_OR_RETURN(at::Tensor hh, GetTensor(params, prefix + "rnn.weight_hh_l0", "state dict"));
  const int64_t gates = ih.size(0) / hh.size(1);
  if (gates == 3) return models::RecurrentKind::kGru;
  if (gates == 4) return models::RecurrentKind::kLstm;
  return absl::InvalidArgumentError(absl::StrCat("rnn.weight_ih_l0 has ", ih.size(0), " rows for hidden ",
                                                 hh.size(1), ": neither GRU nor LSTM"));
}

absl::Status LoadInto(torch::nn::Module& module, const TensorDict& params, const std::string& file) {
  return models::LoadStateDict(module, params, models::ReferenceNameRules(), file);
}

losses::MsSsimOptions MsSsimFor(const at::Tensor& images) {
  losses::MsSsimOptions options;
  options.levels = std::min(5, losses::MaxLevelsFor(images.size(-2), images.size(-1)));
  return options;
}

absl::Status CheckAutoencoder(FileChecker& check, const TensorDict& dict, const std::string& family,
                              const std::string& file) {
  const TensorDict params = models::SubDict(dict, "param.");
  ASSIGN_OR_RETURN(at::Tensor input, GetTensor(dict, "input", file));
  ASSIGN_OR_RETURN(models::Architecture arch, FindArchitecture(params, "", family, input));
  models::Autoencoder ae(arch);
  check.CompareCount("num_params", models::CountParameters(*ae));
  RETURN_IF_ERROR(LoadInto(*ae, params, file));
  torch::NoGradGuard no_grad;
  ae->eval();  // eval outputs first: train mode moves the running statistics
  const at::Tensor latent = ae->Encode(input);
  check.Compare("latent", latent, kEvalValue);
  check.Compare("recon", ae->Decode(latent), kEvalImage);
  ae->train();
  const at::Tensor latent_train = ae->Encode(input);
  check.Compare("latent_train", latent_train, kTrainLatent);
  check.Compare("recon_train", ae->Decode(latent_train), kTrainImage);
  return absl::OkStatus();
}

absl::Status CheckCarnet(FileChecker& check, const TensorDict& dict, const std::string& file) {
  const TensorDict params = models::SubDict(dict, "param.");
  ASSIGN_OR_RETURN(at::Tensor input, GetTensor(dict, "input", file));
  ASSIGN_OR_RETURN(models::Architecture arch, FindArchitecture(params, "autoencoder.", "ae", input));
  ASSIGN_OR_RETURN(models::RecurrentKind kind, FindRecurrent(params, ""));
  models::Carnet model(arch, models::CarnetOptions{kind});
  check.CompareCount("num_params", models::CountParameters(*model));
  RETURN_IF_ERROR(LoadInto(*model, params, file));
  torch::NoGradGuard no_grad;
  model->eval();
  const models::CarnetOutput out = model->forward(input);
  check.Compare("latents", out.latents, kEvalValue);
  check.Compare("pred_latents", out.pred_latents, kEvalValue);
  check.Compare("recon_images", out.recon_images, kEvalImage);
  check.Compare("pred_images", out.pred_images, kEvalImage);
  models::CarnetLossOptions loss_options;
  loss_options.ms_ssim = MsSsimFor(input);
  const models::CarnetLosses l = models::CarnetLoss(out, input, {}, loss_options);
  check.Compare("loss_ae", l.ae, kEvalValue);
  check.Compare("loss_pred", l.pred, kEvalValue);
  check.Compare("loss_latent", l.latent, kEvalValue);
  check.Compare("loss_total", l.total, kEvalValue);
  return absl::OkStatus();
}

absl::Status CheckController(FileChecker& check, const TensorDict& dict, const std::string& file) {
  const TensorDict params = models::SubDict(dict, "param.");
  ASSIGN_OR_RETURN(at::Tensor input, GetTensor(dict, "input", file));
  ASSIGN_OR_RETURN(models::Architecture arch, FindArchitecture(params, "backbone.autoencoder.", "ae", input));
  ASSIGN_OR_RETURN(models::RecurrentKind kind, FindRecurrent(params, "backbone."));
  ASSIGN_OR_RETURN(at::Tensor last, GetTensor(params, "imitation.fc.6.weight", file));
  models::ControllerOptions options;
  options.num_actions = static_cast<int>(last.size(0));
  models::ImitationController controller(models::Carnet(arch, models::CarnetOptions{kind}), options);
  check.CompareCount("num_params_trainable", models::CountParameters(*controller));
  RETURN_IF_ERROR(LoadInto(*controller, params, file));
  torch::NoGradGuard no_grad;
  controller->eval();
  check.Compare("logits", controller->forward(input), kEvalValue);
  return absl::OkStatus();
}

absl::Status CheckMsSsim(FileChecker& check, const TensorDict& dict, const std::string& file) {
  ASSIGN_OR_RETURN(at::Tensor a, GetTensor(dict, "a", file));
  ASSIGN_OR_RETURN(at::Tensor b, GetTensor(dict, "b", file));
  // The README's outputs against the op-for-op reference implementation,
  // then the default (fused) one that training uses, whose float32 rounding
  // differs (see losses/ms_ssim_test.cc).
  struct Variant {
    losses::MsSsimImplementation implementation;
    std::string suffix;
    GoldenTolerance gradient_tolerance;
  };
  for (const Variant& v : {Variant{losses::MsSsimImplementation::kReference, "", kGradient},
                           Variant{losses::MsSsimImplementation::kAuto, " (default impl)", kFusedGradient}}) {
    losses::MsSsimOptions options = MsSsimFor(a);
    options.implementation = v.implementation;
    {
      torch::NoGradGuard no_grad;
      check.Compare("ms_ssim", losses::MsSsim(a, b, options), kEvalValue, v.suffix);
      check.Compare("ssim", losses::Ssim(a, b, options), kEvalValue, v.suffix);
    }
    const at::Tensor b_var = b.detach().clone().set_requires_grad(true);
    losses::MsSsimLoss(a, b_var, options).backward();
    check.Compare("grad_b_of_loss", b_var.grad(), v.gradient_tolerance, v.suffix);
  }
  return absl::OkStatus();
}

}  // namespace

std::string FixtureKind(const std::string& file_name) {
  if (!absl::EndsWith(file_name, ".pt")) return "";
  for (const char* kind : {"attention_ae", "carnet_gru", "carnet_lstm", "imitation_controller", "ms_ssim", "ae"}) {
    if (absl::StartsWith(file_name, kind)) return kind;
  }
  return "";
}

std::vector<ParityCheck> CheckFixtureFile(const std::string& path) {
  const std::string file = BaseName(path);
  absl::StatusOr<TensorDict> dict = LoadTensorDict(path);
  if (!dict.ok()) return {{file, "(load)", INFINITY, 0, false, std::string(dict.status().message()), ""}};
  FileChecker check(file, *dict);
  const std::string kind = FixtureKind(file);
  absl::Status status;
  try {
    if (kind == "ae" || kind == "attention_ae") {
      status = CheckAutoencoder(check, *dict, kind, file);
    } else if (kind == "carnet_gru" || kind == "carnet_lstm") {
      status = CheckCarnet(check, *dict, file);
    } else if (kind == "imitation_controller") {
      status = CheckController(check, *dict, file);
    } else if (kind == "ms_ssim") {
      status = CheckMsSsim(check, *dict, file);
    } else {
      status = absl::InvalidArgumentError("unknown fixture kind");
    }
  } catch (const std::exception& e) {
    status = absl::InternalError(e.what());
  }
  if (!status.ok()) check.Fail(std::string(status.message()));
  return std::move(check).checks();
}

absl::StatusOr<std::vector<ParityCheck>> CheckFixtureDir(const std::string& dir) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return absl::NotFoundError(absl::StrCat(dir, ": cannot open directory"));
  std::vector<std::string> files;
  while (dirent* entry = readdir(d)) {
    const std::string name = entry->d_name;
    if (!FixtureKind(name).empty()) files.push_back(name);
  }
  closedir(d);
  if (files.empty()) return absl::NotFoundError(absl::StrCat(dir, ": no known fixture files (*.pt)"));
  std::sort(files.begin(), files.end());
  std::vector<ParityCheck> all;
  for (const std::string& name : files) {
    std::vector<ParityCheck> checks = CheckFixtureFile(dir + "/" + name);
    all.insert(all.end(), checks.begin(), checks.end());
  }
  return all;
}

std::string FormatCheck(const ParityCheck& c) {
  std::string line = absl::StrFormat("%s %s: max_abs_err %.3g (tol %.3g%s) %s", c.file, c.output, c.max_abs_error,
                                     c.tolerance, c.why.empty() ? "" : absl::StrCat(": ", c.why),
                                     c.pass ? "PASS" : "FAIL");
  if (!c.note.empty()) absl::StrAppend(&line, " [", c.note, "]");
  return line;
}

}  // namespace carnet::tools
