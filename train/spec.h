// A training run as data: one JSON file names the model, the data, the
// stages to train in order (each with its optimiser, schedule and patience),
// the seed, the thread count and the device. Parsing resolves it against a
// defaults document (every key the engine knows, with its default): unknown
// keys and values of the wrong type are errors naming the file and the key
// path, e.g. "specs/x.json: stages[1].optimizer.lr: expected a number, got
// \"fast\"". The resolved document (defaults filled in) is what the run
// directory stores, and its hash names the run.
#ifndef CARNET_TRAIN_SPEC_H_
#define CARNET_TRAIN_SPEC_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace carnet::train {

using Json = nlohmann::json;

struct OptimizerSpec {
  double lr = 1e-4;
  double weight_decay = 1e-4;     // Adam's L2 term, as torch.optim.Adam
  double lr_factor = 0.5;         // the plateau multiplies the LR by this
  bool recreate_on_plateau = true;  // a fresh Adam (moments reset), as the reference code
};

struct StageSpec {
  std::string name;  // unique within the run; names checkpoints and metric rows
  std::string kind;  // a registered stage kind, e.g. "ae_pretrain"
  int batch_size = 32;
  int epochs = 1;
  int patience_lr = 5;  // epochs without improvement before the LR is cut
  int patience_es = 12; // epochs without improvement before the stage stops
  // An epoch improves on the best only when its metric is better by more than
  // this fraction of the best (ReduceLROnPlateau's relative threshold), so a
  // curve creeping down by noise-sized steps counts as a plateau. 0: any gain.
  double min_improvement = 0.0;
  OptimizerSpec optimizer;
  std::string init_from;  // earlier stage whose best weights warm-start this one ("" = none)
  int64_t max_train_batches = 0;  // per epoch; 0 = the whole split (caps are for tiny runs)
  int64_t max_eval_batches = 0;   // per validation pass (the final test pass is always whole); 0 = the whole split
  Json options;                   // kind-specific, resolved against the kind's defaults
};

struct RunSpec {
  std::string name;  // human part of the run name; the hash makes it unique
  uint64_t seed = 0;
  int threads = 1;
  // models/fast_layers.h on or off for the whole run: the same function,
  // 3x+ faster on CPU, float32-rounding apart (models/fast_layers_golden_test).
  bool fast_layers = true;
  std::string device = "cpu";  // "cpu" or "cuda"
  Json model;  // resolved "model" section (variant, architecture, ...)
  Json data;   // resolved "data" section (dataset path or recipe, windows, ...)
  std::vector<StageSpec> stages;
  Json resolved;  // the whole resolved document

  // 16 hex digits of XXH64 over the canonical dump of `resolved`.
  std::string Hash() const;
  // "<name>-<hash>": the run directory's name.
  std::string RunName() const;
};

// The defaults of one stage kind: a stage object (common keys such as
// "batch_size" with the kind's values, plus "options" with every
// kind-specific key), or nullptr when `kind` is not registered.
using StageDefaultsLookup = std::function<const Json*(const std::string& kind)>;

// The defaults document of everything but the stages (model, data, seed...).
const Json& RunDefaults();
// The common keys every stage has, with the engine's defaults: StageSpec's
// member initialisers above, the one place they are written.
const Json& CommonStageDefaults();
// A stage kind's defaults: CommonStageDefaults() with `overrides` applied
// (e.g. the kind's batch size and LR from SPEC 3) and `options` as "options".
Json MakeStageDefaults(const Json& overrides, const Json& options);

// Resolves `document` against `defaults`: every key of `document` must be in
// `defaults` with the same type (integers where the default is an integer;
// any number where it is a float); missing keys take the default. Nested
// objects recurse. A default written {"$array_of": "string"|"number"|"integer",
// "default": [...]} is a typed list. `where` prefixes errors ("file: key.path").
absl::StatusOr<Json> ResolveAgainst(const Json& document, const Json& defaults, const std::string& where);

// Parses and resolves a whole run spec. `origin` (the file name) prefixes
// every error.
absl::StatusOr<RunSpec> ParseRunSpec(const Json& document, const StageDefaultsLookup& stage_defaults,
                                     const std::string& origin);
absl::StatusOr<RunSpec> ParseRunSpecText(const std::string& text, const StageDefaultsLookup& stage_defaults,
                                         const std::string& origin);
absl::StatusOr<RunSpec> LoadRunSpec(const std::string& path, const StageDefaultsLookup& stage_defaults);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_SPEC_H_
