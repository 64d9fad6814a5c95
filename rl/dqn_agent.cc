#include "rl/dqn_agent.h"

#include <torch/serialize.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "rl/q_head.h"

namespace carnet::rl {
namespace {

std::string Serialize(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

// Pending steps of the current episode not yet turned into n-step transitions.
struct PendingStep {
  at::Tensor obs;
  int64_t action;
  float reward;
};

}  // namespace

absl::Status ValidateDqnConfig(const DqnConfig& c) {
  const auto bad = [](const std::string& field, double value) {
    return absl::InvalidArgumentError(absl::StrCat("dqn config: ", field, " = ", value, " is out of range"));
  };
  if (c.num_actions < 1) return bad("num_actions", c.num_actions);
  if (c.batch_size < 1) return bad("batch_size", c.batch_size);
  if (c.n_step < 1) return bad("n_step", c.n_step);
  if (!(c.gamma >= 0 && c.gamma <= 1)) return bad("gamma", c.gamma);
  if (!(c.learning_rate > 0)) return bad("learning_rate", c.learning_rate);
  if (c.learning_starts < 0) return bad("learning_starts", c.learning_starts);
  if (c.train_period < 1) return bad("train_period", c.train_period);
  if (c.target_update_period < 1) return bad("target_update_period", c.target_update_period);
  if (c.epsilon_decay_steps < 0) return bad("epsilon_decay_steps", c.epsilon_decay_steps);
  for (double e : {c.epsilon_start, c.epsilon_end}) {
    if (!(e >= 0 && e <= 1)) return bad("epsilon", e);
  }
  for (int64_t h : c.hidden) {
    if (h < 1) return bad("hidden", h);
  }
  return absl::OkStatus();
}

struct DqnAgent::Impl {
  DqnConfig config;
  std::shared_ptr<FeatureExtractor> backbone;
  std::vector<int64_t> obs_shape;
  // The online and target heads and the online head's Adam, all flat (rl/q_head.h).
  std::unique_ptr<MlpQHead> online, target;
  std::unique_ptr<FlatAdam> optimizer;
  std::unique_ptr<PrioritizedReplay> replay;
  std::mt19937_64 exploration;
  std::deque<PendingStep> pending;
  int64_t steps = 0;
  int64_t updates = 0;
  double last_loss = std::numeric_limits<double>::quiet_NaN();

  at::Tensor Features(const at::Tensor& obs) { return backbone->Extract(obs.to(torch::kFloat)); }

  void SyncTarget() { target->flat().copy_(online->flat()); }

  // The n-step transition that starts at pending.front(), ending at
  // `next_obs` after pending.size() (<= n) rewards.
  absl::Status EmitFront(const at::Tensor& next_obs, bool terminal) {
    double ret = 0, discount = 1;
    for (const PendingStep& p : pending) {
      ret += discount * p.reward;
      discount *= config.gamma;
    }
    Transition t;
    t.obs = pending.front().obs;
    t.action = pending.front().action;
    t.reward = static_cast<float>(ret);
    t.next_obs = next_obs;
    t.discount = terminal ? 0.f : static_cast<float>(discount);
    pending.pop_front();
    return replay->Add(t);
  }
};

DqnAgent::DqnAgent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DqnAgent::~DqnAgent() = default;

absl::StatusOr<std::unique_ptr<DqnAgent>> DqnAgent::Create(const DqnConfig& config,
                                                            std::shared_ptr<FeatureExtractor> backbone,
                                                            std::vector<int64_t> obs_shape, uint64_t seed) {
  RETURN_IF_ERROR(ValidateDqnConfig(config));
  if (backbone == nullptr || backbone->feature_dim() < 1) {
    return absl::InvalidArgumentError("dqn: the backbone is missing or has no features");
  }
  SeedTree seeds(seed);
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->backbone = std::move(backbone);
  impl->obs_shape = obs_shape;
  ASSIGN_OR_RETURN(impl->replay, PrioritizedReplay::Create(config.replay, std::move(obs_shape), seeds.Seed("replay")));
  const int64_t in = impl->backbone->feature_dim();
  impl->online = std::make_unique<MlpQHead>(in, config.hidden, config.num_actions);
  impl->online->InitLikeTorchLinear(seeds.Seed("head_init"));
  impl->target = std::make_unique<MlpQHead>(in, config.hidden, config.num_actions);
  impl->SyncTarget();
  impl->optimizer = std::make_unique<FlatAdam>(impl->online->num_parameters(), config.learning_rate);
  impl->exploration = seeds.Rng("exploration");
  return std::unique_ptr<DqnAgent>(new DqnAgent(std::move(impl)));
}

double DqnAgent::Epsilon() const {
  const DqnConfig& c = impl_->config;
  const double f = c.epsilon_decay_steps > 0
                       ? std::min(1.0, static_cast<double>(impl_->steps) / c.epsilon_decay_steps)
                       : 1.0;
  return c.epsilon_start + (c.epsilon_end - c.epsilon_start) * f;
}

at::Tensor DqnAgent::QValues(const at::Tensor& obs_batch) {
  torch::NoGradGuard no_grad;
  return impl_->online->Forward(impl_->Features(obs_batch).contiguous());
}

int64_t DqnAgent::Greedy(const at::Tensor& obs) { return QValues(obs.unsqueeze(0)).argmax(1).item<int64_t>(); }

int64_t DqnAgent::Act(const at::Tensor& obs) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (uniform(impl_->exploration) < Epsilon()) {
    std::uniform_int_distribution<int64_t> action(0, impl_->config.num_actions - 1);
    return action(impl_->exploration);
  }
  return Greedy(obs);
}

absl::Status DqnAgent::Observe(const at::Tensor& obs, int64_t action, float reward, const at::Tensor& next_obs,
                               bool terminal, bool episode_end) {
  if (action < 0 || action >= impl_->config.num_actions) {
    return absl::InvalidArgumentError(absl::StrCat("dqn Observe: action ", action, " outside [0, ",
                                                   impl_->config.num_actions, ")"));
  }
  // Stored as given (the replay converts to its storage type); cloned so
  // the caller may reuse its buffers.
  impl_->pending.push_back({obs.clone(), action, reward});
  if (terminal || episode_end) {
    while (!impl_->pending.empty()) RETURN_IF_ERROR(impl_->EmitFront(next_obs, terminal));
  } else if (static_cast<int>(impl_->pending.size()) == impl_->config.n_step) {
    RETURN_IF_ERROR(impl_->EmitFront(next_obs, false));
  }
  ++impl_->steps;
  const DqnConfig& c = impl_->config;
  if (impl_->steps > c.learning_starts && impl_->steps % c.train_period == 0 && impl_->replay->size() > 0) {
    RETURN_IF_ERROR(TrainStep());
  }
  if (impl_->steps > c.learning_starts && impl_->steps % c.target_update_period == 0) impl_->SyncTarget();
  return absl::OkStatus();
}

absl::Status DqnAgent::TrainStep() {
  Impl& m = *impl_;
  const DqnConfig& c = m.config;
  ASSIGN_OR_RETURN(ReplayBatch batch, m.replay->Sample(c.batch_size, m.replay->BetaAt(m.steps)));
  const at::Tensor features = m.Features(batch.obs).contiguous();
  const at::Tensor next_features = m.Features(batch.next_obs).contiguous();
  const at::Tensor next_target = m.target->Forward(next_features);
  const at::Tensor next_online = c.double_q ? m.online->Forward(next_features) : at::Tensor();
  std::vector<at::Tensor> layer_inputs;
  const at::Tensor q = m.online->Forward(features, &layer_inputs);

  // One pass over the batch: the bootstrapped target, the TD error, the
  // importance-weighted loss mean(w * l(td)) and its gradient w * l'(td) / B
  // at the taken action (zero elsewhere).
  const int64_t n = q.size(0), num_actions = q.size(1);
  at::Tensor grad_q = at::zeros_like(q);
  const auto q_at = q.accessor<float, 2>();
  const auto target_at = next_target.accessor<float, 2>();
  const auto actions = batch.actions.accessor<int64_t, 1>();
  const auto rewards = batch.rewards.accessor<float, 1>();
  const auto discounts = batch.discounts.accessor<float, 1>();
  const auto weights = batch.weights.accessor<float, 1>();
  auto grad_at = grad_q.accessor<float, 2>();
  std::vector<double> td_abs(n);
  double loss_sum = 0;
  for (int64_t i = 0; i < n; ++i) {
    // argmax / max take the first of equal values, as torch's do.
    int64_t best = 0;
    if (c.double_q) {
      const auto row = next_online.accessor<float, 2>()[i];
      for (int64_t a = 1; a < num_actions; ++a) best = row[a] > row[best] ? a : best;
    } else {
      for (int64_t a = 1; a < num_actions; ++a) best = target_at[i][a] > target_at[i][best] ? a : best;
    }
    const float bootstrap = discounts[i] * target_at[i][best];
    const float target_q = rewards[i] + bootstrap;
    const float td = q_at[i][actions[i]] - target_q;
    const float abs_td = std::fabs(td);
    // Huber with delta 1 (smooth L1, beta 1), or td^2 / 2.
    const float loss = c.huber ? (abs_td < 1 ? 0.5f * td * td : abs_td - 0.5f) : 0.5f * td * td;
    const float slope = c.huber ? std::clamp(td, -1.f, 1.f) : td;
    loss_sum += static_cast<double>(weights[i] * loss);
    grad_at[i][actions[i]] = weights[i] * slope / static_cast<float>(n);
    td_abs[i] = abs_td;
  }
  m.online->Backward(layer_inputs, grad_q);
  if (c.grad_clip_norm > 0) ClipGradNorm(m.online->grad(), c.grad_clip_norm);
  m.optimizer->Step(m.online->flat(), m.online->grad());
  ++m.updates;
  m.last_loss = loss_sum / static_cast<double>(n);
  return m.replay->UpdatePriorities(batch.indices, td_abs);
}

int64_t DqnAgent::steps() const { return impl_->steps; }
int64_t DqnAgent::updates() const { return impl_->updates; }
double DqnAgent::last_loss() const { return impl_->last_loss; }
const DqnConfig& DqnAgent::config() const { return impl_->config; }
PrioritizedReplay& DqnAgent::replay() { return *impl_->replay; }
std::vector<at::Tensor> DqnAgent::OnlineParameters() const { return impl_->online->Parameters(); }
std::vector<at::Tensor> DqnAgent::TargetParameters() const { return impl_->target->Parameters(); }
int64_t DqnAgent::HeadParameterCount() const { return impl_->online->num_parameters(); }

absl::Status DqnAgent::WarmStartHead(const std::vector<at::Tensor>& weights) {
  const std::vector<at::Tensor>& params = impl_->online->Parameters();
  if (weights.size() != params.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("dqn warm start: ", weights.size(), " tensors for a head of ", params.size()));
  }
  for (size_t i = 0; i < params.size(); ++i) {
    if (weights[i].sizes() != params[i].sizes()) {
      return absl::InvalidArgumentError(absl::StrCat("dqn warm start: tensor ", i, " has shape [",
                                                     absl::StrJoin(weights[i].sizes().vec(), "x"), "], the head wants [",
                                                     absl::StrJoin(params[i].sizes().vec(), "x"), "]"));
    }
  }
  {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < params.size(); ++i) params[i].copy_(weights[i]);
  }
  impl_->SyncTarget();
  return absl::OkStatus();
}

absl::Status DqnAgent::Save(const std::string& path) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive replay;
  m.replay->SaveTo(replay);
  archive.write("online_head", m.online->flat());
  archive.write("target_head", m.target->flat());
  archive.write("adam_exp_avg", m.optimizer->exp_avg());
  archive.write("adam_exp_avg_sq", m.optimizer->exp_avg_sq());
  archive.write("adam_step", c10::IValue(m.optimizer->step()));
  archive.write("replay", replay);
  archive.write("num_actions", c10::IValue(m.config.num_actions));
  archive.write("steps", c10::IValue(m.steps));
  archive.write("updates", c10::IValue(m.updates));
  archive.write("last_loss", c10::IValue(m.last_loss));
  archive.write("exploration", c10::IValue(Serialize(m.exploration)));
  archive.write("pending", c10::IValue(static_cast<int64_t>(m.pending.size())));
  for (size_t i = 0; i < m.pending.size(); ++i) {
    archive.write(absl::StrCat("pending_obs_", i), m.pending[i].obs);
    archive.write(absl::StrCat("pending_action_", i), c10::IValue(m.pending[i].action));
    archive.write(absl::StrCat("pending_reward_", i), c10::IValue(static_cast<double>(m.pending[i].reward)));
  }
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    return absl::InternalError(absl::StrCat("dqn checkpoint ", path, ": ", e.what_without_backtrace()));
  }
  return WriteFileAtomically(path, bytes.str());
}

absl::Status DqnAgent::Load(const std::string& path) {
  Impl& m = *impl_;
  ASSIGN_OR_RETURN(const std::string bytes, ReadFile(path));
  try {
    torch::serialize::InputArchive archive;
    std::istringstream stream(bytes);
    archive.load_from(stream);
    c10::IValue num_actions, steps, updates, last_loss, exploration, pending;
    archive.read("num_actions", num_actions);
    if (num_actions.toInt() != m.config.num_actions) {
      return absl::FailedPreconditionError(absl::StrCat("dqn checkpoint ", path, ": num_actions ",
                                                        num_actions.toInt(), ", this agent has ", m.config.num_actions));
    }
    // The head's flat buffers and the replay are checked before anything is
    // copied: a mismatch leaves the agent untouched.
    at::Tensor online, target, exp_avg, exp_avg_sq;
    if (!archive.try_read("online_head", online)) {
      return absl::FailedPreconditionError(absl::StrCat(
          "dqn checkpoint ", path, ": no \"online_head\" (written before the flat Q head of rl/q_head.h; "
          "train this run again)"));
    }
    archive.read("target_head", target);
    archive.read("adam_exp_avg", exp_avg);
    archive.read("adam_exp_avg_sq", exp_avg_sq);
    for (const auto& [name, t] : {std::pair{"online_head", &online}, std::pair{"target_head", &target},
                                  std::pair{"adam_exp_avg", &exp_avg}, std::pair{"adam_exp_avg_sq", &exp_avg_sq}}) {
      if (t->dim() != 1 || t->numel() != m.online->num_parameters() || t->scalar_type() != at::kFloat) {
        return absl::FailedPreconditionError(absl::StrCat("dqn checkpoint ", path, ": ", name, " has ", t->numel(),
                                                          " values, this agent's head has ",
                                                          m.online->num_parameters(), " float32"));
      }
    }
    c10::IValue adam_step;
    archive.read("adam_step", adam_step);
    torch::serialize::InputArchive replay;
    archive.read("replay", replay);
    if (absl::Status s = m.replay->LoadFrom(replay); !s.ok()) {
      return absl::Status(s.code(), absl::StrCat("dqn checkpoint ", path, ": ", s.message()));
    }
    m.online->flat().copy_(online);
    m.target->flat().copy_(target);
    m.optimizer->exp_avg().copy_(exp_avg);
    m.optimizer->exp_avg_sq().copy_(exp_avg_sq);
    m.optimizer->step() = adam_step.toInt();
    archive.read("steps", steps);
    archive.read("updates", updates);
    archive.read("last_loss", last_loss);
    archive.read("exploration", exploration);
    archive.read("pending", pending);
    m.steps = steps.toInt();
    m.updates = updates.toInt();
    m.last_loss = last_loss.toDouble();
    std::istringstream rng(exploration.toStringRef());
    rng >> m.exploration;
    m.pending.clear();
    for (int64_t i = 0; i < pending.toInt(); ++i) {
      PendingStep p;
      c10::IValue action, reward;
      archive.read(absl::StrCat("pending_obs_", i), p.obs);
      archive.read(absl::StrCat("pending_action_", i), action);
      archive.read(absl::StrCat("pending_reward_", i), reward);
      p.action = action.toInt();
      p.reward = static_cast<float>(reward.toDouble());
      m.pending.push_back(p);
    }
  } catch (const c10::Error& e) {
    return absl::DataLossError(absl::StrCat("dqn checkpoint ", path, ": ", e.what_without_backtrace()));
  }
  return absl::OkStatus();
}

}  // namespace carnet::rl
