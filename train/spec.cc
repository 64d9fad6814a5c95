#include "train/spec.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "xxhash.h"

namespace carnet::train {
namespace {

std::string Path(const std::string& where, const std::string& key) {
  return where.back() == ':' ? absl::StrCat(where, " ", key) : absl::StrCat(where, ".", key);
}

std::string Shown(const Json& value) {
  std::string s = value.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return absl::StrCat(value.type_name(), " ", s);
}

bool IsInteger(const Json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

// Checks a scalar against the type its default has.
absl::Status CheckScalar(const Json& value, const Json& default_value, const std::string& where) {
  bool ok = false;
  const char* expected = "";
  if (default_value.is_boolean()) {
    ok = value.is_boolean(), expected = "a boolean";
  } else if (IsInteger(default_value)) {
    ok = IsInteger(value), expected = "an integer";
  } else if (default_value.is_number()) {
    ok = value.is_number(), expected = "a number";
  } else if (default_value.is_string()) {
    ok = value.is_string(), expected = "a string";
  } else {
    return absl::InternalError(absl::StrCat(where, ": the defaults hold an unsupported ", default_value.type_name()));
  }
  if (!ok) return absl::InvalidArgumentError(absl::StrCat(where, ": expected ", expected, ", got ", Shown(value)));
  return absl::OkStatus();
}

bool IsTypedList(const Json& d) { return d.is_object() && d.contains("$array_of"); }

absl::StatusOr<Json> ResolveTypedList(const Json* value, const Json& d, const std::string& where) {
  if (value == nullptr) return d.at("default");
  if (!value->is_array()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": expected a list, got ", Shown(*value)));
  }
  const std::string type = d.at("$array_of").get<std::string>();
  const Json example = type == "string" ? Json("") : type == "integer" ? Json(0) : Json(0.0);
  for (size_t i = 0; i < value->size(); ++i) {
    RETURN_IF_ERROR(CheckScalar((*value)[i], example, absl::StrCat(where, "[", i, "]")));
  }
  return *value;
}

std::string KnownKeys(const Json& defaults) {
  std::vector<std::string> keys;
  for (const auto& item : defaults.items()) keys.push_back(item.key());
  return absl::StrJoin(keys, ", ");
}

uint64_t AsUint(const Json& v) { return v.is_number_unsigned() ? v.get<uint64_t>() : static_cast<uint64_t>(v.get<int64_t>()); }

absl::Status Require(bool ok, const std::string& where, const std::string& what) {
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", what));
}

absl::StatusOr<StageSpec> ParseStage(const Json& document, size_t index, const StageDefaultsLookup& stage_defaults,
                                     const std::string& origin, Json* resolved_out) {
  const std::string where = absl::StrCat(origin, ": stages[", index, "]");
  RETURN_IF_ERROR(Require(document.is_object(), where, absl::StrCat("expected an object, got ", Shown(document))));
  RETURN_IF_ERROR(Require(document.contains("kind"), where, "missing key \"kind\""));
  RETURN_IF_ERROR(Require(document.at("kind").is_string(), where + ".kind",
                          absl::StrCat("expected a string, got ", Shown(document.at("kind")))));
  const std::string kind = document.at("kind").get<std::string>();
  const Json* defaults = stage_defaults(kind);
  RETURN_IF_ERROR(Require(defaults != nullptr, where + ".kind", absl::StrCat("unknown stage kind \"", kind, "\"")));
  Json with_name = document;
  if (!with_name.contains("name")) with_name["name"] = kind;
  ASSIGN_OR_RETURN(Json r, ResolveAgainst(with_name, *defaults, where));
  StageSpec s;
  s.name = r.at("name").get<std::string>();
  s.kind = kind;
  s.batch_size = r.at("batch_size").get<int>();
  s.epochs = r.at("epochs").get<int>();
  s.patience_lr = r.at("patience_lr").get<int>();
  s.patience_es = r.at("patience_es").get<int>();
  s.min_improvement = r.at("min_improvement").get<double>();
  const Json& o = r.at("optimizer");
  s.optimizer.lr = o.at("lr").get<double>();
  s.optimizer.weight_decay = o.at("weight_decay").get<double>();
  s.optimizer.lr_factor = o.at("lr_factor").get<double>();
  s.optimizer.recreate_on_plateau = o.at("recreate_on_plateau").get<bool>();
  s.init_from = r.at("init_from").get<std::string>();
  s.max_train_batches = r.at("max_train_batches").get<int64_t>();
  s.max_eval_batches = r.at("max_eval_batches").get<int64_t>();
  s.options = r.at("options");
  RETURN_IF_ERROR(Require(!s.name.empty(), where + ".name", "must not be empty"));
  RETURN_IF_ERROR(Require(s.batch_size >= 1, where + ".batch_size", absl::StrCat("must be >= 1, got ", s.batch_size)));
  RETURN_IF_ERROR(Require(s.epochs >= 1, where + ".epochs", absl::StrCat("must be >= 1, got ", s.epochs)));
  RETURN_IF_ERROR(Require(s.patience_lr >= 1, where + ".patience_lr", absl::StrCat("must be >= 1, got ", s.patience_lr)));
  RETURN_IF_ERROR(Require(s.patience_es >= 1, where + ".patience_es", absl::StrCat("must be >= 1, got ", s.patience_es)));
  RETURN_IF_ERROR(Require(s.min_improvement >= 0 && s.min_improvement < 1, where + ".min_improvement",
                          absl::StrCat("must be in [0, 1), got ", s.min_improvement)));
  RETURN_IF_ERROR(Require(s.optimizer.lr > 0, where + ".optimizer.lr", absl::StrCat("must be > 0, got ", s.optimizer.lr)));
  RETURN_IF_ERROR(Require(s.optimizer.weight_decay >= 0, where + ".optimizer.weight_decay", "must be >= 0"));
  RETURN_IF_ERROR(Require(s.optimizer.lr_factor > 0 && s.optimizer.lr_factor <= 1, where + ".optimizer.lr_factor",
                          absl::StrCat("must be in (0, 1], got ", s.optimizer.lr_factor)));
  RETURN_IF_ERROR(Require(s.max_train_batches >= 0, where + ".max_train_batches", "must be >= 0"));
  RETURN_IF_ERROR(Require(s.max_eval_batches >= 0, where + ".max_eval_batches", "must be >= 0"));
  *resolved_out = std::move(r);
  return s;
}

}  // namespace

const Json& RunDefaults() {
  static const Json* defaults = new Json(Json::parse(R"({
    "name": "run",
    "seed": 0,
    "threads": 1,
    "fast_layers": true,
    "device": "cpu",
    "model": {
      "architecture": "ae_256_128",
      "rnn": "gru",
      "sensors": false,
      "actions": false,
      "loss_form": "code",
      "image_loss": "ms_ssim",
      "ms_ssim_levels": 5,
      "class_weights": {"$array_of": "number", "default": []},
      "wm_rnn_hidden": 256,
      "wm_gaussians": 5,
      "wm_reconstruction": "sse",
      "wm_kl_tolerance": 0.5,
      "wm_kl_weight": 1.0
    },
    "data": {
      "dataset": "",
      "cameras": {"$array_of": "string", "default": ["front"]},
      "window": 5,
      "delta": 4,
      "coasting_quirk": false,
      "max_examples": 0,
      "verify": false,
      "split_seed": 0
    }
  })"));
  return *defaults;
}

const Json& CommonStageDefaults() {
  // The values are StageSpec's own (spec.h), written there only.
  static const Json* defaults = [] {
    const StageSpec d;
    return new Json{{"name", d.name},
                    {"kind", d.kind},
                    {"batch_size", d.batch_size},
                    {"epochs", d.epochs},
                    {"patience_lr", d.patience_lr},
                    {"patience_es", d.patience_es},
                    {"min_improvement", d.min_improvement},
                    {"optimizer",
                     {{"lr", d.optimizer.lr},
                      {"weight_decay", d.optimizer.weight_decay},
                      {"lr_factor", d.optimizer.lr_factor},
                      {"recreate_on_plateau", d.optimizer.recreate_on_plateau}}},
                    {"init_from", d.init_from},
                    {"max_train_batches", d.max_train_batches},
                    {"max_eval_batches", d.max_eval_batches},
                    {"options", Json::object()}};
  }();
  return *defaults;
}

Json MakeStageDefaults(const Json& overrides, const Json& options) {
  Json d = CommonStageDefaults();
  d.merge_patch(overrides);
  d["options"] = options;
  return d;
}

absl::StatusOr<Json> ResolveAgainst(const Json& document, const Json& defaults, const std::string& where) {
  if (!document.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": expected an object, got ", Shown(document)));
  }
  for (const auto& item : document.items()) {
    if (!defaults.contains(item.key())) {
      return absl::InvalidArgumentError(absl::StrCat(Path(where, item.key()), ": unknown key (known: ",
                                                     KnownKeys(defaults), ")"));
    }
  }
  Json out = Json::object();
  for (const auto& item : defaults.items()) {
    const std::string key_where = Path(where, item.key());
    const Json* value = document.contains(item.key()) ? &document.at(item.key()) : nullptr;
    const Json& d = item.value();
    if (IsTypedList(d)) {
      ASSIGN_OR_RETURN(out[item.key()], ResolveTypedList(value, d, key_where));
    } else if (d.is_object()) {
      ASSIGN_OR_RETURN(out[item.key()], ResolveAgainst(value ? *value : Json::object(), d, key_where));
    } else if (value == nullptr) {
      out[item.key()] = d;
    } else {
      RETURN_IF_ERROR(CheckScalar(*value, d, key_where));
      out[item.key()] = *value;
    }
  }
  return out;
}

std::string RunSpec::Hash() const {
  const std::string canonical = resolved.dump();
  return absl::StrCat(absl::Hex(XXH64(canonical.data(), canonical.size(), 0), absl::kZeroPad16));
}

std::string RunSpec::RunName() const { return absl::StrCat(name, "-", Hash()); }

absl::StatusOr<RunSpec> ParseRunSpec(const Json& document, const StageDefaultsLookup& stage_defaults,
                                     const std::string& origin) {
  const std::string where = origin + ":";
  if (!document.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(where, " expected a JSON object, got ", Shown(document)));
  }
  if (!document.contains("stages")) return absl::InvalidArgumentError(absl::StrCat(where, " missing key \"stages\""));
  const Json& stages = document.at("stages");
  if (!stages.is_array() || stages.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(where, " stages: expected a non-empty list, got ", Shown(stages)));
  }
  Json rest = document;
  rest.erase("stages");
  ASSIGN_OR_RETURN(Json resolved, ResolveAgainst(rest, RunDefaults(), where));
  RunSpec spec;
  spec.name = resolved.at("name").get<std::string>();
  RETURN_IF_ERROR(Require(IsInteger(resolved.at("seed")) && (resolved.at("seed").is_number_unsigned() ||
                                                             resolved.at("seed").get<int64_t>() >= 0),
                          where + " seed", "must be a non-negative integer"));
  spec.seed = AsUint(resolved.at("seed"));
  spec.threads = resolved.at("threads").get<int>();
  spec.fast_layers = resolved.at("fast_layers").get<bool>();
  spec.device = resolved.at("device").get<std::string>();
  spec.model = resolved.at("model");
  spec.data = resolved.at("data");
  RETURN_IF_ERROR(Require(!spec.name.empty() && spec.name.find('/') == std::string::npos, where + " name",
                          absl::StrCat("must be non-empty and hold no '/', got \"", spec.name, "\"")));
  RETURN_IF_ERROR(Require(spec.threads >= 1, where + " threads", absl::StrCat("must be >= 1, got ", spec.threads)));
  RETURN_IF_ERROR(Require(spec.device == "cpu" || spec.device == "cuda", where + " device",
                          absl::StrCat("must be \"cpu\" or \"cuda\", got \"", spec.device, "\"")));
  Json resolved_stages = Json::array();
  std::set<std::string> names;
  for (size_t i = 0; i < stages.size(); ++i) {
    Json r;
    ASSIGN_OR_RETURN(StageSpec s, ParseStage(stages[i], i, stage_defaults, origin, &r));
    const std::string stage_where = absl::StrCat(origin, ": stages[", i, "]");
    RETURN_IF_ERROR(Require(names.insert(s.name).second, stage_where + ".name",
                            absl::StrCat("duplicate stage name \"", s.name, "\"")));
    RETURN_IF_ERROR(Require(s.init_from.empty() || (names.count(s.init_from) && s.init_from != s.name),
                            stage_where + ".init_from",
                            absl::StrCat("\"", s.init_from, "\" is not an earlier stage of this run")));
    spec.stages.push_back(std::move(s));
    resolved_stages.push_back(std::move(r));
  }
  resolved["stages"] = std::move(resolved_stages);
  spec.resolved = std::move(resolved);
  return spec;
}

absl::StatusOr<RunSpec> ParseRunSpecText(const std::string& text, const StageDefaultsLookup& stage_defaults,
                                         const std::string& origin) {
  Json document;
  try {
    document = Json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for 1e309
    return absl::InvalidArgumentError(absl::StrCat(origin, ": not valid JSON: ", e.what()));
  }
  return ParseRunSpec(document, stage_defaults, origin);
}

absl::StatusOr<RunSpec> LoadRunSpec(const std::string& path, const StageDefaultsLookup& stage_defaults) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseRunSpecText(text, stage_defaults, path);
}

}  // namespace carnet::train
