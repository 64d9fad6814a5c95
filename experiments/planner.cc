#include "experiments/planner.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "reports/run_dir.h"
#include "train/spec.h"
#include "train/stage_store.h"
#include "xxhash.h"

namespace carnet::experiments {
namespace {


// The data tools and the version of what each writes for given args: bump a
// tool's version when the same args would produce different data, so that a
// recipe's directory (named by its hash) never holds stale data.
// simulator 2: the town's decoration is seeded from the seed tree.
// simulator 3: boxes are drawn as one quad per face (envs/world.cc).
const std::map<std::string, int> kToolVersions = {{"simulator", 3}, {"synthetic", 1}};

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

uint64_t RepeatSeed(uint64_t seed, int repeat) {
  return DeriveSeed(seed, absl::StrCat("repeat", repeat));
}

Json Plan::RecordJson() const { return reports::ExperimentRecordJson(record, tables, figures); }

namespace {

// The spec's profile `name`, its keys checked.
struct Profile {
  std::string path;  // for errors, "<origin>.profiles.<name>"
  std::string description;
  int seeds = 0;
  Json datasets, run, stages, variants, dqn;
};

absl::StatusOr<Profile> ParseProfile(const JsonFields& f, const Json& profiles, const std::string& name,
                                     int64_t spec_seeds, int seeds_flag) {
  if (!profiles.contains(name)) {
    std::vector<std::string> names;
    for (const auto& p : profiles.items()) names.push_back(p.key());
    return absl::InvalidArgumentError(absl::StrCat(f.where(), ": no profile '", name, "' (profiles: ",
                                                   absl::StrJoin(names, ", "), ")"));
  }
  Profile p;
  p.path = f.Path("profiles." + name);
  JsonFields pf(profiles[name], p.path);
  RETURN_IF_ERROR(pf.Check({"description", "seeds", "datasets", "run", "stages", "variants", "dqn"}));
  ASSIGN_OR_RETURN(p.description, pf.String("description"));
  ASSIGN_OR_RETURN(int64_t profile_seeds, pf.Int("seeds", spec_seeds));
  ASSIGN_OR_RETURN(p.datasets, pf.Object("datasets"));
  ASSIGN_OR_RETURN(p.run, pf.Object("run"));
  ASSIGN_OR_RETURN(p.stages, pf.Object("stages"));
  ASSIGN_OR_RETURN(p.variants, pf.Object("variants"));
  ASSIGN_OR_RETURN(p.dqn, pf.Object("dqn"));
  p.seeds = seeds_flag > 0 ? seeds_flag : static_cast<int>(profile_seeds);
  if (p.seeds < 1) return absl::InvalidArgumentError(absl::StrCat(p.path, ".seeds: must be >= 1, got ", p.seeds));
  return p;
}

// Each dataset recipe (with the profile's patch) -> its hash -> its directory;
// `lines` describes them for the record's context.
absl::StatusOr<std::vector<DatasetPlan>> PlanDatasets(const JsonFields& f, const Json& datasets,
                                                      const std::string& external, const Profile& profile,
                                                      const PlanOptions& options, std::vector<std::string>* lines) {
  for (const auto& item : profile.datasets.items()) {
    if (!datasets.contains(item.key())) {
      return absl::InvalidArgumentError(absl::StrCat(profile.path, ".datasets.", item.key(), ": not a dataset of the spec"));
    }
  }
  if (!external.empty() && !datasets.contains(external)) {
    return absl::InvalidArgumentError(absl::StrCat(f.Path("external_dataset"), ": no dataset '", external, "'"));
  }
  if (!options.external_dataset.empty() && external.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(f.where(), ": this experiment takes no --dataset (it has no \"external_dataset\")"));
  }
  std::vector<DatasetPlan> plans;
  for (const auto& item : datasets.items()) {
    const std::string dpath = f.Path("datasets." + item.key());
    JsonFields df(item.value(), dpath);
    RETURN_IF_ERROR(df.Check({"tool", "description", "args"}));
    DatasetPlan d;
    d.name = item.key();
    ASSIGN_OR_RETURN(d.tool, df.String("tool"));
    if (kToolVersions.count(d.tool) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(dpath, ".tool: '", d.tool, "' is not one of: simulator, synthetic"));
    }
    ASSIGN_OR_RETURN(d.description, df.String("description", d.tool));
    ASSIGN_OR_RETURN(d.args, df.Object("args"));
    if (profile.datasets.contains(d.name)) {
      JsonFields patch(profile.datasets[d.name], profile.path + ".datasets." + d.name);
      RETURN_IF_ERROR(patch.Check({"args"}));
      ASSIGN_OR_RETURN(Json args_patch, patch.Object("args"));
      d.args.merge_patch(args_patch);
    }
    const int version = kToolVersions.at(d.tool);
    // Version 1 recipes hash as before the versions existed.
    d.hash = version == 1 ? JsonHash({{"tool", d.tool}, {"args", d.args}})
                          : JsonHash({{"tool", d.tool}, {"args", d.args}, {"tool_version", version}});
    if (d.name == external && !options.external_dataset.empty()) {
      d.external = true;
      d.dir = options.external_dataset;
      d.description = absl::StrCat("the dataset given by --dataset (", options.external_dataset, ")");
      d.hash.clear();
    } else {
      d.dir = absl::StrCat(options.data_root, "/", d.tool, "-", d.hash);
    }
    lines->push_back(absl::StrCat(d.name, " = ", d.description, d.external ? "" : absl::StrCat(" (recipe ", d.hash, ")")));
    plans.push_back(std::move(d));
  }
  return plans;
}

// Every pipeline is a non-empty list of stages with a kind, and the profile
// patches only kinds some pipeline has.
absl::Status CheckPipelines(const JsonFields& f, const Json& pipelines, const Profile& profile) {
  std::set<std::string> known_kinds;
  for (const auto& p : pipelines.items()) {
    const std::string where = f.Path("pipelines." + p.key());
    if (!p.value().is_array() || p.value().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": expected a list of stages"));
    }
    for (const Json& stage : p.value()) {
      RETURN_IF_ERROR(CheckObject(stage, where));
      if (!stage.contains("kind") || !stage["kind"].is_string()) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": a stage has no \"kind\""));
      }
      known_kinds.insert(stage["kind"].get<std::string>());
    }
  }
  for (const auto& item : profile.stages.items()) {
    if (item.key() != "*" && known_kinds.count(item.key()) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(profile.path, ".stages.", item.key(), ": no pipeline has this stage kind"));
    }
    RETURN_IF_ERROR(CheckObject(item.value(), absl::StrCat(profile.path, ".stages.", item.key())));
  }
  return absl::OkStatus();
}

// One variant with its patches applied: what every repeat of it shares.
struct Variant {
  reports::VariantInfo info;
  Json run_patches = Json::array();  // the variant's "run", then the profile's for it
  Json stages;                       // the pipeline with the variant's and the profile's stage patches
  Json dqn;                          // null: no DQN step
};

// The DQN step of a variant: the spec's, then the profile's and the
// variant's patches; its stage must be in the pipeline.
absl::StatusOr<Json> VariantDqn(const Json& dqn_base, const Profile& profile, const Json& variant_dqn,
                                const Json& pipeline_stages, const std::string& pipeline, const std::string& vpath) {
  if (dqn_base.empty()) {
    if (!variant_dqn.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(vpath, ".dqn: the spec has no \"dqn\" step to patch"));
    }
    return Json();
  }
  Json dqn = dqn_base;
  dqn.merge_patch(profile.dqn);
  dqn.merge_patch(variant_dqn);
  JsonFields df(dqn, vpath + ".dqn");
  RETURN_IF_ERROR(df.Check({"stage", "config"}));
  ASSIGN_OR_RETURN(std::string dqn_stage, df.String("stage"));
  ASSIGN_OR_RETURN(Json dqn_config, df.Object("config"));
  bool found = false;
  for (const Json& stage : pipeline_stages) {
    found = found || (stage.contains("name") && stage["name"].is_string() && stage["name"] == dqn_stage);
  }
  if (!found) {
    return absl::InvalidArgumentError(
        absl::StrCat(vpath, ".dqn.stage: pipeline '", pipeline, "' has no stage named '", dqn_stage, "'"));
  }
  return dqn;
}

// The pipeline's stages with the variant's per-kind patches, then the
// profile's "*" and per-kind ones (so a profile's caps win), then the
// profile's patches for this variant (profiles.<p>.variants.<id>.stages).
absl::StatusOr<Json> VariantStages(const Json& pipeline_stages, const Json& variant_stages, const Profile& profile,
                                   const Json& profile_variant_stages, const std::string& pipeline,
                                   const std::string& vpath) {
  for (const Json* patches : {&variant_stages, &profile_variant_stages}) {
    for (const auto& item : patches->items()) {
      bool used = false;
      for (const Json& stage : pipeline_stages) used = used || stage["kind"] == item.key();
      if (!used) {
        return absl::InvalidArgumentError(absl::StrCat(patches == &variant_stages ? vpath : profile.path + ".variants",
                                                       ".stages.", item.key(), ": pipeline '", pipeline,
                                                       "' has no stage of this kind"));
      }
    }
  }
  Json stages = Json::array();
  for (Json stage : pipeline_stages) {
    const std::string kind = stage["kind"].get<std::string>();
    if (variant_stages.contains(kind)) stage.merge_patch(variant_stages[kind]);
    if (profile.stages.contains("*")) stage.merge_patch(profile.stages["*"]);
    if (profile.stages.contains(kind)) stage.merge_patch(profile.stages[kind]);
    if (profile_variant_stages.contains(kind)) stage.merge_patch(profile_variant_stages[kind]);
    stages.push_back(stage);
  }
  return stages;
}

absl::StatusOr<Variant> ParseVariant(const Json& v, const std::string& vpath, const Json& pipelines,
                                     const Json& dqn_base, const Profile& profile) {
  JsonFields vf(v, vpath);
  RETURN_IF_ERROR(vf.Check({"id", "model", "paper_model", "pipeline", "run", "stages", "dqn"}));
  Variant out;
  ASSIGN_OR_RETURN(out.info.id, vf.String("id"));
  ASSIGN_OR_RETURN(out.info.model, vf.String("model"));
  ASSIGN_OR_RETURN(out.info.paper_model, vf.String("paper_model", ""));
  ASSIGN_OR_RETURN(std::string pipeline, vf.String("pipeline"));
  ASSIGN_OR_RETURN(Json variant_run, vf.Object("run"));
  ASSIGN_OR_RETURN(Json variant_stages, vf.Object("stages"));
  ASSIGN_OR_RETURN(Json variant_dqn, vf.Object("dqn"));
  if (!pipelines.contains(pipeline)) {
    return absl::InvalidArgumentError(absl::StrCat(vpath, ".pipeline: no pipeline '", pipeline, "'"));
  }
  const Json& pipeline_stages = pipelines[pipeline];
  ASSIGN_OR_RETURN(out.dqn, VariantDqn(dqn_base, profile, variant_dqn, pipeline_stages, pipeline, vpath));
  Json profile_variant_run = Json::object(), profile_variant_stages = Json::object();
  if (profile.variants.contains(out.info.id)) {
    JsonFields pv(profile.variants[out.info.id], profile.path + ".variants." + out.info.id);
    RETURN_IF_ERROR(pv.Check({"run", "stages"}));
    ASSIGN_OR_RETURN(profile_variant_run, pv.Object("run"));
    ASSIGN_OR_RETURN(profile_variant_stages, pv.Object("stages"));
  }
  ASSIGN_OR_RETURN(out.stages, VariantStages(pipeline_stages, variant_stages, profile, profile_variant_stages,
                                             pipeline, vpath));
  out.run_patches = Json::array({variant_run, profile_variant_run});
  return out;
}

// Per stage i: the hash of the run document without its name and with
// stages 0..i, all but the stages resolved against the engine's defaults
// (so a variant spelling out a default is the same run); train/stage_store.h
// keys the fully resolved spec and the dataset's content.
std::vector<std::string> StageIds(const Json& document) {
  std::vector<std::string> ids;
  Json prefix = document;
  prefix.erase("stages");
  if (auto resolved = train::ResolveAgainst(prefix, train::RunDefaults(), "plan"); resolved.ok()) prefix = *resolved;
  prefix.erase("name");
  const Json model = prefix.contains("model") ? prefix["model"] : Json();
  prefix["stages"] = Json::array();
  for (const Json& stage : document["stages"]) {
    prefix["stages"].push_back(stage);
    // The model as the stage store keys it (the autoencoder reads only some of it).
    if (!model.is_null()) prefix["model"] = train::ModelForStages(model, prefix["stages"]);
    ids.push_back(JsonHash(prefix));
  }
  return ids;
}

// Repeat `repeat` of `variant`: base, the profile's "run", the variant's
// patches; its seed, stages and datasets.
absl::StatusOr<PlannedRun> PlanRun(const std::string& experiment, const Variant& variant, int repeat,
                                   uint64_t seed, const Json& base, const Profile& profile,
                                   const std::map<std::string, std::string>& dataset_dirs, const std::string& vpath,
                                   bool resplit) {
  PlannedRun run;
  run.variant = variant.info.id;
  run.repeat = repeat;
  run.seed = RepeatSeed(seed, repeat);
  Json doc = base;
  doc.merge_patch(profile.run);
  for (const Json& patch : variant.run_patches) doc.merge_patch(patch);
  doc["name"] = absl::StrCat(experiment, "-", variant.info.id, "-s", repeat);
  doc["seed"] = run.seed;
  if (!resplit) doc["data"]["split_seed"] = SplitSeed(seed);
  doc["stages"] = variant.stages;
  RETURN_IF_ERROR(SubstituteDatasets(doc, dataset_dirs, vpath));
  run.document = std::move(doc);
  run.stage_ids = StageIds(run.document);
  if (!variant.dqn.is_null()) {
    run.dqn = variant.dqn;
    run.dqn["config"]["seed"] = run.seed;
  }
  run.hash = run.dqn.is_null() ? JsonHash(run.document) : JsonHash({{"run", run.document}, {"dqn", run.dqn}});
  run.dir = absl::StrCat("runs/", variant.info.id, "/s", repeat, "-", run.hash.substr(0, 8));
  return run;
}

}  // namespace

absl::StatusOr<Plan> MakePlan(const Json& spec, const std::string& origin, const PlanOptions& options) {
  JsonFields f(spec, origin);
  RETURN_IF_ERROR(f.Check({"experiment", "title", "description", "seed", "seeds", "datasets", "external_dataset",
                           "base", "pipelines", "variants", "profiles", "tables", "figures", "dqn"}));
  Plan plan;
  plan.profile = options.profile;
  ASSIGN_OR_RETURN(plan.experiment, f.String("experiment"));
  ASSIGN_OR_RETURN(std::string title, f.String("title"));
  ASSIGN_OR_RETURN(uint64_t seed, f.Uint("seed"));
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
  ASSIGN_OR_RETURN(Profile profile, ParseProfile(f, profiles, options.profile, spec_seeds, options.seeds));
  if (dqn_base.empty() && !profile.dqn.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(profile.path, ".dqn: the spec has no \"dqn\" step to patch"));
  }
  std::vector<std::string> data_lines;
  ASSIGN_OR_RETURN(plan.datasets, PlanDatasets(f, datasets, external, profile, options, &data_lines));
  std::map<std::string, std::string> dataset_dirs;
  for (const DatasetPlan& d : plan.datasets) dataset_dirs[d.name] = d.dir;
  RETURN_IF_ERROR(CheckPipelines(f, pipelines, profile));

  ASSIGN_OR_RETURN(auto variants, f.Array("variants"));
  std::set<std::string> variant_ids;
  for (const auto& [v, vpath] : variants) {
    ASSIGN_OR_RETURN(Variant variant, ParseVariant(*v, vpath, pipelines, dqn_base, profile));
    if (!variant_ids.insert(variant.info.id).second) {
      return absl::InvalidArgumentError(absl::StrCat(vpath, ".id: duplicate variant '", variant.info.id, "'"));
    }
    for (int repeat = 0; repeat < profile.seeds; ++repeat) {
      ASSIGN_OR_RETURN(PlannedRun run,
                       PlanRun(plan.experiment, variant, repeat, seed, base, profile, dataset_dirs, vpath,
                               options.resplit));
      plan.record.runs.push_back({run.variant, run.seed, run.dir});
      plan.runs.push_back(std::move(run));
    }
    plan.record.variants.push_back(variant.info);
  }
  for (const auto& item : profile.variants.items()) {
    if (variant_ids.count(item.key()) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(profile.path, ".variants.", item.key(), ": not a variant of the spec"));
    }
  }

  // The record render reads; parsing it checks tables and figures.
  plan.tables = spec.value("tables", Json::array());
  plan.figures = spec.value("figures", Json::array());
  plan.record.experiment = plan.experiment;
  plan.record.title = title;
  plan.record.profile = options.profile;
  const std::string splits =
      options.resplit ? "Splits (--resplit): each run seed splits each recording by episode (70/15/15) its own way."
                      : absl::StrCat("Splits: each recording split once by episode (70/15/15, data seed ",
                                     SplitSeed(seed), "), the same for every run; the run seeds vary initialisation, "
                                     "batch order and noise only.");
  plan.record.context = absl::StrCat(profile.description, " Data: ", absl::StrJoin(data_lines, "; "), ". ", splits, " ",
                                     profile.seeds, " seeds derived from seed ", seed, ".");
  ASSIGN_OR_RETURN(plan.record, reports::ParseExperimentRecord(plan.RecordJson(), origin));
  return plan;
}

uint64_t SplitSeed(uint64_t seed) {
  const uint64_t s = DeriveSeed(seed, "data/split");
  return s == 0 ? 1 : s;  // 0 means "derive from the run seed" in a run spec
}

absl::StatusOr<std::vector<std::string>> ExperimentNamesIn(const std::string& specs_dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  std::vector<std::string> names;
  for (fs::directory_iterator it(specs_dir, error), end; !error && it != end; it.increment(error)) {
    const fs::path& path = it->path();
    const std::string stem = path.stem().string();
    if (it->is_regular_file() && path.extension() == ".json" && !stem.empty() && stem[0] != '_') {
      names.push_back(stem);
    }
  }
  if (error) {
    return absl::NotFoundError(absl::StrCat(specs_dir, ": cannot list the experiment specs: ", error.message()));
  }
  if (names.empty()) return absl::NotFoundError(absl::StrCat(specs_dir, ": no experiment spec (<name>.json)"));
  std::sort(names.begin(), names.end());
  return names;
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
