#include "rl/dqn_training.h"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <torch/types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "core/torch_runtime.h"
#include "envs/vehicle.h"
#include "rl/dqn_run_files.h"
#include "rl/evaluation.h"
#include "rl/observation_pipeline.h"
#include "rl/reference_policies.h"
#include "train/run_dir.h"

namespace carnet::rl {
namespace {

// The training episode k's env seed: one logged base stream, so the seed
// log does not grow with the run.
uint64_t EpisodeSeed(uint64_t base, int64_t episode) { return DeriveSeed(base, absl::StrCat("episode_", episode)); }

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
  // state.json's text; a damaged file (cut, emptied, a value of another
  // type) is DATA_LOSS naming `path`, never an exception.
  static absl::StatusOr<LoopState> Parse(const std::string& text, const std::string& path, std::string* agent_file) {
    const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return absl::DataLossError(absl::StrCat(path, ": damaged: not a JSON object"));
    const JsonFields f(j, path);
    LoopState s;
    absl::Status read = f.Check({"step", "episode", "episode_actions", "episode_reward", "curve", "train_episodes",
                                 "agent_file"});
    for (absl::Status field : {f.Read("step", &s.step, true), f.Read("episode", &s.episode, true),
                               f.Read("episode_actions", &s.episode_actions, true),
                               f.Read("episode_reward", &s.episode_reward, true), f.Read("curve", &s.curve, true),
                               f.Read("train_episodes", &s.train_episodes, true), f.Read("agent_file", agent_file, true)}) {
      read.Update(field);
    }
    if (!read.ok()) return absl::DataLossError(absl::StrCat("damaged DQN state: ", read.message()));
    if (s.step < 0 || s.episode < 0) return absl::DataLossError(absl::StrCat(path, ": damaged: negative step or episode"));
    return s;
  }
};

// User + system CPU time of this process, in seconds.
double CpuSeconds() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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

// One DQN run in its directory, in the order TrainDqn goes through it:
// Setup (seeds, envs, pipelines, agent), Restore (state.json and the agent,
// the current episode replayed), Train (the agent steps with evaluations
// and checkpoints), Finish (the strip, the CSVs, result.json).
class DqnRun {
 public:
  DqnRun(const DqnTrainingConfig& config, DrivingBackbone& backbone, const DqnTrainingOptions& options,
         train::RunDirectory& dir)
      : config_(config), backbone_(backbone), options_(options), dir_(dir), seeds_(config.seed) {}

  absl::Status Setup();
  // Returns the step it resumed at, -1 when it starts from scratch.
  absl::StatusOr<int64_t> Restore();
  absl::Status Train();
  absl::StatusOr<Json> Finish();
  // run.json "dqn_speed" as last recorded.
  const Json& speed() const { return speed_; }

 private:
  absl::Status Checkpoint();
  absl::StatusOr<EvalSummary> TimedEvaluate(int64_t agent_step);
  // This process's segment of run.json "dqn_speed" (the clock never enters
  // the result, which must be bitwise the same after a resume).
  absl::Status RecordSpeed();
  Json Result(const EvalSummary& strip_episode) const;

  const DqnTrainingConfig& config_;
  DrivingBackbone& backbone_;
  const DqnTrainingOptions& options_;
  train::RunDirectory& dir_;
  SeedTree seeds_;
  uint64_t episode_base_ = 0;
  envs::EnvConfig env_config_;
  std::unique_ptr<envs::DrivingEnv> env_, eval_env_;  // the evaluation env never disturbs training episodes
  std::unique_ptr<ObservationPipeline> pipeline_, eval_pipeline_;
  std::unique_ptr<DqnAgent> agent_;
  Policy greedy_;
  std::string backbone_hash_;
  LoopState state_;
  using Clock = std::chrono::steady_clock;
  Clock::time_point started_ = Clock::now();
  double started_cpu_ = CpuSeconds();
  int64_t first_step_ = 0;     // where this process started
  double eval_seconds_ = 0;    // this process's evaluations
  int64_t evaluations_ = 0;
  bool segment_recorded_ = false;
  Json speed_;
};

absl::StatusOr<EvalSummary> DqnRun::TimedEvaluate(int64_t agent_step) {
  const Clock::time_point t0 = Clock::now();
  auto e = Evaluate(*eval_env_, *eval_pipeline_, greedy_, config_.eval_seeds, agent_step);
  eval_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
  ++evaluations_;
  return e;
}

double Rounded(double v) { return std::round(v * 100) / 100; }

absl::Status DqnRun::RecordSpeed() {
  const std::string file = dir_.File("run.json");
  ASSIGN_OR_RETURN(const std::string text, ReadFile(file));
  Json record = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!record.is_object()) return absl::DataLossError(absl::StrCat(file, ": damaged: not a JSON object"));
  const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  const int64_t steps = state_.step - first_step_;
  Json segment = {{"from_step", first_step_},
                  {"to_step", state_.step},
                  {"seconds", Rounded(seconds)},
                  {"cpu_seconds", Rounded(CpuSeconds() - started_cpu_)},
                  {"eval_seconds", Rounded(eval_seconds_)},
                  {"evaluations", evaluations_},
                  {"agent_steps_per_s", seconds > 0 ? Rounded(steps / seconds) : 0.0}};
  Json& speed = record["dqn_speed"];
  if (!speed.is_object() || !speed["segments"].is_array()) speed = {{"segments", Json::array()}};
  Json& segments = speed["segments"];
  if (segment_recorded_ && !segments.empty()) {
    segments.back() = segment;
  } else {
    // The process before was killed after recording a checkpoint it did not
    // finish writing: its segment ends where this one starts (its time then
    // includes the steps redone here).
    if (!segments.empty() && segments.back().is_object()) {
      Json& last = segments.back();
      const double s = last.value("seconds", 0.0);
      last["to_step"] = std::max(first_step_, last.value("from_step", int64_t{0}));
      last["agent_steps_per_s"] =
          s > 0 ? Rounded((last["to_step"].get<int64_t>() - last.value("from_step", int64_t{0})) / s) : 0.0;
    }
    segments.push_back(segment);
  }
  segment_recorded_ = true;
  // Over every process that kept its work (what a killed one did after its
  // last checkpoint is redone, and counted once).
  double total_seconds = 0, total_eval = 0, total_cpu = 0;
  int64_t total_steps = 0;
  for (const Json& s : segments) {
    total_seconds += s.value("seconds", 0.0);
    total_cpu += s.value("cpu_seconds", 0.0);
    total_eval += s.value("eval_seconds", 0.0);
    total_steps += s.value("to_step", int64_t{0}) - s.value("from_step", int64_t{0});
  }
  speed["steps"] = total_steps;
  speed["seconds"] = Rounded(total_seconds);
  speed["eval_seconds"] = Rounded(total_eval);
  // Wall time counts a machine shared with other jobs; CPU time less so.
  speed["cpu_seconds"] = Rounded(total_cpu);
  speed["agent_steps_per_s"] = total_seconds > 0 ? Rounded(total_steps / total_seconds) : 0.0;
  speed_ = speed;
  return WriteFileAtomically(file, record.dump(2) + "\n");
}

absl::Status DqnRun::Setup() {
  SeedTorch(seeds_.Seed("torch"));  // nothing draws from it today; fixed anyway
  episode_base_ = seeds_.Seed("train_episodes");
  env_config_ = config_.env;
  if (env_config_.width == 0) env_config_.width = env_config_.height = backbone_.input_size();
  ASSIGN_OR_RETURN(env_, envs::DrivingEnv::Create(env_config_));
  ASSIGN_OR_RETURN(eval_env_, envs::DrivingEnv::Create(env_config_));
  ASSIGN_OR_RETURN(pipeline_, ObservationPipeline::Create(*env_, &backbone_, config_.window));
  ASSIGN_OR_RETURN(eval_pipeline_, ObservationPipeline::Create(*eval_env_, &backbone_, config_.window));
  const int64_t dim = backbone_.feature_dim();
  ASSIGN_OR_RETURN(agent_, DqnAgent::Create(config_.dqn, MakeIdentityExtractor(dim), {dim}, seeds_.Seed("agent")));
  if (config_.warm_start) {
    if (backbone_.imitation_head().empty()) {
      return absl::InvalidArgumentError(
          "warm_start: the backbone's weights hold no imitation head (use an imitation stage)");
    }
    RETURN_IF_ERROR(agent_->WarmStartHead(backbone_.imitation_head()));
  }
  greedy_ = [this](const at::Tensor& f) { return agent_->Greedy(f); };
  backbone_hash_ = TensorsHash(backbone_.StateTensors());
  std::fprintf(stderr, "dqn: %s backbone, %lld features, head %lld parameters; %s\n",
               BackboneKindName(backbone_.kind()).c_str(), static_cast<long long>(dim),
               static_cast<long long>(agent_->HeadParameterCount()), agent_->replay().Describe().c_str());
  return absl::OkStatus();
}

absl::StatusOr<int64_t> DqnRun::Restore() {
  int64_t resumed_at = -1;
  const std::string state_path = dir_.CheckpointFile("state.json");
  if (auto saved = ReadFile(state_path); saved.ok()) {
    std::string agent_file;
    ASSIGN_OR_RETURN(state_, LoopState::Parse(*saved, state_path, &agent_file));
    RETURN_IF_ERROR(agent_->Load(dir_.CheckpointFile(agent_file)));
    resumed_at = state_.step;
    std::fprintf(stderr, "dqn: resuming at step %lld (replaying %zu actions of episode %lld)\n",
                 static_cast<long long>(state_.step), state_.episode_actions.size(),
                 static_cast<long long>(state_.episode));
  }
  // The current episode, brought to where the state says (replaying the
  // actions through the deterministic simulator).
  ASSIGN_OR_RETURN(envs::Observation first, env_->Reset(EpisodeSeed(episode_base_, state_.episode)));
  RETURN_IF_ERROR(pipeline_->Reset(first));
  for (int a : state_.episode_actions) {
    ASSIGN_OR_RETURN(envs::StepResult r, env_->Step(envs::ActionToControls(a)));
    if (r.done) return absl::DataLossError("dqn resume: the replayed episode ended early (simulator not deterministic?)");
    RETURN_IF_ERROR(pipeline_->Push(a, r.observation));
  }
  if (state_.step == 0 && state_.curve.empty()) {
    ASSIGN_OR_RETURN(EvalSummary e, TimedEvaluate(0));
    state_.curve.push_back(EvalSummaryJson(e));
  }
  first_step_ = state_.step;
  return resumed_at;
}

absl::Status DqnRun::Checkpoint() {
  const std::string agent_file = absl::StrCat("agent_", state_.step, ".pt");
  RETURN_IF_ERROR(agent_->Save(dir_.CheckpointFile(agent_file)));
  // Timed before state.json names the step: a kill between the two writes
  // leaves a segment the next process trims to where it resumes.
  RETURN_IF_ERROR(RecordSpeed());
  RETURN_IF_ERROR(WriteFileAtomically(dir_.CheckpointFile("state.json"), state_.ToJson(agent_file).dump()));
  RemoveOtherAgentFiles(dir_, agent_file);
  return absl::OkStatus();
}

absl::Status DqnRun::Train() {
  Progress progress("dqn", config_.total_steps, "step");
  ASSIGN_OR_RETURN(at::Tensor features, pipeline_->Features());
  while (state_.step < config_.total_steps) {
    const int64_t action = agent_->Act(features);
    ASSIGN_OR_RETURN(envs::StepResult r, env_->Step(envs::ActionToControls(static_cast<int>(action))));
    RETURN_IF_ERROR(pipeline_->Push(static_cast<int>(action), r.observation));
    ASSIGN_OR_RETURN(at::Tensor next, pipeline_->Features());
    // A step limit truncates (the value still bootstraps); the other ends are terminal.
    const bool terminal = r.done && r.info.done_reason != "step_limit";
    RETURN_IF_ERROR(agent_->Observe(features, action, static_cast<float>(r.reward), next, terminal, r.done));
    ++state_.step;
    state_.episode_actions.push_back(static_cast<int>(action));
    state_.episode_reward += r.reward;
    if (state_.step == options_.stop_after_step) {
      return absl::AbortedError(absl::StrCat("dqn: stopped after step ", state_.step, " (stop_after_step)"));
    }
    features = next;
    if (r.done) {
      state_.train_episodes.push_back(Json{{"episode", state_.episode},
                                       {"end_step", state_.step},
                                       {"reward", state_.episode_reward},
                                       {"length", static_cast<int64_t>(state_.episode_actions.size())},
                                       {"done_reason", r.info.done_reason}});
      ++state_.episode;
      state_.episode_actions.clear();
      state_.episode_reward = 0;
      ASSIGN_OR_RETURN(envs::Observation obs, env_->Reset(EpisodeSeed(episode_base_, state_.episode)));
      RETURN_IF_ERROR(pipeline_->Reset(obs));
      ASSIGN_OR_RETURN(features, pipeline_->Features());
    }
    const bool last = state_.step == config_.total_steps;
    if (state_.step % config_.eval_period == 0 || last) {
      ASSIGN_OR_RETURN(EvalSummary e, TimedEvaluate(state_.step));
      state_.curve.push_back(EvalSummaryJson(e));
    }
    const bool stopping = options_.stop != nullptr && options_.stop->load() && !last;
    if (state_.step % config_.checkpoint_period == 0 || last || stopping) RETURN_IF_ERROR(Checkpoint());
    if (stopping) {
      return absl::CancelledError(absl::StrCat("dqn: stopped on request after step ", state_.step,
                                               " with a checkpoint there; started again, the run resumes"));
    }
    if (options_.show_progress) {
      const Json& e = state_.curve.back();
      progress.Update(state_.step, absl::StrFormat("eps %.3f loss %.4g episodes %d eval %.1f@%d", agent_->Epsilon(),
                                                   agent_->last_loss(), state_.episode,
                                                   e.at("mean_reward").get<double>(), e.at("agent_step").get<int>()));
    }
  }
  if (options_.show_progress) progress.Finish();
  return absl::OkStatus();
}

absl::StatusOr<Json> DqnRun::Finish() {
  // One more greedy episode of the final agent on the first evaluation seed,
  // for the strip (the evaluation itself kept no frames).
  std::vector<std::vector<uint8_t>> frames;
  ASSIGN_OR_RETURN(EvalSummary strip_episode,
                   Evaluate(*eval_env_, *eval_pipeline_, greedy_, {config_.eval_seeds[0]}, state_.step, &frames));
  ASSIGN_OR_RETURN(const std::string png, StripPng(frames, env_config_.width, env_config_.height, config_.strip_frames));
  RETURN_IF_ERROR(MakeDirs(dir_.File("samples/evaluation")));
  RETURN_IF_ERROR(WriteFileAtomically(dir_.File(kEvalStripFile), png));
  RETURN_IF_ERROR(dir_.WriteMetrics(MetricsRows(state_.curve, config_.dqn.learning_rate)));
  RETURN_IF_ERROR(WriteFileAtomically(dir_.File("eval_curve.csv"), CurveCsv(state_.curve)));
  RETURN_IF_ERROR(WriteFileAtomically(dir_.File("train_episodes.csv"), EpisodesCsv(state_.train_episodes)));
  // The reference drivers on the same env and evaluation episodes; the random
  // one on its own stream of the run seed.
  ASSIGN_OR_RETURN(const Json references,
                   EvaluateReferencePolicies(env_config_, config_.eval_seeds, seeds_.Seed("reference/random")));
  RETURN_IF_ERROR(WriteFileAtomically(dir_.File(kReferencePoliciesFile), references.dump(2) + "\n"));

  const std::string backbone_hash_end = TensorsHash(backbone_.StateTensors());
  if (backbone_hash_end != backbone_hash_) {
    return absl::InternalError(absl::StrCat("dqn: the frozen backbone changed during training (", backbone_hash_,
                                            " -> ", backbone_hash_end, ")"));
  }
  const Json result = Result(strip_episode);
  RETURN_IF_ERROR(RecordSpeed());
  RETURN_IF_ERROR(dir_.WriteResult(result));
  return result;
}

Json DqnRun::Result(const EvalSummary& strip_episode) const {
  Json result;
  result["backbone"] = options_.backbone_source;
  result["backbone_kind"] = BackboneKindName(backbone_.kind());
  result["backbone_state_hash"] = backbone_hash_;
  result["backbone_unchanged"] = true;
  result["config"] = config_.resolved;
  result["seeds"] = seeds_.derived();
  {
    // The agent's own streams (rl/dqn_agent.cc derives them from "agent").
    SeedTree agent_seeds(seeds_.derived().at("agent"));
    for (const char* name : {"replay", "head_init", "exploration"}) {
      result["seeds"][absl::StrCat("agent/", name)] = agent_seeds.Seed(name);
    }
  }
  result["run_seed"] = config_.seed;
  result["steps"] = state_.step;
  result["updates"] = agent_->updates();
  result["train_episodes"] = state_.episode;
  result["feature_dim"] = backbone_.feature_dim();
  result["head_parameters"] = agent_->HeadParameterCount();
  result["replay"] = {{"capacity", agent_->replay().capacity()},
                      {"size", agent_->replay().size()},
                      {"storage", ObsStorageName(config_.dqn.replay.storage)},
                      {"memory_bytes", agent_->replay().MemoryBytes()}};
  const Json& final_eval = state_.curve.back();
  result["final_eval"] = final_eval;
  result["mean_eval_reward"] = final_eval.at("mean_reward");
  double best = state_.curve.front().at("mean_reward").get<double>();
  for (const Json& row : state_.curve) best = std::max(best, row.at("mean_reward").get<double>());
  result["best_eval_reward"] = best;
  result["curve"] = state_.curve;
  result["strip_episode"] = EvalSummaryJson(strip_episode);
  result["files"] = {{"curve_csv", "eval_curve.csv"}, {"train_episodes_csv", "train_episodes.csv"},
                     {"strip_png", kEvalStripFile}, {"metrics_csv", "metrics.csv"},
                     {"reference_policies", kReferencePoliciesFile}};
  // What reports/run_dir.h reads from a finished run: the headline numbers.
  result["status"] = "finished";
  result["metrics"] = EvalMetrics(final_eval);
  result["metrics"]["best_eval_reward"] = best;
  return result;
}

}  // namespace

absl::StatusOr<DqnTrainingOutcome> TrainDqn(const DqnTrainingConfig& config, DrivingBackbone& backbone,
                                            const DqnTrainingOptions& options) {
  // config.json names the run: its config and where the backbone came from.
  const Json config_record = {{"config", config.resolved}, {"backbone", options.backbone_source}};
  const train::RunIdentity identity{"config.json", config_record.dump(2) + "\n"};
  DqnTrainingOutcome outcome;
  ASSIGN_OR_RETURN(std::optional<Json> finished, train::ReadFinishedResult(options.out_dir, identity));
  if (finished.has_value()) {
    outcome.already_finished = true;
    outcome.result = std::move(*finished);
    return outcome;
  }
  ASSIGN_OR_RETURN(auto dir, train::RunDirectory::Start(options.out_dir, identity));
  SetTorchThreads(config.threads);
  RETURN_IF_ERROR(dir->WriteRunRecord(Json{{"seed", config.seed}, {"threads", config.threads}}));
  DqnRun run(config, backbone, options, *dir);
  RETURN_IF_ERROR(run.Setup());
  ASSIGN_OR_RETURN(outcome.resumed_at_step, run.Restore());
  RETURN_IF_ERROR(run.Train());
  RETURN_IF_ERROR(dir->RecordPeakRss("dqn"));  // the replay buffer is full by now
  ASSIGN_OR_RETURN(outcome.result, run.Finish());
  outcome.speed = run.speed();
  const Json& s = outcome.speed;
  std::fprintf(stderr, "dqn: %lld agent steps in %.1f s (%.1f agent steps/s, evaluations %.1f s), over %zu process(es)\n",
               static_cast<long long>(s.at("steps").get<int64_t>()), s.at("seconds").get<double>(),
               s.at("agent_steps_per_s").get<double>(), s.at("eval_seconds").get<double>(), s.at("segments").size());
  return outcome;
}

}  // namespace carnet::rl
