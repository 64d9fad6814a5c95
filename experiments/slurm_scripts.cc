#include "experiments/slurm_scripts.h"

#include <cctype>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace carnet::experiments {
namespace {

// A bash variable / job name made of [A-Za-z0-9_].
std::string Identifier(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  }
  return out;
}

enum class Kind { kDataset, kTrain, kDqn, kRender };

std::string Header(const SlurmSubmission& sub, const SlurmOptions& opt, const std::string& job, Kind kind,
                   const std::string& what) {
  const bool array = kind == Kind::kTrain || kind == Kind::kDqn;
  std::vector<std::string> lines = {"#!/bin/bash", absl::StrCat("# ", what),
                                    "# Written by the carnet-bench runner (--launcher=slurm); submit.sh submits it."};
  auto add = [&](const std::string& option) { lines.push_back(absl::StrCat("#SBATCH ", option)); };
  add(absl::StrCat("--job-name=", sub.name, "-", job));
  add(absl::StrCat("--chdir=", sub.bin_dir));
  add(absl::StrCat("--output=", sub.slurm_dir, "/logs/", job, array ? "_%a.log" : ".log"));
  add("--open-mode=append");  // one log per task across requeues
  add(absl::StrCat("--cpus-per-task=", opt.cpus_per_task));
  if (!opt.partition.empty()) add(absl::StrCat("--partition=", opt.partition));
  if (!opt.time.empty()) add(absl::StrCat("--time=", opt.time));
  if (!opt.mem.empty()) add(absl::StrCat("--mem=", opt.mem));
  if (!opt.account.empty()) add(absl::StrCat("--account=", opt.account));
  if (array && !opt.gres.empty()) add(absl::StrCat("--gres=", opt.gres));
  if (kind == Kind::kRender) {
    add("--no-requeue");
  } else {
    add("--requeue");
    add("--kill-on-invalid-dep=yes");  // a failed dependency cancels the job, so render still runs
  }
  if (array) {
    add(absl::StrCat("--signal=B:USR1@", opt.signal_seconds));
    add(absl::StrCat("--array=", ArraySpec(kind == Kind::kTrain ? sub.train : sub.dqn, opt.throttle)));
  }
  for (const std::string& e : opt.extra) add(e);
  lines.push_back("set -u");
  std::vector<std::string> runner = {ShellWord(sub.bin_dir + "/experiments/runner")};
  for (const std::string& a : sub.runner_args) runner.push_back(ShellWord(a));
  lines.push_back(absl::StrCat("runner=(", absl::StrJoin(runner, " "), ")"));
  return absl::StrJoin(lines, "\n") + "\n";
}

// The body of an array task: the runner in the background so that this
// shell can pass Slurm's signals on, then requeue on kRequeueExit.
std::string ArrayBody(const std::string& step) {
  return absl::StrCat(R"(# TERM (preemption, scancel) and USR1 (--signal, before the time limit) go to
# the task, which stops at a step boundary with its checkpoint and exits )",
                      kRequeueExit, R"(.
"${runner[@]}" --task=)", step, R"(:"$SLURM_ARRAY_TASK_ID" &
child=$!
trap 'kill -TERM "$child" 2>/dev/null' TERM USR1
while kill -0 "$child" 2>/dev/null; do wait "$child"; done
wait "$child"
rc=$?
if [ "$rc" -eq )",
                      kRequeueExit, R"( ]; then
  task="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
  # Back into the queue (the task resumes from its checkpoint) when the signal
  # came while the job runs on (--signal, scancel --signal); after scancel or
  # preemption Slurm is ending the job (COMPLETING) and decides itself.
  if scontrol show job "$task" 2>/dev/null | grep -q 'JobState=RUNNING'; then
    echo "requeueing $task"
    scontrol requeue "$task"
  fi
fi
exit "$rc"
)");
}

}  // namespace

std::string ShellWord(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && std::string("_./:=,%@+-").find(c) == std::string::npos) {
      plain = false;
    }
  }
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ResolveGres(const std::string& flag, const std::string& profile) {
  if (flag == "none") return "";
  if (flag.empty()) return profile == "paper" ? "gpu:1" : "";
  return flag;
}

std::string ArraySpec(const std::vector<int>& indices, int throttle) {
  std::vector<std::string> ranges;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    ranges.push_back(j == i ? absl::StrCat(indices[i]) : absl::StrCat(indices[i], "-", indices[j]));
    i = j + 1;
  }
  std::string spec = absl::StrJoin(ranges, ",");
  if (throttle > 0) absl::StrAppend(&spec, "%", throttle);
  return spec;
}

std::vector<SlurmFile> SlurmScripts(const SlurmSubmission& sub, const SlurmOptions& opt) {
  std::vector<SlurmFile> files;
  // submit.sh, built alongside: each job's sbatch line with its dependencies.
  std::vector<std::string> submit = {
      "#!/usr/bin/env bash",
      "# Submits the jobs of this directory with their dependencies, printing",
      "# \"submitted <job> <id>\" for each. Written by the carnet-bench runner; run",
      "# again by hand it submits them again (the jobs skip what has finished).",
      "set -euo pipefail",
      absl::StrCat("cd ", ShellWord(sub.slurm_dir)),
      "mkdir -p logs",
      "submit() {  # submit <job> [sbatch options]: sets the variable <job> to its id",
      "  local job=$1 id",
      "  shift",
      "  id=$(sbatch --parsable \"$@\" \"$job.sbatch\")",
      "  id=${id%%;*}",
      "  printf -v \"$job\" '%s' \"$id\"",
      "  echo \"submitted $job $id\"",
      "}"};
  std::vector<std::string> dataset_jobs;
  for (const std::string& d : sub.datasets) {
    const std::string job = "dataset_" + Identifier(d);
    files.push_back({job + ".sbatch", Header(sub, opt, job, Kind::kDataset, "Builds dataset '" + d + "'.") +
                                          absl::StrCat("exec \"${runner[@]}\" ", ShellWord("--task=dataset:" + d), "\n")});
    submit.push_back(absl::StrCat("submit ", job));
    dataset_jobs.push_back("$" + job);
  }
  std::vector<std::string> all = dataset_jobs;
  if (!sub.train.empty()) {
    files.push_back({"train.sbatch", Header(sub, opt, "train", Kind::kTrain,
                                            "Trains plan run $SLURM_ARRAY_TASK_ID (runs.txt lists them).") +
                                         ArrayBody("train")});
    submit.push_back(dataset_jobs.empty()
                         ? "submit train"
                         : absl::StrCat("submit train --dependency=afterok:", absl::StrJoin(dataset_jobs, ":")));
    all.push_back("$train");
  }
  if (!sub.dqn.empty() && !sub.train.empty()) {
    files.push_back({"dqn.sbatch", Header(sub, opt, "dqn", Kind::kDqn,
                                          "The DQN step of plan run $SLURM_ARRAY_TASK_ID, after its training task.") +
                                       ArrayBody("dqn")});
    submit.push_back("submit dqn --dependency=aftercorr:$train");
    all.push_back("$dqn");
  }
  files.push_back({"render.sbatch", Header(sub, opt, "render", Kind::kRender,
                                           "Renders tables and figures from the finished runs; names the others.") +
                                        "exec \"${runner[@]}\" --task=render\n"});
  submit.push_back(all.empty() ? "submit render"
                               : absl::StrCat("submit render --dependency=afterany:", absl::StrJoin(all, ":")));
  files.push_back({"submit.sh", absl::StrJoin(submit, "\n") + "\n"});
  return files;
}

absl::StatusOr<std::map<std::string, std::string>> ParseSubmitted(const std::string& output) {
  std::map<std::string, std::string> jobs;
  for (absl::string_view line : absl::StrSplit(output, '\n')) {
    std::vector<std::string> words = absl::StrSplit(absl::StripAsciiWhitespace(line), ' ', absl::SkipEmpty());
    if (words.size() == 3 && words[0] == "submitted") jobs[words[1]] = words[2];
  }
  if (jobs.empty()) return absl::InternalError(absl::StrCat("submit.sh printed no \"submitted <job> <id>\" line: ", output));
  return jobs;
}

}  // namespace carnet::experiments
