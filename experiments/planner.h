// Experiment specs as data (experiments/specs/<name>.json) and their expansion
// into datasets and training runs, without running anything:
//
//   {"experiment": "imitation_sim", "title": "...", "seed": 6001, "seeds": 5,
//    "datasets": {"sim": {"tool": "simulator", "description": "...", "args": {...}}},
//    "external_dataset": "sim"?,   // the dataset --dataset=DIR replaces
//    "base": {run spec without stages, e.g. "model": {...}, "data": {"dataset": "$sim"}},
//    "pipelines": {"carnet": [stage, ...], "world_models": [...]},
//    "variants": [{"id", "model", "paper_model"?, "pipeline", "run"?: merge patch,
//                  "stages"?: {"<stage kind>": patch}, "dqn"?: patch}],
//    "profiles": {"smoke"|"cpu"|"paper": {"description", "seeds"?,
//                  "datasets"?: {"sim": {"args": patch}}, "run"?: patch,
//                  "stages"?: {"*": patch, "<stage kind>": patch},
//                  "variants"?: {"<id>": {"run"?: patch, "stages"?: {"<stage kind>": patch}}},
//                  "dqn"?: patch}},
//    "tables": [reports/experiment_record.h TableSpec], "figures": [FigureSpec],
//    "dqn"?: {"stage": "<stage>", "config": {//rl:train_dqn config}}}
//
// "dqn" adds a step after the training run: DQN on the frozen backbone of
// the finished stage <stage> (rl/dqn_training.h); a variant's and the
// profile's "dqn" are merge patches over it, and the config's "seed" is the
// repeat's seed. The DQN run's directory then holds the run's result.
//
// A run document is `base`, then the profile's "run", the variant's "run" and
// the profile's patch for that variant (JSON merge patches, RFC 7386); its
// "stages" are the variant's pipeline with the variant's per-kind patches,
// then the profile's "*" and per-kind patches (so a profile's caps win), then
// the profile's stage patches for that variant; "data.split_seed" is the
// suite's data seed (SplitSeed) unless PlanOptions.resplit; "seed" is repeat i's seed and every string "$<dataset>" is that dataset's
// directory. Repeat i's seed is DeriveSeed(seed, "repeat<i>"), so asking for
// more seeds keeps the first ones (and their runs). The shipped specs take
// "seed" from specs/_common.json, the suite's seed: repeat i has the same
// seed in every experiment, so the same pipeline in two experiments is the
// same run (and its stages are trained once, train/stage_store.h).
#ifndef CARNET_EXPERIMENTS_PLANNER_H_
#define CARNET_EXPERIMENTS_PLANNER_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "reports/experiment_record.h"

namespace carnet::experiments {

using Json = nlohmann::json;

// A dataset recipe: the tool that writes it and its flags. Its hash names the
// directory, so the same recipe is built once and shared by experiments.
struct DatasetPlan {
  std::string name;         // key in the spec, e.g. "sim"
  std::string tool;         // "simulator" (//envs:record) or "synthetic" (//data:make_synthetic)
  std::string description;  // for the tables' context line
  Json args;                // flags of the tool, e.g. {"episodes": 20}
  std::string hash;         // 16 hex digits over {tool, args} and the tool's version (from 2 on)
  std::string dir;          // <data_root>/<tool>-<hash>, or the --dataset directory
  bool external = false;    // given by --dataset: never built
};

struct PlannedRun {
  std::string variant;
  int repeat = 0;
  uint64_t seed = 0;
  Json document;     // the run spec handed to the training engine
  Json dqn;          // null, or the DQN step after it: {"stage", "config"} (spec key "dqn")
  std::string hash;  // 16 hex digits over `document` (and `dqn` when there is one)
  // Per stage i: a hash of `document` without its name and with stages 0..i.
  // Runs with equal ids share that stage (train/stage_store.h keys it from
  // the resolved spec and the dataset's content; this is the planner's view).
  std::vector<std::string> stage_ids;
  std::string dir;   // relative to the output directory: runs/<variant>/s<repeat>-<hash 8>
};

struct Plan {
  std::string experiment, profile;
  std::vector<DatasetPlan> datasets;
  std::vector<PlannedRun> runs;  // variant-major, then repeat
  reports::ExperimentRecord record;
  Json tables, figures;          // verbatim from the spec
  Json RecordJson() const;       // experiment.json
};

struct PlanOptions {
  std::string profile = "smoke";
  int seeds = 0;                 // 0: the profile's, else the spec's "seeds", else 5
  std::string data_root;         // where recipe datasets live
  std::string external_dataset;  // --dataset: replaces the spec's external_dataset
  // false (the paper's protocol): every run splits each recording by episode
  // with one data seed, SplitSeed(spec seed), so the run seed varies only
  // initialisation, batch order and noise. true (--resplit): each run seed
  // draws its own split, as before; the record's context says which.
  bool resplit = false;
};

// The data seed of every run of a suite whose spec seed is `seed`.
uint64_t SplitSeed(uint64_t seed);

inline constexpr int kDefaultSeeds = 5;

// 16 hex digits of XXH64 over the canonical (sorted-key) dump.
std::string JsonHash(const Json& j);

// Reads a spec file. "include": ["_common.json", ...] (beside the file) are
// merged first, then the file itself as a JSON merge patch over them, so
// specs share datasets, pipelines and profiles instead of copying them.
absl::StatusOr<Json> LoadSpec(const std::string& path);

// The experiments of a specs directory: every `<name>.json` whose name does
// not start with '_' (those are includes, like _common.json), sorted, so
// that adding an experiment is adding its spec file. An error names the
// directory when it cannot be read or holds no experiment.
absl::StatusOr<std::vector<std::string>> ExperimentNamesIn(const std::string& specs_dir);

// Validates `spec` (unknown keys, unknown pipelines/profiles/variants/claims
// are errors naming `origin` and the key path) and expands it.
absl::StatusOr<Plan> MakePlan(const Json& spec, const std::string& origin, const PlanOptions& options);
absl::StatusOr<Plan> MakePlanFromFile(const std::string& path, const PlanOptions& options);

// Repeat i's seed.
uint64_t RepeatSeed(uint64_t seed, int repeat);

}  // namespace carnet::experiments

#endif  // CARNET_EXPERIMENTS_PLANNER_H_
