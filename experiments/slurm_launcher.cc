#include "experiments/slurm_launcher.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "experiments/runner.h"
#include "experiments/slurm_scripts.h"
#include "reports/published.h"
#include "reports/run_dir.h"
#include "xxhash.h"

namespace carnet::experiments {
namespace {

namespace fs = std::filesystem;

// Active squeue states (everything else is an end state).
const char kActiveStates[] = "PD,R,CG,CF,S,RQ,RH,RF,RS,SI,SO,ST";

}  // namespace

std::vector<std::string> StagedFiles(const std::string& runfiles) {
  std::vector<std::string> files = {"experiments/runner", "train/run",          "rl/train_dqn",
                                    "envs/record",        "data/make_synthetic", reports::kDefaultPublishedPath};
  std::error_code ec;
  for (const char* dir : {"envs/towns", "envs/appearances"}) {
    for (auto it = fs::recursive_directory_iterator(fs::path(runfiles) / dir, ec); !ec && it != fs::end(it);
         it.increment(ec)) {
      if (it->is_regular_file() && it->path().extension() == ".json") {
        files.push_back(it->path().lexically_relative(runfiles).string());  // not fs::relative: it resolves symlinks
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

absl::StatusOr<std::string> StageBinaries(const std::string& runfiles, const std::string& slurm_dir) {
  const std::vector<std::string> files = StagedFiles(runfiles);
  XXH64_state_t* state = XXH64_createState();
  XXH64_reset(state, 0);
  std::map<std::string, std::string> bytes;
  for (const std::string& f : files) {
    auto content = ReadFile(absl::StrCat(runfiles, "/", f));
    if (!content.ok()) {
      XXH64_freeState(state);
      return absl::NotFoundError(absl::StrCat("staging for Slurm: ", runfiles, "/", f, ": ", content.status().message()));
    }
    XXH64_update(state, f.data(), f.size() + 1);  // the name with its NUL, then the bytes
    XXH64_update(state, content->data(), content->size());
    bytes[f] = std::move(*content);
  }
  const std::string hash = absl::StrFormat("%016x", XXH64_digest(state));
  XXH64_freeState(state);
  const std::string bin = absl::StrCat(slurm_dir, "/bin/", hash);
  if (fs::exists(bin)) return bin;
  // Written beside it, then renamed: a bin directory is complete or absent.
  const std::string building = absl::StrCat(bin, ".staging.", getpid());
  for (const auto& [f, content] : bytes) {
    const fs::path to = fs::path(building) / f;
    RETURN_IF_ERROR(MakeDirs(to.parent_path().string()));
    RETURN_IF_ERROR(WriteFileAtomically(to.string(), content));
    std::error_code ec;
    fs::permissions(to, fs::status(fs::path(runfiles) / f).permissions(), ec);
    if (ec) return absl::InternalError(absl::StrCat("cannot set the mode of ", to.string(), ": ", ec.message()));
  }
  std::error_code ec;
  fs::rename(building, bin, ec);
  if (ec && !fs::exists(bin)) {
    return absl::InternalError(absl::StrCat("cannot rename ", building, " to ", bin, ": ", ec.message()));
  }
  fs::remove_all(building, ec);  // another runner staged the same build first
  return bin;
}

absl::StatusOr<std::string> Shell(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return absl::InternalError(absl::StrCat("cannot run: ", command));
  std::string out;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  if (status != 0) {
    return absl::UnavailableError(absl::StrCat(
        command, " failed (", WIFEXITED(status) ? absl::StrCat("exit ", WEXITSTATUS(status)) : "killed", ")",
        out.empty() ? "" : ": ", absl::StripTrailingAsciiWhitespace(out)));
  }
  return out;
}

absl::StatusOr<int> PartitionNodes(const std::string& partition) {
  const std::string which = partition.empty() ? "" : absl::StrCat(" -p ", ShellWord(partition));
  ASSIGN_OR_RETURN(std::string out, Shell(absl::StrCat("sinfo -h", which, " -o '%P %D' 2>&1")));
  int nodes = 0;
  bool found = false;
  for (absl::string_view line : absl::StrSplit(out, '\n', absl::SkipWhitespace())) {
    std::vector<std::string> words = absl::StrSplit(line, ' ', absl::SkipEmpty());
    if (words.size() != 2) continue;
    // Without -p, the default partition is the one marked '*'.
    if (partition.empty() && !absl::EndsWith(words[0], "*")) continue;
    int n = 0;
    if (absl::SimpleAtoi(words[1], &n)) nodes += n, found = true;
  }
  if (!found) {
    return absl::NotFoundError(absl::StrCat("sinfo lists no ", partition.empty() ? "default partition" : "partition ",
                                            partition, ": ", out));
  }
  return nodes;
}

absl::Status CheckSharedPaths(const std::vector<std::pair<std::string, std::string>>& paths, int nodes) {
  if (nodes <= 1) return absl::OkStatus();
  for (const auto& [flag, path] : paths) {
    for (const char* local : {"/tmp", "/var/tmp", "/dev/shm"}) {
      if (path == local || absl::StartsWith(path, absl::StrCat(local, "/"))) {
        return absl::FailedPreconditionError(absl::StrCat(
            flag, "=", path, " is under ", local, ", which each of the partition's ", nodes,
            " nodes has for itself: the jobs would not see it. Use a directory on the shared filesystem."));
      }
    }
  }
  return absl::OkStatus();
}

std::map<std::string, std::string> ParseQueue(const std::string& squeue_output) {
  std::map<std::string, std::string> states;
  for (absl::string_view line : absl::StrSplit(squeue_output, '\n', absl::SkipWhitespace())) {
    std::vector<std::string> words = absl::StrSplit(line, ' ', absl::SkipEmpty());
    if (words.size() >= 2) states[words[0]] = words[1];
  }
  return states;
}

absl::StatusOr<std::map<std::string, std::string>> QueueStates() {
  ASSIGN_OR_RETURN(std::string out, Shell(absl::StrCat("squeue -h -r -t ", kActiveStates, " -o '%i %T' 2>&1")));
  return ParseQueue(out);
}

absl::Status WaitForJobs(const std::vector<std::string>& job_ids, int poll_seconds) {
  while (true) {
    ASSIGN_OR_RETURN(auto queue, QueueStates());
    int left = 0;
    for (const auto& entry : queue) {
      for (const std::string& id : job_ids) {
        if (entry.first == id || absl::StartsWith(entry.first, id + "_")) ++left;
      }
    }
    if (left == 0) return absl::OkStatus();
    std::fprintf(stderr, "waiting for %d Slurm job(s) or task(s)\n", left);
    sleep(static_cast<unsigned>(std::max(1, poll_seconds)));
  }
}

absl::Status WriteSlurmRecord(const std::string& slurm_dir, const SlurmRecord& record) {
  const Json j{{"jobs", record.jobs}, {"train", record.train}, {"dqn", record.dqn}};
  return WriteFileAtomically(slurm_dir + "/jobs.json", j.dump(2) + "\n");
}

absl::StatusOr<SlurmRecord> ReadSlurmRecord(const std::string& slurm_dir) {
  const std::string path = slurm_dir + "/jobs.json";
  if (!fs::exists(path)) return absl::NotFoundError(absl::StrCat(path, ": nothing submitted"));
  ASSIGN_OR_RETURN(Json j, reports::ReadJsonFile(path));
  SlurmRecord r;
  try {
    r.jobs = j.at("jobs").get<std::map<std::string, std::string>>();
    r.train = j.at("train").get<std::vector<int>>();
    r.dqn = j.at("dqn").get<std::vector<int>>();
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": ", e.what()));
  }
  return r;
}

std::string ScontrolState(const std::string& job) {
  auto out = Shell(absl::StrCat("scontrol show job -o ", ShellWord(job), " 2>/dev/null"));
  if (!out.ok()) return "";
  std::string state, exit_code;
  for (absl::string_view word : absl::StrSplit(*out, absl::ByAnyChar(" \n"), absl::SkipEmpty())) {
    if (absl::StartsWith(word, "JobState=")) state = std::string(word.substr(9));
    if (absl::StartsWith(word, "ExitCode=")) exit_code = std::string(word.substr(9));
  }
  return exit_code.empty() ? state : absl::StrCat(state, " exit ", exit_code);
}

std::string StatusTable(const Plan& plan, const std::string& out_dir, const SlurmRecord* record,
                        const std::map<std::string, std::string>& queue,
                        const std::map<std::string, std::string>& task_states, int* unfinished) {
  std::string table = absl::StrFormat("%-4s %-22s %-3s %-28s %s\n", "run", "variant", "rep", "state", "directory");
  *unfinished = 0;
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const PlannedRun& run = plan.runs[i];
    const RunState local = StateOf(out_dir, run);
    std::string state = RunStateName(local);
    if (local != RunState::kFinished) ++*unfinished;
    if (local != RunState::kFinished && record != nullptr) {
      const int index = static_cast<int>(i);
      // The run's array tasks: training, then its DQN step (rl_reward).
      std::vector<std::pair<std::string, std::string>> tasks;  // (step, "<job>_<index>")
      for (const char* step : {"train", "dqn"}) {
        const std::vector<int>& in = std::string(step) == "dqn" ? record->dqn : record->train;
        auto job = record->jobs.find(step);
        if (job != record->jobs.end() && std::find(in.begin(), in.end(), index) != in.end()) {
          tasks.emplace_back(step, absl::StrCat(job->second, "_", index));
        }
      }
      const bool submitted = !tasks.empty();
      bool queued = false;
      for (const auto& [step, task] : tasks) {
        auto q = queue.find(task);
        if (q == queue.end()) continue;
        const bool running = q->second == "RUNNING" || q->second == "COMPLETING";
        state = absl::StrCat(running ? "running" : "pending", " (", step, " ", task, ")");
        queued = true;
        break;
      }
      if (submitted && !queued) {
        state = "failed (";
        for (const auto& [step, task] : tasks) {
          auto final_state = task_states.find(task);
          absl::StrAppend(&state, state.size() > 8 ? "; " : "", step, " ", task,
                          final_state != task_states.end() && !final_state->second.empty()
                              ? absl::StrCat(" ", final_state->second)
                              : "");
        }
        state += ")";
      }
      if (!submitted) state = absl::StrCat(state, " (not submitted)");
    }
    table += absl::StrFormat("%-4d %-22s %-3d %-28s %s\n", i, run.variant, run.repeat, state, run.dir);
  }
  return table;
}

}  // namespace carnet::experiments
