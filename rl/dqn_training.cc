#include "rl/dqn_training.h"

#include <dirent.h>
#include <unistd.h>

#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/atomic_file.h"
#include "core/build_stamp.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "core/torch_runtime.h"
#include "envs/vehicle.h"
#include "rl/evaluation.h"
#include "rl/observation_pipeline.h"
#include "train/run_dir.h"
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

// The training episode k's env seed: one logged base stream, so the seed
// log does not grow with the run.
uint64_t EpisodeSeed(uint64_t base, int64_t episode) { return DeriveSeed(base, absl::StrCat("episode_", episode)); }

std::string CurveCsv(const std::vector<Json>& rows) {
  std::string out = "agent_step,mean_reward";
  for (const std::string& n : RewardTermNames()) absl::StrAppend(&out, ",", n);
  absl::StrAppend(&out, ",mean_length,mean_route_completion\n");
  for (const Json& r : rows) {
    absl::StrAppend(&out, r.at("agent_step").get<int64_t>(), ",", absl::StrFormat("%.6f", r.at("mean_reward").get<double>()));
    for (const std::string& n : RewardTermNames()) {
      absl::StrAppend(&out, ",", absl::StrFormat("%.6f", r.at("mean_terms").at(n).get<double>()));
    }
    absl::StrAppend(&out, ",", absl::StrFormat("%.3f", r.at("mean_length").get<double>()), ",",
                    absl::StrFormat("%.6f", r.at("mean_route_completion").get<double>()), "\n");
  }
  return out;
}

std::string EpisodesCsv(const std::vector<Json>& rows) {
  std::string out = "episode,end_step,reward,length,done_reason\n";
  for (const Json& r : rows) {
    absl::StrAppend(&out, r.at("episode").get<int64_t>(), ",", r.at("end_step").get<int64_t>(), ",",
                    absl::StrFormat("%.6f", r.at("reward").get<double>()), ",", r.at("length").get<int64_t>(), ",",
                    r.at("done_reason").get<std::string>(), "\n");
  }
  return out;
}

// `count` frames evenly spread over the episode, side by side, each labelled
// with its step; PNG bytes.
absl::StatusOr<std::string> StripPng(const std::vector<std::vector<uint8_t>>& frames, int width, int height,
                                     int count) {
  if (frames.empty()) return absl::InvalidArgumentError("eval strip: no frames");
  count = std::max(1, std::min<int>(count, static_cast<int>(frames.size())));
  std::vector<cv::Mat> tiles;
  for (int i = 0; i < count; ++i) {
    const size_t index = count == 1 ? 0 : i * (frames.size() - 1) / (count - 1);
    cv::Mat gray(height, width, CV_8UC1, const_cast<uint8_t*>(frames[index].data()));
    cv::Mat tile;
    cv::cvtColor(gray, tile, cv::COLOR_GRAY2BGR);
    cv::putText(tile, absl::StrCat("t=", index), cv::Point(2, 10), cv::FONT_HERSHEY_PLAIN, 0.7,
                cv::Scalar(0, 255, 255), 1);
    tiles.push_back(tile);
    if (i + 1 < count) tiles.push_back(cv::Mat(height, 2, CV_8UC3, cv::Scalar(255, 255, 255)));
  }
  cv::Mat strip;
  cv::hconcat(tiles, strip);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", strip, png)) return absl::InternalError("eval strip: PNG encoding failed");
  return std::string(png.begin(), png.end());
}

constexpr char kStripFile[] = "samples/evaluation/eval_episode.png";

// The evaluations as rows of a training run's metrics.csv (train/run_dir.h),
// so reports read DQN curves like any other: stage "dqn", "epoch" = the
// agent step, val_metric = the mean evaluation reward, the terms as extras.
std::vector<Json> MetricsRows(const std::vector<Json>& curve, double lr) {
  std::vector<Json> rows;
  for (const Json& e : curve) {
    Json row = {{"stage", "dqn"},
                {"epoch", e.at("agent_step")},
                {"train_loss", nullptr},
                {"val_loss", nullptr},
                {"val_metric", e.at("mean_reward")},
                {"lr", lr},
                {"epoch_seconds", nullptr},
                {"mean_length", e.at("mean_length")},
                {"mean_route_completion", e.at("mean_route_completion")}};
    for (const auto& term : e.at("mean_terms").items()) row["reward_" + term.key()] = term.value();
    rows.push_back(row);
  }
  return rows;
}

// The mutable state of a run besides the agent: what state.json holds.
struct LoopState {
  int64_t step = 0;
  int64_t episode = 0;
  std::vector<int> episode_actions;  // actions of the current episode so far
  double episode_reward = 0;
  std::vector<Json> curve;           // EvalSummaryJson rows (without per-episode detail)
  std::vector<Json> train_episodes;

  Json ToJson(const std::string& agent_file) const {
    return Json{{"step", step},
                {"episode", episode},
                {"episode_actions", episode_actions},
                {"episode_reward", episode_reward},
                {"curve", curve},
                {"train_episodes", train_episodes},
                {"agent_file", agent_file}};
  }
  static LoopState FromJson(const Json& j) {
    LoopState s;
    s.step = j.at("step").get<int64_t>();
    s.episode = j.at("episode").get<int64_t>();
    s.episode_actions = j.at("episode_actions").get<std::vector<int>>();
    s.episode_reward = j.at("episode_reward").get<double>();
    s.curve = j.at("curve").get<std::vector<Json>>();
    s.train_episodes = j.at("train_episodes").get<std::vector<Json>>();
    return s;
  }
};

void RemoveOtherAgentFiles(const train::RunDirectory& dir, const std::string& keep) {
  const std::string path = dir.CheckpointFile("");
  DIR* d = opendir(path.c_str());
  if (d == nullptr) return;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("agent_", 0) == 0 && name != keep) ::unlink((path + name).c_str());
  }
  closedir(d);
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
  c.dqn.num_actions = kBackboneActions;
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

absl::StatusOr<DqnTrainingOutcome> TrainDqn(const DqnTrainingConfig& config, DrivingBackbone& backbone,
                                            const DqnTrainingOptions& options) {
  ASSIGN_OR_RETURN(auto dir, train::RunDirectory::Open(options.out_dir));
  RETURN_IF_ERROR(dir->RemoveStaleTemporaries());
  DqnTrainingOutcome outcome;
  const Json config_record = {{"config", config.resolved}, {"backbone", options.backbone_source}};
  if (auto existing = ReadFile(dir->File("config.json")); existing.ok()) {
    if (Json::parse(*existing, nullptr, false) != config_record) {
      return absl::FailedPreconditionError(absl::StrCat(dir->File("config.json"),
                                                        ": the directory holds a run of another config or backbone"));
    }
  } else {
    RETURN_IF_ERROR(WriteFileAtomically(dir->File("config.json"), config_record.dump(2) + "\n"));
  }
  if (auto done = ReadFile(dir->File("result.json")); done.ok()) {
    outcome.already_finished = true;
    outcome.result = Json::parse(*done);
    return outcome;
  }

  SetTorchThreads(config.threads);
  SeedTree seeds(config.seed);
  SeedTorch(seeds.Seed("torch"));  // nothing draws from it today; fixed anyway
  const uint64_t episode_base = seeds.Seed("train_episodes");
  envs::EnvConfig env_config = config.env;
  if (env_config.width == 0) env_config.width = env_config.height = backbone.input_size();
  ASSIGN_OR_RETURN(auto env, envs::DrivingEnv::Create(env_config));
  ASSIGN_OR_RETURN(auto eval_env, envs::DrivingEnv::Create(env_config));  // never disturbs training episodes
  ASSIGN_OR_RETURN(auto pipeline, ObservationPipeline::Create(*env, &backbone, config.window));
  ASSIGN_OR_RETURN(auto eval_pipeline, ObservationPipeline::Create(*eval_env, &backbone, config.window));
  const int64_t dim = backbone.feature_dim();
  ASSIGN_OR_RETURN(auto agent, DqnAgent::Create(config.dqn, MakeIdentityExtractor(dim), {dim}, seeds.Seed("agent")));
  if (config.warm_start) {
    if (backbone.imitation_head().empty()) {
      return absl::InvalidArgumentError(
          "warm_start: the backbone's weights hold no imitation head (use an imitation stage)");
    }
    RETURN_IF_ERROR(agent->WarmStartHead(backbone.imitation_head()));
  }
  const std::string backbone_hash = TensorsHash(backbone.StateTensors());
  {
    // Where and how this process ran (not part of the result: it differs
    // between an uninterrupted and a resumed run).
    // "builds" keeps every build that worked on the run (train/run_dir.h RunBuilds).
    const train::GitState git = train::DescribeGit();
    Json previous;
    if (auto text = ReadFile(dir->File("run.json")); text.ok()) previous = Json::parse(*text, nullptr, false);
    const Json run = {{"seed", config.seed},      {"git_commit", git.commit},      {"git_dirty", git.dirty},
                      {"git_known", git.known},
                      {"builds", train::RunBuilds(previous.is_object() ? &previous : nullptr, ThisBuild())},
                      {"versions", train::LibraryVersions()},
                      {"threads", config.threads}, {"torch_threads", TorchThreads()}, {"host", train::HostName()}};
    RETURN_IF_ERROR(WriteFileAtomically(dir->File("run.json"), run.dump(2) + "\n"));
  }
  std::fprintf(stderr, "dqn: %s backbone, %lld features, head %lld parameters; %s\n",
               BackboneKindName(backbone.kind()).c_str(), static_cast<long long>(dim),
               static_cast<long long>(agent->HeadParameterCount()), agent->replay().Describe().c_str());

  const Policy greedy = [&](const at::Tensor& f) { return agent->Greedy(f); };
  LoopState state;
  if (auto saved = ReadFile(dir->CheckpointFile("state.json")); saved.ok()) {
    const Json j = Json::parse(*saved);
    state = LoopState::FromJson(j);
    RETURN_IF_ERROR(agent->Load(dir->CheckpointFile(j.at("agent_file").get<std::string>())));
    outcome.resumed_at_step = state.step;
    std::fprintf(stderr, "dqn: resuming at step %lld (replaying %zu actions of episode %lld)\n",
                 static_cast<long long>(state.step), state.episode_actions.size(),
                 static_cast<long long>(state.episode));
  }

  // The current episode, brought to where the state says (replaying the
  // actions through the deterministic simulator).
  ASSIGN_OR_RETURN(envs::Observation first, env->Reset(EpisodeSeed(episode_base, state.episode)));
  RETURN_IF_ERROR(pipeline->Reset(first));
  for (int a : state.episode_actions) {
    ASSIGN_OR_RETURN(envs::StepResult r, env->Step(envs::ActionToControls(a)));
    if (r.done) return absl::DataLossError("dqn resume: the replayed episode ended early (simulator not deterministic?)");
    RETURN_IF_ERROR(pipeline->Push(a, r.observation));
  }
  if (state.step == 0 && state.curve.empty()) {
    ASSIGN_OR_RETURN(EvalSummary e, Evaluate(*eval_env, *eval_pipeline, greedy, config.eval_seeds, 0));
    state.curve.push_back(EvalSummaryJson(e));
  }

  Progress progress("dqn", config.total_steps, "step");
  ASSIGN_OR_RETURN(at::Tensor features, pipeline->Features());
  while (state.step < config.total_steps) {
    const int64_t action = agent->Act(features);
    ASSIGN_OR_RETURN(envs::StepResult r, env->Step(envs::ActionToControls(static_cast<int>(action))));
    RETURN_IF_ERROR(pipeline->Push(static_cast<int>(action), r.observation));
    ASSIGN_OR_RETURN(at::Tensor next, pipeline->Features());
    // A step limit truncates (the value still bootstraps); the other ends are terminal.
    const bool terminal = r.done && r.info.done_reason != "step_limit";
    RETURN_IF_ERROR(agent->Observe(features, action, static_cast<float>(r.reward), next, terminal, r.done));
    ++state.step;
    state.episode_actions.push_back(static_cast<int>(action));
    state.episode_reward += r.reward;
    if (state.step == options.stop_after_step) {
      return absl::AbortedError(absl::StrCat("dqn: stopped after step ", state.step, " (stop_after_step)"));
    }
    features = next;
    if (r.done) {
      state.train_episodes.push_back(Json{{"episode", state.episode},
                                      {"end_step", state.step},
                                      {"reward", state.episode_reward},
                                      {"length", static_cast<int64_t>(state.episode_actions.size())},
                                      {"done_reason", r.info.done_reason}});
      ++state.episode;
      state.episode_actions.clear();
      state.episode_reward = 0;
      ASSIGN_OR_RETURN(envs::Observation obs, env->Reset(EpisodeSeed(episode_base, state.episode)));
      RETURN_IF_ERROR(pipeline->Reset(obs));
      ASSIGN_OR_RETURN(features, pipeline->Features());
    }
    const bool last = state.step == config.total_steps;
    if (state.step % config.eval_period == 0 || last) {
      ASSIGN_OR_RETURN(EvalSummary e, Evaluate(*eval_env, *eval_pipeline, greedy, config.eval_seeds, state.step));
      state.curve.push_back(EvalSummaryJson(e));
    }
    const bool stopping = options.stop != nullptr && options.stop->load() && !last;
    if (state.step % config.checkpoint_period == 0 || last || stopping) {
      const std::string agent_file = absl::StrCat("agent_", state.step, ".pt");
      RETURN_IF_ERROR(agent->Save(dir->CheckpointFile(agent_file)));
      RETURN_IF_ERROR(WriteFileAtomically(dir->CheckpointFile("state.json"), state.ToJson(agent_file).dump()));
      RemoveOtherAgentFiles(*dir, agent_file);
    }
    if (stopping) {
      return absl::CancelledError(absl::StrCat("dqn: stopped on request after step ", state.step,
                                               " with a checkpoint there; started again, the run resumes"));
    }
    if (options.show_progress) {
      const Json& e = state.curve.back();
      progress.Update(state.step, absl::StrFormat("eps %.3f loss %.4g episodes %d eval %.1f@%d", agent->Epsilon(),
                                                  agent->last_loss(), state.episode,
                                                  e.at("mean_reward").get<double>(), e.at("agent_step").get<int>()));
    }
  }
  if (options.show_progress) progress.Finish();

  // One more greedy episode of the final agent on the first evaluation seed,
  // for the strip (the evaluation itself kept no frames).
  std::vector<std::vector<uint8_t>> frames;
  ASSIGN_OR_RETURN(EvalSummary strip_episode,
                   Evaluate(*eval_env, *eval_pipeline, greedy, {config.eval_seeds[0]}, state.step, &frames));
  ASSIGN_OR_RETURN(const std::string png, StripPng(frames, env_config.width, env_config.height, config.strip_frames));
  RETURN_IF_ERROR(MakeDirs(dir->File("samples/evaluation")));
  RETURN_IF_ERROR(WriteFileAtomically(dir->File(kStripFile), png));
  RETURN_IF_ERROR(dir->WriteMetrics(MetricsRows(state.curve, config.dqn.learning_rate)));
  RETURN_IF_ERROR(WriteFileAtomically(dir->File("eval_curve.csv"), CurveCsv(state.curve)));
  RETURN_IF_ERROR(WriteFileAtomically(dir->File("train_episodes.csv"), EpisodesCsv(state.train_episodes)));

  const std::string backbone_hash_end = TensorsHash(backbone.StateTensors());
  if (backbone_hash_end != backbone_hash) {
    return absl::InternalError(absl::StrCat("dqn: the frozen backbone changed during training (", backbone_hash,
                                            " -> ", backbone_hash_end, ")"));
  }
  Json& result = outcome.result;
  result["backbone"] = options.backbone_source;
  result["backbone_kind"] = BackboneKindName(backbone.kind());
  result["backbone_state_hash"] = backbone_hash;
  result["backbone_unchanged"] = true;
  result["config"] = config.resolved;
  result["seeds"] = seeds.derived();
  {
    // The agent's own streams (rl/dqn_agent.cc derives them from "agent").
    SeedTree agent_seeds(seeds.derived().at("agent"));
    for (const char* name : {"replay", "head_init", "exploration"}) {
      result["seeds"][absl::StrCat("agent/", name)] = agent_seeds.Seed(name);
    }
  }
  result["run_seed"] = config.seed;
  result["steps"] = state.step;
  result["updates"] = agent->updates();
  result["train_episodes"] = state.episode;
  result["feature_dim"] = dim;
  result["head_parameters"] = agent->HeadParameterCount();
  result["replay"] = {{"capacity", agent->replay().capacity()},
                      {"size", agent->replay().size()},
                      {"storage", ObsStorageName(config.dqn.replay.storage)},
                      {"memory_bytes", agent->replay().MemoryBytes()}};
  result["final_eval"] = state.curve.back();
  result["mean_eval_reward"] = state.curve.back().at("mean_reward");
  double best = state.curve.front().at("mean_reward").get<double>();
  for (const Json& row : state.curve) best = std::max(best, row.at("mean_reward").get<double>());
  result["best_eval_reward"] = best;
  result["curve"] = state.curve;
  result["strip_episode"] = EvalSummaryJson(strip_episode);
  result["files"] = {{"curve_csv", "eval_curve.csv"}, {"train_episodes_csv", "train_episodes.csv"},
                     {"strip_png", kStripFile}, {"metrics_csv", "metrics.csv"}};
  // What reports/run_dir.h reads from a finished run: the headline numbers.
  result["status"] = "finished";
  Json& metrics = result["metrics"];
  metrics["mean_eval_reward"] = state.curve.back().at("mean_reward");
  metrics["best_eval_reward"] = best;
  metrics["mean_length"] = state.curve.back().at("mean_length");
  metrics["mean_route_completion"] = state.curve.back().at("mean_route_completion");
  for (const auto& term : state.curve.back().at("mean_terms").items()) metrics["reward_" + term.key()] = term.value();
  RETURN_IF_ERROR(WriteFileAtomically(dir->File("result.json"), result.dump(2) + "\n"));
  return outcome;
}

}  // namespace carnet::rl
