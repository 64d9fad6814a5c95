#include "rl/dqn_config.h"

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "rl/prioritized_replay.h"
#include "train/spec.h"

namespace carnet::rl {
namespace {

Json IntList(std::vector<int64_t> values) {
  return Json{{"$array_of", "integer"}, {"default", values}};
}

Json BuildDefaults() {
  const DqnConfig d;  // SPEC 4 / stable-baselines values
  return Json{
      {"seed", 1},
      {"threads", 1},
      {"total_steps", 500000},
      {"checkpoint_period", 5000},
      {"warm_start", false},
      {"strip_frames", 8},
      {"eval", {{"period", 25000}, {"seeds", IntList({9001, 9002, 9003, 9004, 9005})}}},
      {"window", {{"frames", 5}, {"delta", 4}}},
      {"env",
       {{"town", "town01"},
        {"appearance", "default"},
        {"layout_seed", 0},
        {"size", 0},  // rendered frame side; 0: the backbone's input size
        {"max_steps", 1000},
        {"traffic_vehicles", -1}}},
      {"dqn",
       {{"hidden", IntList(d.hidden)},
        {"learning_rate", d.learning_rate},
        {"batch_size", d.batch_size},
        {"n_step", d.n_step},
        {"gamma", d.gamma},
        {"learning_starts", d.learning_starts},
        {"train_period", d.train_period},
        {"target_update_period", d.target_update_period},
        {"huber", d.huber},
        {"double_q", d.double_q},
        {"grad_clip_norm", d.grad_clip_norm},
        {"epsilon_start", d.epsilon_start},
        {"epsilon_end", d.epsilon_end},
        // epsilon decays over this fraction of total_steps (stable-baselines'
        // exploration_fraction); beta anneals over the whole run.
        {"exploration_fraction", 0.1}}},
      {"replay",
       {{"capacity", d.replay.capacity},
        {"alpha", d.replay.alpha},
        {"beta_start", d.replay.beta_start},
        {"beta_end", d.replay.beta_end},
        {"priority_epsilon", d.replay.priority_epsilon},
        {"storage", "float16"}}},
  };
}

absl::Status Require(bool ok, const std::string& where, const std::string& what) {
  return ok ? absl::OkStatus() : absl::InvalidArgumentError(absl::StrCat(where, ": ", what));
}

}  // namespace

const Json& DqnTrainingDefaults() {
  static const Json* defaults = new Json(BuildDefaults());
  return *defaults;
}

absl::StatusOr<DqnTrainingConfig> ParseDqnTrainingConfig(const Json& document, const std::string& origin) {
  ASSIGN_OR_RETURN(Json r, train::ResolveAgainst(document, DqnTrainingDefaults(), origin));
  DqnTrainingConfig c;
  c.resolved = r;
  c.seed = r.at("seed").get<uint64_t>();
  c.threads = r.at("threads").get<int>();
  c.total_steps = r.at("total_steps").get<int64_t>();
  c.checkpoint_period = r.at("checkpoint_period").get<int64_t>();
  c.warm_start = r.at("warm_start").get<bool>();
  c.strip_frames = r.at("strip_frames").get<int>();
  c.eval_period = r.at("eval").at("period").get<int64_t>();
  for (int64_t s : r.at("eval").at("seeds").get<std::vector<int64_t>>()) c.eval_seeds.push_back(s);
  c.window.frames = r.at("window").at("frames").get<int>();
  c.window.delta = r.at("window").at("delta").get<int>();
  const Json& e = r.at("env");
  c.env.town = e.at("town").get<std::string>();
  c.env.appearance = e.at("appearance").get<std::string>();
  c.env.layout_seed = e.at("layout_seed").get<uint64_t>();
  c.env.width = c.env.height = e.at("size").get<int>();
  c.env.max_steps = e.at("max_steps").get<int>();
  c.env.traffic_vehicles = e.at("traffic_vehicles").get<int>();
  c.env.cameras = {"front"};
  const Json& q = r.at("dqn");
  c.dqn.num_actions = data::kNumActionClasses;
  c.dqn.hidden = q.at("hidden").get<std::vector<int64_t>>();
  c.dqn.learning_rate = q.at("learning_rate").get<double>();
  c.dqn.batch_size = q.at("batch_size").get<int64_t>();
  c.dqn.n_step = q.at("n_step").get<int>();
  c.dqn.gamma = q.at("gamma").get<double>();
  c.dqn.learning_starts = q.at("learning_starts").get<int64_t>();
  c.dqn.train_period = q.at("train_period").get<int64_t>();
  c.dqn.target_update_period = q.at("target_update_period").get<int64_t>();
  c.dqn.huber = q.at("huber").get<bool>();
  c.dqn.double_q = q.at("double_q").get<bool>();
  c.dqn.grad_clip_norm = q.at("grad_clip_norm").get<double>();
  c.dqn.epsilon_start = q.at("epsilon_start").get<double>();
  c.dqn.epsilon_end = q.at("epsilon_end").get<double>();
  const double fraction = q.at("exploration_fraction").get<double>();
  c.dqn.epsilon_decay_steps = static_cast<int64_t>(fraction * c.total_steps);
  const Json& p = r.at("replay");
  c.dqn.replay.capacity = p.at("capacity").get<int64_t>();
  c.dqn.replay.alpha = p.at("alpha").get<double>();
  c.dqn.replay.beta_start = p.at("beta_start").get<double>();
  c.dqn.replay.beta_end = p.at("beta_end").get<double>();
  c.dqn.replay.beta_anneal_steps = c.total_steps;
  c.dqn.replay.priority_epsilon = p.at("priority_epsilon").get<double>();
  ASSIGN_OR_RETURN(c.dqn.replay.storage, ParseObsStorage(p.at("storage").get<std::string>()));

  RETURN_IF_ERROR(Require(c.threads >= 1, origin + ": threads", "must be >= 1"));
  RETURN_IF_ERROR(Require(c.total_steps >= 1, origin + ": total_steps", "must be >= 1"));
  RETURN_IF_ERROR(Require(c.checkpoint_period >= 1, origin + ": checkpoint_period", "must be >= 1"));
  RETURN_IF_ERROR(Require(c.eval_period >= 1, origin + ": eval.period", "must be >= 1"));
  RETURN_IF_ERROR(Require(!c.eval_seeds.empty(), origin + ": eval.seeds", "must list at least one seed"));
  RETURN_IF_ERROR(Require(c.env.width >= 0, origin + ": env.size", "must be >= 0"));
  RETURN_IF_ERROR(Require(c.env.max_steps >= 1, origin + ": env.max_steps", "must be >= 1"));
  RETURN_IF_ERROR(Require(fraction >= 0 && fraction <= 1, origin + ": dqn.exploration_fraction", "must be in [0, 1]"));
  RETURN_IF_ERROR(Require(c.dqn.replay.storage != ObsStorage::kUint8, origin + ": replay.storage",
                          "features need float16 or float32"));
  if (absl::Status s = ValidateDqnConfig(c.dqn); !s.ok()) return absl::InvalidArgumentError(absl::StrCat(origin, ": ", s.message()));
  return c;
}

}  // namespace carnet::rl
