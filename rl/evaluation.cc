#include "rl/evaluation.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "envs/vehicle.h"

namespace carnet::rl {
namespace {

void AddTerms(const envs::RewardTerms& step, double scale, envs::RewardTerms* sum) {
  sum->collision += scale * step.collision;
  sum->speed += scale * step.speed;
  sum->fast += scale * step.fast;
  sum->out += scale * step.out;
  sum->steer += scale * step.steer;
  sum->lateral += scale * step.lateral;
  sum->constant += scale * step.constant;
  sum->total += scale * step.total;
}

envs::RewardTerms Zero() {
  envs::RewardTerms t;
  t.constant = 0;
  return t;
}

double RouteCompletion(const envs::DrivingEnv& env, const std::string& done_reason) {
  return done_reason == "goal" || env.route_length() <= 0
             ? 1.0
             : std::clamp(env.route_progress() / env.route_length(), 0.0, 1.0);
}

void Summarize(EvalSummary* summary) {
  const double n = static_cast<double>(summary->episodes.size());
  for (const EpisodeStats& s : summary->episodes) {
    AddTerms(s.reward, 1.0 / n, &summary->mean);
    summary->mean_length += s.length / n;
    summary->mean_route_completion += s.route_completion / n;
  }
}

}  // namespace

std::vector<std::string> RewardTermNames() {
  return {"collision", "speed", "fast", "out", "steer", "lateral", "constant", "total"};
}

std::vector<double> RewardTermValues(const envs::RewardTerms& t) {
  return {t.collision, t.speed, t.fast, t.out, t.steer, t.lateral, t.constant, t.total};
}

absl::StatusOr<EvalSummary> Evaluate(envs::DrivingEnv& env, ObservationPipeline& pipeline, const Policy& policy,
                                     const std::vector<uint64_t>& seeds, int64_t agent_step,
                                     std::vector<std::vector<uint8_t>>* frames) {
  if (seeds.empty()) return absl::InvalidArgumentError("evaluation: no evaluation seeds");
  EvalSummary summary;
  summary.agent_step = agent_step;
  summary.mean = Zero();
  if (frames != nullptr) frames->clear();
  for (size_t e = 0; e < seeds.size(); ++e) {
    EpisodeStats stats;
    stats.seed = seeds[e];
    stats.reward = Zero();
    ASSIGN_OR_RETURN(envs::Observation obs, env.Reset(seeds[e]));
    RETURN_IF_ERROR(pipeline.Reset(obs));
    const bool keep = frames != nullptr && e == 0;
    if (keep) frames->push_back(obs.gray.at(pipeline.camera_index()));
    while (true) {
      ASSIGN_OR_RETURN(const at::Tensor features, pipeline.Features());
      const int64_t action = policy(features);
      ASSIGN_OR_RETURN(envs::StepResult step, env.Step(envs::ActionToControls(static_cast<int>(action))));
      AddTerms(step.info.reward, 1.0, &stats.reward);
      ++stats.length;
      if (keep) frames->push_back(step.observation.gray.at(pipeline.camera_index()));
      if (step.done) {
        stats.done_reason = step.info.done_reason;
        break;
      }
      RETURN_IF_ERROR(pipeline.Push(static_cast<int>(action), step.observation));
    }
    stats.route_completion = RouteCompletion(env, stats.done_reason);
    summary.episodes.push_back(stats);
  }
  Summarize(&summary);
  return summary;
}

absl::StatusOr<EvalSummary> EvaluateControls(envs::DrivingEnv& env, const ControlPolicy& policy,
                                             const std::vector<uint64_t>& seeds) {
  if (seeds.empty()) return absl::InvalidArgumentError("evaluation: no evaluation seeds");
  EvalSummary summary;
  summary.mean = Zero();
  for (const uint64_t seed : seeds) {
    EpisodeStats stats;
    stats.seed = seed;
    stats.reward = Zero();
    RETURN_IF_ERROR(env.Reset(seed).status());
    while (true) {
      ASSIGN_OR_RETURN(envs::StepResult step, env.Step(policy(env)));
      AddTerms(step.info.reward, 1.0, &stats.reward);
      ++stats.length;
      if (step.done) {
        stats.done_reason = step.info.done_reason;
        break;
      }
    }
    stats.route_completion = RouteCompletion(env, stats.done_reason);
    summary.episodes.push_back(stats);
  }
  Summarize(&summary);
  return summary;
}

nlohmann::json EvalSummaryJson(const EvalSummary& s) {
  nlohmann::json j;
  j["agent_step"] = s.agent_step;
  j["mean_reward"] = s.mean.total;
  const std::vector<std::string> names = RewardTermNames();
  const std::vector<double> values = RewardTermValues(s.mean);
  for (size_t i = 0; i < names.size(); ++i) j["mean_terms"][names[i]] = values[i];
  j["mean_length"] = s.mean_length;
  j["mean_route_completion"] = s.mean_route_completion;
  for (const EpisodeStats& e : s.episodes) {
    nlohmann::json ej;
    ej["seed"] = e.seed;
    ej["reward"] = e.reward.total;
    const std::vector<double> v = RewardTermValues(e.reward);
    for (size_t i = 0; i < names.size(); ++i) ej["terms"][names[i]] = v[i];
    ej["length"] = e.length;
    ej["route_completion"] = e.route_completion;
    ej["done_reason"] = e.done_reason;
    j["episodes"].push_back(ej);
  }
  return j;
}

}  // namespace carnet::rl
