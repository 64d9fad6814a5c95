#include "rl/run_backbone.h"

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "train/engine.h"
#include "train/model_spec.h"
#include "train/spec.h"

namespace carnet::rl {

absl::StatusOr<RunBackbone> LoadRunBackbone(const std::string& run_dir, const std::string& stage) {
  const std::string spec_path = run_dir + "/spec.json";
  ASSIGN_OR_RETURN(const std::string text, ReadFile(spec_path));
  const train::Json spec = train::Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!spec.is_object() || !spec.contains("stages") || !spec.contains("model")) {
    return absl::DataLossError(absl::StrCat(spec_path, ": not a resolved run spec"));
  }
  const train::Json* stage_spec = nullptr;
  for (const train::Json& s : spec.at("stages")) {
    if (s.is_object() && s.value("name", "") == stage) stage_spec = &s;
  }
  if (stage_spec == nullptr) return absl::NotFoundError(absl::StrCat(spec_path, ": no stage named \"", stage, "\""));
  RunBackbone out;
  const std::string kind = stage_spec->value("kind", "");
  if (kind.rfind("wm_", 0) == 0) {
    out.kind = BackboneKind::kWorldModels;
  } else if (kind == "carnet_joint" || kind == "imitation") {
    out.kind = BackboneKind::kCarnet;
  } else {
    return absl::InvalidArgumentError(absl::StrCat(spec_path, ": stage \"", stage, "\" has kind \"", kind,
                                                   "\", which holds no driving backbone"));
  }
  // The model section as the engine read it (its defaults filled in, so a
  // run written before a key existed still reads).
  ASSIGN_OR_RETURN(const train::Json model,
                   train::ResolveAgainst(spec.at("model"), train::RunDefaults().at("model"), spec_path + ": model"));
  auto parsed = train::ParseModelSpec(model);
  if (!parsed.ok()) return absl::InvalidArgumentError(absl::StrCat(spec_path, ": ", parsed.status().message()));
  // The backbone must have been trained with the conditioning DQN feeds it.
  const char* needs = out.kind == BackboneKind::kCarnet ? "sensors" : "actions";
  if (!model.at(needs).get<bool>()) {
    return absl::FailedPreconditionError(absl::StrCat(spec_path, ": model.", needs, " is false, but DQN conditions ",
                                                      BackboneKindName(out.kind), " on ", needs, " (SPEC 4)"));
  }
  out.architecture = model.at("architecture").get<std::string>();
  out.options.recurrent = parsed->carnet.recurrent;
  out.options.wm_rnn_hidden = parsed->world_model.rnn_hidden;
  out.options.wm_gaussians = parsed->world_model.gaussians;
  ASSIGN_OR_RETURN(out.weights, train::LoadFinishedStageWeights(run_dir, stage));
  return out;
}

}  // namespace carnet::rl
