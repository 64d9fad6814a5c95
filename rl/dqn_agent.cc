#include "rl/dqn_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/seeding.h"
#include "core/status_macros.h"

namespace carnet::rl {
namespace {

// in > hidden... > num_actions, ReLU between, no activation on the Q values.
// Initialised as torch.nn.Linear does (uniform +-1/sqrt(fan_in) for weight
// and bias) but from a private generator, so no global RNG is touched.
torch::nn::Sequential MakeHead(int64_t in, const std::vector<int64_t>& hidden, int64_t out, uint64_t seed) {
  torch::nn::Sequential head;
  at::Generator gen = at::detail::createCPUGenerator(seed);
  int64_t width = in;
  std::vector<int64_t> widths = hidden;
  widths.push_back(out);
  for (size_t i = 0; i < widths.size(); ++i) {
    torch::nn::Linear linear(width, widths[i]);
    torch::NoGradGuard no_grad;
    const double bound = 1.0 / std::sqrt(static_cast<double>(width));
    linear->weight.uniform_(-bound, bound, gen);
    linear->bias.uniform_(-bound, bound, gen);
    head->push_back(linear);
    if (i + 1 < widths.size()) head->push_back(torch::nn::ReLU());
    width = widths[i];
  }
  return head;
}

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
  torch::nn::Sequential online{nullptr}, target{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::unique_ptr<PrioritizedReplay> replay;
  std::mt19937_64 exploration;
  std::deque<PendingStep> pending;
  int64_t steps = 0;
  int64_t updates = 0;
  double last_loss = std::numeric_limits<double>::quiet_NaN();

  at::Tensor Features(const at::Tensor& obs) { return backbone->Extract(obs.to(torch::kFloat)); }

  void SyncTarget() {
    torch::NoGradGuard no_grad;
    const auto src = online->parameters();
    auto dst = target->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }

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
  impl->online = MakeHead(impl->backbone->feature_dim(), config.hidden, config.num_actions, seeds.Seed("head_init"));
  impl->target = std::dynamic_pointer_cast<torch::nn::SequentialImpl>(impl->online->clone());
  for (at::Tensor& p : impl->target->parameters()) p.set_requires_grad(false);
  impl->optimizer = std::make_unique<torch::optim::Adam>(impl->online->parameters(),
                                                         torch::optim::AdamOptions(config.learning_rate));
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
  return impl_->online->forward(impl_->Features(obs_batch));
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
  at::Tensor features = m.Features(batch.obs);
  at::Tensor next_features = m.Features(batch.next_obs);
  at::Tensor target_q;
  {
    torch::NoGradGuard no_grad;
    const at::Tensor next_target = m.target->forward(next_features);
    at::Tensor bootstrap;
    if (c.double_q) {
      const at::Tensor best = m.online->forward(next_features).argmax(1, /*keepdim=*/true);
      bootstrap = next_target.gather(1, best).squeeze(1);
    } else {
      bootstrap = std::get<0>(next_target.max(1));
    }
    target_q = batch.rewards + batch.discounts * bootstrap;
  }
  const at::Tensor q = m.online->forward(features).gather(1, batch.actions.unsqueeze(1)).squeeze(1);
  const at::Tensor td = q - target_q;
  const at::Tensor per_sample =
      c.huber ? torch::smooth_l1_loss(q, target_q, at::Reduction::None, /*beta=*/1.0) : 0.5 * td * td;
  const at::Tensor loss = (batch.weights * per_sample).mean();
  m.optimizer->zero_grad();
  loss.backward();
  if (c.grad_clip_norm > 0) torch::nn::utils::clip_grad_norm_(m.online->parameters(), c.grad_clip_norm);
  m.optimizer->step();
  ++m.updates;
  m.last_loss = loss.item<double>();

  const at::Tensor td_abs = td.detach().abs().to(torch::kDouble).contiguous();
  const double* p = td_abs.data_ptr<double>();
  return m.replay->UpdatePriorities(batch.indices, std::vector<double>(p, p + td_abs.numel()));
}

int64_t DqnAgent::steps() const { return impl_->steps; }
int64_t DqnAgent::updates() const { return impl_->updates; }
double DqnAgent::last_loss() const { return impl_->last_loss; }
const DqnConfig& DqnAgent::config() const { return impl_->config; }
PrioritizedReplay& DqnAgent::replay() { return *impl_->replay; }
std::vector<at::Tensor> DqnAgent::OnlineParameters() const { return impl_->online->parameters(); }
std::vector<at::Tensor> DqnAgent::TargetParameters() const { return impl_->target->parameters(); }

int64_t DqnAgent::HeadParameterCount() const {
  int64_t n = 0;
  for (const at::Tensor& p : impl_->online->parameters()) n += p.numel();
  return n;
}

absl::Status DqnAgent::WarmStartHead(const std::vector<at::Tensor>& weights) {
  std::vector<at::Tensor> params = impl_->online->parameters();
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
  torch::serialize::OutputArchive online, target, optimizer, replay;
  m.online->save(online);
  m.target->save(target);
  m.optimizer->save(optimizer);
  m.replay->SaveTo(replay);
  archive.write("online", online);
  archive.write("target", target);
  archive.write("optimizer", optimizer);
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
    torch::serialize::InputArchive online, target, optimizer, replay;
    archive.read("replay", replay);
    // The replay checks its own shape first: a mismatch leaves the agent untouched.
    if (absl::Status s = m.replay->LoadFrom(replay); !s.ok()) {
      return absl::Status(s.code(), absl::StrCat("dqn checkpoint ", path, ": ", s.message()));
    }
    archive.read("online", online);
    archive.read("target", target);
    archive.read("optimizer", optimizer);
    m.online->load(online);
    m.target->load(target);
    m.optimizer->load(optimizer);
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
