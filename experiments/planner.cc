#include "experiments/planner.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "reports/json_fields.h"
#include "reports/run_dir.h"
#include "xxhash.h"

namespace carnet::experiments {
namespace {

using reports::JsonFields;

const std::set<std::string> kTools = {"simulator", "synthetic"};

// Replaces every string "$<name>" by the dataset's directory.
absl::Status SubstituteDatasets(Json& j, const std::map<std::string, std::string>& dirs, const std::string& where) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (!s.empty() && s[0] == '$') {
      auto it = dirs.find(s.substr(1));
      if (it == dirs.end()) return absl::InvalidArgumentError(absl::StrCat(where, ": unknown dataset '", s, "'"));
      j = it->second;
    }
  } else if (j.is_object() || j.is_array()) {
    for (auto& item : j) RETURN_IF_ERROR(SubstituteDatasets(item, dirs, where));
  }
  return absl::OkStatus();
}

absl::Status CheckObject(const Json& j, const std::string& where) {
  if (!j.is_object()) return absl::InvalidArgumentError(absl::StrCat(where, ": expected an object, got ", j.dump()));
  return absl::OkStatus();
}

}  // namespace

std::string JsonHash(const Json& j) {
  const std::string canonical = j.dump();  // nlohmann objects keep keys sorted
  return absl::StrCat(absl::Hex(XXH64(canonical.data(), canonical.size(), 0), absl::kZeroPad16));
}

uint64_t RepeatSeed(uint64_t experiment_seed, int repeat) {
  return DeriveSeed(experiment_seed, absl::StrCat("repeat", repeat));
}

Json Plan::RecordJson() const { return reports::ExperimentRecordJson(record, tables, figures); }

absl::StatusOr<Plan> MakePlan(const Json& spec, const std::string& origin, const PlanOptions& options) {
  JsonFields f(spec, origin);
  RETURN_IF_ERROR(f.Check({"experiment", "title", "description", "seed", "seeds", "datasets", "external_dataset",
                           "base", "pipelines", "variants", "profiles", "tables", "figures", "dqn"}));
  Plan plan;
  plan.profile = options.profile;
  ASSIGN_OR_RETURN(plan.experiment, f.String("experiment"));
  ASSIGN_OR_RETURN(std::string title, f.String("title"));
  ASSIGN_OR_RETURN(uint64_t experiment_seed, f.Uint("seed"));
  ASSIGN_OR_RETURN(int64_t spec_seeds, f.Int("seeds", kDefaultSeeds));
  ASSIGN_OR_RETURN(std::string external, f.String("external_dataset", ""));
  ASSIGN_OR_RETURN(Json base, f.Object("base"));
  ASSIGN_OR_RETURN(Json pipelines, f.Object("pipelines"));
  ASSIGN_OR_RETURN(Json profiles, f.Object("profiles"));
  ASSIGN_OR_RETURN(Json datasets, f.Object("datasets"));
  ASSIGN_OR_RETURN(Json dqn_base, f.Object("dqn"));
  if (base.contains("stages") || base.contains("seed")) {
    return absl::InvalidArgumentError(
        absl::StrCat(f.Path("base"), ": must not set \"stages\" or \"seed\" (pipelines and repeats do)"));
  }

  // The profile.
  if (!profiles.contains(options.profile)) {
    std::vector<std::string> names;
    for (const auto& p : profiles.items()) names.push_back(p.key());
    return absl::InvalidArgumentError(absl::StrCat(origin, ": no profile '", options.profile,
                                                   "' (profiles: ", absl::StrJoin(names, ", "), ")"));
  }
  const std::string ppath = f.Path("profiles." + options.profile);
  const Json& profile = profiles[options.profile];
  JsonFields pf(profile, ppath);
  RETURN_IF_ERROR(pf.Check({"description", "seeds", "datasets", "run", "stages", "variants", "dqn"}));
  ASSIGN_OR_RETURN(std::string profile_description, pf.String("description"));
  ASSIGN_OR_RETURN(int64_t profile_seeds, pf.Int("seeds", spec_seeds));
  ASSIGN_OR_RETURN(Json profile_datasets, pf.Object("datasets"));
  ASSIGN_OR_RETURN(Json profile_run, pf.Object("run"));
  ASSIGN_OR_RETURN(Json profile_stages, pf.Object("stages"));
  ASSIGN_OR_RETURN(Json profile_variants, pf.Object("variants"));
  ASSIGN_OR_RETURN(Json profile_dqn, pf.Object("dqn"));
  if (dqn_base.empty() && !profile_dqn.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(ppath, ".dqn: the spec has no \"dqn\" step to patch"));
  }
  const int seeds = options.seeds > 0 ? options.seeds : static_cast<int>(profile_seeds);
  if (seeds < 1) return absl::InvalidArgumentError(absl::StrCat(ppath, ".seeds: must be >= 1, got ", seeds));

  // Datasets: recipe (+ profile patch) -> hash -> directory.
  std::map<std::string, std::string> dataset_dirs;
  std::vector<std::string> data_lines;
  for (const auto& item : profile_datasets.items()) {
    if (!datasets.contains(item.key())) {
      return absl::InvalidArgumentError(absl::StrCat(ppath, ".datasets.", item.key(), ": not a dataset of the spec"));
    }
  }
  if (!external.empty() && !datasets.contains(external)) {
    return absl::InvalidArgumentError(absl::StrCat(f.Path("external_dataset"), ": no dataset '", external, "'"));
  }
  if (!options.external_dataset.empty() && external.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(origin, ": this experiment takes no --dataset (it has no \"external_dataset\")"));
  }
  for (const auto& item : datasets.items()) {
    const std::string dpath = f.Path("datasets." + item.key());
    JsonFields df(item.value(), dpath);
    RETURN_IF_ERROR(df.Check({"tool", "description", "args"}));
    DatasetPlan d;
    d.name = item.key();
    ASSIGN_OR_RETURN(d.tool, df.String("tool"));
    if (kTools.count(d.tool) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(dpath, ".tool: '", d.tool, "' is not one of: simulator, synthetic"));
    }
    ASSIGN_OR_RETURN(d.description, df.String("description", d.tool));
    ASSIGN_OR_RETURN(d.args, df.Object("args"));
    if (profile_datasets.contains(d.name)) {
      JsonFields patch(profile_datasets[d.name], ppath + ".datasets." + d.name);
      RETURN_IF_ERROR(patch.Check({"args"}));
      ASSIGN_OR_RETURN(Json args_patch, patch.Object("args"));
      d.args.merge_patch(args_patch);
    }
    d.hash = JsonHash({{"tool", d.tool}, {"args", d.args}});
    if (d.name == external && !options.external_dataset.empty()) {
      d.external = true;
      d.dir = options.external_dataset;
      d.description = absl::StrCat("the dataset given by --dataset (", options.external_dataset, ")");
      d.hash.clear();
    } else {
      d.dir = absl::StrCat(options.data_root, "/", d.tool, "-", d.hash);
    }
    dataset_dirs[d.name] = d.dir;
    data_lines.push_back(absl::StrCat(d.name, " = ", d.description, d.external ? "" : absl::StrCat(" (recipe ", d.hash, ")")));
    plan.datasets.push_back(std::move(d));
  }

  // Variants.
  std::set<std::string> known_kinds;
  for (const auto& p : pipelines.items()) {
    if (!p.value().is_array() || p.value().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(f.Path("pipelines." + p.key()), ": expected a list of stages"));
    }
    for (const Json& stage : p.value()) {
      RETURN_IF_ERROR(CheckObject(stage, f.Path("pipelines." + p.key())));
      if (!stage.contains("kind") || !stage["kind"].is_string()) {
        return absl::InvalidArgumentError(absl::StrCat(f.Path("pipelines." + p.key()), ": a stage has no \"kind\""));
      }
      known_kinds.insert(stage["kind"].get<std::string>());
    }
  }
  for (const auto& item : profile_stages.items()) {
    if (item.key() != "*" && known_kinds.count(item.key()) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(ppath, ".stages.", item.key(), ": no pipeline has this stage kind"));
    }
    RETURN_IF_ERROR(CheckObject(item.value(), absl::StrCat(ppath, ".stages.", item.key())));
  }
  ASSIGN_OR_RETURN(auto variants, f.Array("variants"));
  std::set<std::string> variant_ids;
  for (const auto& [v, vpath] : variants) {
    JsonFields vf(*v, vpath);
    RETURN_IF_ERROR(vf.Check({"id", "model", "paper_model", "pipeline", "run", "stages", "dqn"}));
    reports::VariantInfo info;
    ASSIGN_OR_RETURN(info.id, vf.String("id"));
    ASSIGN_OR_RETURN(info.model, vf.String("model"));
    ASSIGN_OR_RETURN(info.paper_model, vf.String("paper_model", ""));
    ASSIGN_OR_RETURN(std::string pipeline, vf.String("pipeline"));
    ASSIGN_OR_RETURN(Json variant_run, vf.Object("run"));
    ASSIGN_OR_RETURN(Json variant_stages, vf.Object("stages"));
    ASSIGN_OR_RETURN(Json variant_dqn, vf.Object("dqn"));
    if (!pipelines.contains(pipeline)) {
      return absl::InvalidArgumentError(absl::StrCat(vpath, ".pipeline: no pipeline '", pipeline, "'"));
    }
    Json dqn = Json();  // null: no DQN step
    if (!dqn_base.empty()) {
      dqn = dqn_base;
      dqn.merge_patch(profile_dqn);
      dqn.merge_patch(variant_dqn);
      JsonFields df(dqn, vpath + ".dqn");
      RETURN_IF_ERROR(df.Check({"stage", "config"}));
      ASSIGN_OR_RETURN(std::string dqn_stage, df.String("stage"));
      ASSIGN_OR_RETURN(Json dqn_config, df.Object("config"));
      bool found = false;
      for (const Json& stage : pipelines[pipeline]) {
        found = found || (stage.contains("name") && stage["name"].is_string() && stage["name"] == dqn_stage);
      }
      if (!found) {
        return absl::InvalidArgumentError(
            absl::StrCat(vpath, ".dqn.stage: pipeline '", pipeline, "' has no stage named '", dqn_stage, "'"));
      }
    } else if (!variant_dqn.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(vpath, ".dqn: the spec has no \"dqn\" step to patch"));
    }
    if (!variant_ids.insert(info.id).second) {
      return absl::InvalidArgumentError(absl::StrCat(vpath, ".id: duplicate variant '", info.id, "'"));
    }
    Json profile_variant_run = Json::object();
    if (profile_variants.contains(info.id)) {
      JsonFields pv(profile_variants[info.id], ppath + ".variants." + info.id);
      RETURN_IF_ERROR(pv.Check({"run"}));
      ASSIGN_OR_RETURN(profile_variant_run, pv.Object("run"));
    }
    Json stages = Json::array();
    for (const auto& item : variant_stages.items()) {
      bool used = false;
      for (const Json& stage : pipelines[pipeline]) used = used || stage["kind"] == item.key();
      if (!used) {
        return absl::InvalidArgumentError(
            absl::StrCat(vpath, ".stages.", item.key(), ": pipeline '", pipeline, "' has no stage of this kind"));
      }
    }
    for (Json stage : pipelines[pipeline]) {
      const std::string kind = stage["kind"].get<std::string>();
      if (variant_stages.contains(kind)) stage.merge_patch(variant_stages[kind]);
      if (profile_stages.contains("*")) stage.merge_patch(profile_stages["*"]);
      if (profile_stages.contains(kind)) stage.merge_patch(profile_stages[kind]);
      stages.push_back(stage);
    }
    for (int repeat = 0; repeat < seeds; ++repeat) {
      PlannedRun run;
      run.variant = info.id;
      run.repeat = repeat;
      run.seed = RepeatSeed(experiment_seed, repeat);
      Json doc = base;
      doc.merge_patch(profile_run);
      doc.merge_patch(variant_run);
      doc.merge_patch(profile_variant_run);
      doc["name"] = absl::StrCat(plan.experiment, "-", info.id, "-s", repeat);
      doc["seed"] = run.seed;
      doc["stages"] = stages;
      RETURN_IF_ERROR(SubstituteDatasets(doc, dataset_dirs, vpath));
      run.document = std::move(doc);
      if (!dqn.is_null()) {
        run.dqn = dqn;
        run.dqn["config"]["seed"] = run.seed;
      }
      run.hash = run.dqn.is_null() ? JsonHash(run.document) : JsonHash({{"run", run.document}, {"dqn", run.dqn}});
      run.dir = absl::StrCat("runs/", info.id, "/s", repeat, "-", run.hash.substr(0, 8));
      plan.record.runs.push_back({run.variant, run.seed, run.dir});
      plan.runs.push_back(std::move(run));
    }
    plan.record.variants.push_back(info);
  }
  for (const auto& item : profile_variants.items()) {
    if (variant_ids.count(item.key()) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(ppath, ".variants.", item.key(), ": not a variant of the spec"));
    }
  }

  // The record render reads; parsing it checks tables and figures.
  plan.tables = spec.value("tables", Json::array());
  plan.figures = spec.value("figures", Json::array());
  plan.record.experiment = plan.experiment;
  plan.record.title = title;
  plan.record.profile = options.profile;
  plan.record.context = absl::StrCat(profile_description, " Data: ", absl::StrJoin(data_lines, "; "), ". ", seeds,
                                     " seeds derived from experiment seed ", experiment_seed, ".");
  ASSIGN_OR_RETURN(plan.record, reports::ParseExperimentRecord(plan.RecordJson(), origin));
  return plan;
}

absl::StatusOr<Json> LoadSpec(const std::string& path) {
  ASSIGN_OR_RETURN(Json spec, reports::ReadJsonFile(path));
  if (!spec.is_object() || !spec.contains("include")) return spec;
  JsonFields f(spec, path);
  ASSIGN_OR_RETURN(std::vector<std::string> includes, f.Strings("include"));
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  Json merged = Json::object();
  for (const std::string& name : includes) {
    ASSIGN_OR_RETURN(Json part, reports::ReadJsonFile(absl::StrCat(dir, "/", name)));
    if (part.contains("include")) {
      return absl::InvalidArgumentError(absl::StrCat(dir, "/", name, ": included files cannot include others"));
    }
    merged.merge_patch(part);
  }
  spec.erase("include");
  merged.merge_patch(spec);
  return merged;
}

absl::StatusOr<Plan> MakePlanFromFile(const std::string& path, const PlanOptions& options) {
  ASSIGN_OR_RETURN(Json spec, LoadSpec(path));
  return MakePlan(spec, path, options);
}

}  // namespace carnet::experiments
