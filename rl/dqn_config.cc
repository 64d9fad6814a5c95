#include "rl/dqn_config.h"

#include <functional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "rl/prioritized_replay.h"
#include "train/spec.h"

namespace carnet::rl {
namespace {

// The paper's configuration as a struct: the members' own defaults (SPEC 4,
// stable-baselines) plus the few that differ for DQN training.
DqnTrainingConfig DefaultConfig() {
  DqnTrainingConfig c;
  c.eval_seeds = {9001, 9002, 9003, 9004, 9005};
  c.env.width = c.env.height = 0;  // rendered frame side; 0: the backbone's input size
  c.dqn.replay.storage = ObsStorage::kFloat16;
  return c;
}

// One row per config key: its path in the document, how it is written from and
// read into the struct, and its range. Both the defaults document and the
// parser are made from these rows, so each key is spelled once.
struct Key {
  std::string path;  // dotted
  std::function<Json(DqnTrainingConfig&)> write;
  std::function<absl::Status(const Json&, DqnTrainingConfig&)> read;
  std::function<std::string(DqnTrainingConfig&)> problem;  // "" when the value is in range
};

template <typename T>
using Member = std::function<T&(DqnTrainingConfig&)>;

template <typename T>
Json Written(const T& value) {
  return Json(value);
}
template <typename T>
Json Written(const std::vector<T>& values) {  // a typed list (train/spec.h)
  return Json{{"$array_of", "integer"}, {"default", values}};
}

template <typename T>
Key Field(std::string path, Member<T> member, std::function<std::string(const T&)> problem = nullptr) {
  return Key{std::move(path), [member](DqnTrainingConfig& c) { return Written(member(c)); },
             [member](const Json& v, DqnTrainingConfig& c) {
               member(c) = v.get<T>();
               return absl::OkStatus();
             },
             [member, problem](DqnTrainingConfig& c) { return problem ? problem(member(c)) : std::string(); }};
}

template <typename T>
std::function<std::string(const T&)> AtLeast(T minimum) {
  return [minimum](const T& v) { return v >= minimum ? std::string() : absl::StrCat("must be >= ", minimum); };
}

const std::vector<Key>& Keys() {
  using C = DqnTrainingConfig;
  static const std::vector<Key>* keys = new std::vector<Key>{
      Field<uint64_t>("seed", [](C& c) -> uint64_t& { return c.seed; }),
      Field<int>("threads", [](C& c) -> int& { return c.threads; }, AtLeast(1)),
      Field<int64_t>("total_steps", [](C& c) -> int64_t& { return c.total_steps; }, AtLeast<int64_t>(1)),
      Field<int64_t>("checkpoint_period", [](C& c) -> int64_t& { return c.checkpoint_period; }, AtLeast<int64_t>(1)),
      Field<bool>("warm_start", [](C& c) -> bool& { return c.warm_start; }),
      Field<int>("strip_frames", [](C& c) -> int& { return c.strip_frames; }),
      Field<int64_t>("eval.period", [](C& c) -> int64_t& { return c.eval_period; }, AtLeast<int64_t>(1)),
      Field<std::vector<uint64_t>>("eval.seeds", [](C& c) -> std::vector<uint64_t>& { return c.eval_seeds; },
                                   [](const std::vector<uint64_t>& v) {
                                     return v.empty() ? "must list at least one seed" : "";
                                   }),
      Field<int>("window.frames", [](C& c) -> int& { return c.window.frames; }),
      Field<int>("window.delta", [](C& c) -> int& { return c.window.delta; }),
      Field<std::string>("env.town", [](C& c) -> std::string& { return c.env.town; }),
      Field<std::string>("env.appearance", [](C& c) -> std::string& { return c.env.appearance; }),
      Field<uint64_t>("env.layout_seed", [](C& c) -> uint64_t& { return c.env.layout_seed; }),
      Field<int>("env.size", [](C& c) -> int& { return c.env.width; }, AtLeast(0)),
      Field<int>("env.max_steps", [](C& c) -> int& { return c.env.max_steps; }, AtLeast(1)),
      Field<int>("env.traffic_vehicles", [](C& c) -> int& { return c.env.traffic_vehicles; }),
      Field<std::vector<int64_t>>("dqn.hidden", [](C& c) -> std::vector<int64_t>& { return c.dqn.hidden; }),
      Field<double>("dqn.learning_rate", [](C& c) -> double& { return c.dqn.learning_rate; }),
      Field<int64_t>("dqn.batch_size", [](C& c) -> int64_t& { return c.dqn.batch_size; }),
      Field<int>("dqn.n_step", [](C& c) -> int& { return c.dqn.n_step; }),
      Field<double>("dqn.gamma", [](C& c) -> double& { return c.dqn.gamma; }),
      Field<int64_t>("dqn.learning_starts", [](C& c) -> int64_t& { return c.dqn.learning_starts; }),
      Field<int64_t>("dqn.train_period", [](C& c) -> int64_t& { return c.dqn.train_period; }),
      Field<int64_t>("dqn.target_update_period", [](C& c) -> int64_t& { return c.dqn.target_update_period; }),
      Field<bool>("dqn.huber", [](C& c) -> bool& { return c.dqn.huber; }),
      Field<bool>("dqn.double_q", [](C& c) -> bool& { return c.dqn.double_q; }),
      Field<double>("dqn.grad_clip_norm", [](C& c) -> double& { return c.dqn.grad_clip_norm; }),
      Field<double>("dqn.epsilon_start", [](C& c) -> double& { return c.dqn.epsilon_start; }),
      Field<double>("dqn.epsilon_end", [](C& c) -> double& { return c.dqn.epsilon_end; }),
      Field<double>("dqn.exploration_fraction", [](C& c) -> double& { return c.exploration_fraction; },
                    [](const double& v) { return v >= 0 && v <= 1 ? "" : "must be in [0, 1]"; }),
      Field<int64_t>("replay.capacity", [](C& c) -> int64_t& { return c.dqn.replay.capacity; }),
      Field<double>("replay.alpha", [](C& c) -> double& { return c.dqn.replay.alpha; }),
      Field<double>("replay.beta_start", [](C& c) -> double& { return c.dqn.replay.beta_start; }),
      Field<double>("replay.beta_end", [](C& c) -> double& { return c.dqn.replay.beta_end; }),
      Field<double>("replay.priority_epsilon", [](C& c) -> double& { return c.dqn.replay.priority_epsilon; }),
      Key{"replay.storage", [](C& c) { return Json(ObsStorageName(c.dqn.replay.storage)); },
          [](const Json& v, C& c) {
            ASSIGN_OR_RETURN(c.dqn.replay.storage, ParseObsStorage(v.get<std::string>()));
            return absl::OkStatus();
          },
          [](C& c) {
            return c.dqn.replay.storage == ObsStorage::kUint8 ? "features need float16 or float32" : "";
          }},
  };
  return *keys;
}

Json::json_pointer Pointer(const std::string& dotted) {
  return Json::json_pointer("/" + absl::StrReplaceAll(dotted, {{".", "/"}}));
}

Json BuildDefaults() {
  DqnTrainingConfig defaults = DefaultConfig();
  Json document = Json::object();
  for (const Key& key : Keys()) document[Pointer(key.path)] = key.write(defaults);
  return document;
}

}  // namespace

const Json& DqnTrainingDefaults() {
  static const Json* defaults = new Json(BuildDefaults());
  return *defaults;
}

absl::StatusOr<DqnTrainingConfig> ParseDqnTrainingConfig(const Json& document, const std::string& origin) {
  ASSIGN_OR_RETURN(Json resolved, train::ResolveAgainst(document, DqnTrainingDefaults(), origin));
  DqnTrainingConfig c = DefaultConfig();
  for (const Key& key : Keys()) {
    const std::string where = absl::StrCat(origin, ": ", key.path);
    if (absl::Status s = key.read(resolved.at(Pointer(key.path)), c); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": ", s.message()));
    }
    if (const std::string problem = key.problem(c); !problem.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": ", problem));
    }
  }
  // What follows from the keys rather than being one.
  c.resolved = std::move(resolved);
  c.env.height = c.env.width;
  c.env.cameras = {"front"};
  c.dqn.num_actions = data::kNumActionClasses;
  c.dqn.epsilon_decay_steps = static_cast<int64_t>(c.exploration_fraction * c.total_steps);
  c.dqn.replay.beta_anneal_steps = c.total_steps;
  if (absl::Status s = ValidateDqnConfig(c.dqn); !s.ok()) return absl::InvalidArgumentError(absl::StrCat(origin, ": ", s.message()));
  return c;
}

}  // namespace carnet::rl
