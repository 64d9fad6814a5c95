// Kills //rl:train_dqn with SIGKILL at pseudo-random moments of a short run
// (while it starts, trains, evaluates, writes a checkpoint or finishes),
// starts it again after each kill, and checks that the run ends with the
// same files, bitwise, as an uninterrupted one: resume from the last
// checkpoint is exact wherever the kill lands. The moments are drawn from a
// fixed seed, but where they land depends on the machine's speed, which is
// the point: any moment must do.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <torch/types.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/pt_file.h"
#include "core/testing.h"
#include "core/torch_runtime.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"
#include "nlohmann/json.hpp"

namespace carnet {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr char kBinary[] = "rl/train_dqn";

// 600 agent steps, a checkpoint every 30, an evaluation every 200 on two
// 40-step episodes, a replay smaller than the run (it wraps around).
constexpr int64_t kTotalSteps = 600;
constexpr char kConfig[] = R"({
  "seed": 5, "threads": 1, "total_steps": 600, "checkpoint_period": 30, "strip_frames": 4,
  "eval": {"period": 200, "seeds": [11, 12]},
  "env": {"max_steps": 40, "traffic_vehicles": 2},
  "dqn": {"learning_starts": 20, "batch_size": 8, "target_update_period": 20, "exploration_fraction": 0.5},
  "replay": {"capacity": 100}
})";

std::string Read(const std::string& path) { return ReadFile(path).value_or("<missing " + path + ">"); }

// A random CARNet imitation controller as the frozen backbone.
std::string WriteBackbone() {
  SeedTorch(11);
  const models::Architecture arch = *models::LoadArchitecture("ae_64_64");
  models::CarnetOptions options;
  options.num_sensors = 4;
  models::ImitationController controller(models::Carnet(arch, options));
  const std::string path = TestTempDir("backbone.pt");
  EXPECT_TRUE(SaveTensorDict(path, models::ModuleStateDict(*controller)).ok());
  return path;
}

pid_t Spawn(const std::string& out, const std::string& backbone, const std::string& config, const std::string& log) {
  std::vector<std::string> args = {kBinary, "--out=" + out, "--weights=" + backbone, "--backbone=carnet",
                                   "--architecture=ae_64_64", "--config=" + config};
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(kBinary, argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit code once the child has exited, or -1 while it runs.
int Poll(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, WNOHANG) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The step of the run's last checkpoint, -1 before the first.
int64_t CheckpointStep(const std::string& out) {
  auto text = ReadFile(out + "/checkpoints/state.json");
  if (!text.ok()) return -1;
  const Json j = Json::parse(*text, nullptr, false);
  return j.is_object() && j.contains("step") && j["step"].is_number_integer() ? j["step"].get<int64_t>() : -1;
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  return names;
}

TEST(TrainDqnKillTest, KilledAtRandomMomentsItResumesToTheSameFilesBitwise) {
  const std::string backbone = WriteBackbone();
  const std::string config = TestTempDir("dqn_config.json");
  ASSERT_TRUE(WriteFileAtomically(config, kConfig).ok());

  const std::string whole = FreshTestDir("whole") + "/dqn";
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(Wait(Spawn(whole, backbone, config, TestTempDir("whole.log"))), 0) << Read(TestTempDir("whole.log"));
  const double run_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  const std::string killed = FreshTestDir("killed") + "/dqn";
  const std::string log = TestTempDir("killed.log");
  std::mt19937_64 random(20240611);
  constexpr int kKills = 6;
  int kills = 0, exit_code = -1;
  std::vector<int64_t> killed_after;  // the checkpoint step each kill found
  for (int attempt = 0; attempt < kKills + 2 && exit_code < 0; ++attempt) {
    const pid_t pid = Spawn(killed, backbone, config, log);
    if (kills < kKills) {
      double delay_ms = 0;
      if (kills == 0) {
        // Anywhere in the first part of a run: start-up, the step-0
        // evaluation, the first steps and checkpoints.
        delay_ms = std::uniform_real_distribution<double>(0, 0.3 * run_ms)(random);
      } else {
        // After two checkpoints of this process (so the run moves on; the
        // time between them is this machine's checkpoint period now), then
        // anywhere within one and a half periods: in a step, an evaluation,
        // a checkpoint's writes or the final files.
        Clock::time_point at[2];
        for (Clock::time_point& t : at) {
          const int64_t before = CheckpointStep(killed);
          while (Poll(pid) < 0 && CheckpointStep(killed) == before) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          t = Clock::now();
        }
        const double period_ms = std::chrono::duration<double, std::milli>(at[1] - at[0]).count();
        delay_ms = std::uniform_real_distribution<double>(0, 1.5 * period_ms)(random);
      }
      const Clock::time_point until = Clock::now() + std::chrono::microseconds(static_cast<int64_t>(delay_ms * 1000));
      int code = -1;
      while ((code = Poll(pid)) < 0 && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (code < 0) {
        killed_after.push_back(CheckpointStep(killed));
        ::kill(pid, SIGKILL);
        ASSERT_EQ(Wait(pid), 128 + SIGKILL);
        ++kills;
        continue;
      }
      ASSERT_EQ(code, 0) << Read(log);
      exit_code = code;  // it finished before the kill
      break;
    }
    exit_code = Wait(pid);
  }
  ASSERT_EQ(exit_code, 0) << Read(log);
  std::string at;
  for (int64_t s : killed_after) absl::StrAppend(&at, s, " ");
  std::printf("%d kills; the last checkpoint's step at each: %s(uninterrupted run: %.0f ms)\n", kills, at.c_str(),
              run_ms);
  EXPECT_GE(kills, 4) << Read(log);
  // At least one start resumed from a checkpoint of an earlier process.
  EXPECT_TRUE(absl::StrContains(Read(log), "dqn: resuming at step")) << Read(log);
  EXPECT_GT(killed_after.empty() ? -1 : killed_after.back(), 0) << "checkpoint steps at the kills: " << at;

  for (const char* file : {"result.json", "config.json", "eval_curve.csv", "train_episodes.csv", "metrics.csv",
                           "metrics.jsonl", "reference_policies.json", "samples/evaluation/eval_episode.png",
                           "checkpoints/state.json"}) {
    EXPECT_EQ(Read(killed + "/" + file), Read(whole + "/" + file)) << file << "; checkpoints at kills: " << at;
  }
  // Each process that kept work recorded its segment; their steps add up.
  const Json run = Json::parse(Read(killed + "/run.json"));
  const Json& speed = run.at("dqn_speed");
  EXPECT_GE(speed.at("segments").size(), 2u) << speed.dump();
  EXPECT_EQ(speed.at("steps"), kTotalSteps);
  EXPECT_GT(speed.at("agent_steps_per_s").get<double>(), 0);
  EXPECT_GT(run.at("peak_rss_mib").at("dqn").get<double>(), 1.0);
  // No temporaries of the killed writers, one agent file.
  for (const std::string& dir : {killed, killed + "/checkpoints"}) {
    for (const std::string& name : Entries(dir)) EXPECT_FALSE(absl::StrContains(name, ".tmp.")) << dir << "/" << name;
  }
  int agents = 0;
  for (const std::string& name : Entries(killed + "/checkpoints")) agents += absl::StartsWith(name, "agent_") ? 1 : 0;
  EXPECT_EQ(agents, 1);
}

}  // namespace
}  // namespace carnet
