// The one experiment runner: plans an experiment spec (experiments/specs/),
// builds or reuses its datasets, trains what has not finished (--jobs at a
// time), then renders its tables and figures. Started through the thin
// targets, e.g.
//   bazel run //experiments:imitation_sim -- --profile=smoke
// Output: --out (default <workspace>/reports/runs/<experiment>/<profile>);
// datasets: --data_root (default <workspace>/reports/runs/datasets), shared
// between experiments by recipe hash.
//
// --launcher=slurm plans the same way, then submits the unfinished work to
// Slurm instead (experiments/slurm_scripts.h: dataset jobs, a training array,
// the DQN array, a render job) with scripts under <out>/slurm/; --wait waits
// for them, --status prints each run's state. The jobs run this binary again,
// staged, with --task.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/flag_checks.h"
#include "experiments/planner.h"
#include "experiments/runner.h"
#include "experiments/slurm_launcher.h"
#include "experiments/slurm_scripts.h"
#include "reports/published.h"
#include "core/build_stamp.h"
#include "reports/render.h"

ABSL_FLAG(std::string, experiment, "", "experiment name: experiments/specs/<name>.json");
ABSL_FLAG(std::string, spec, "", "an experiment spec file instead of --experiment");
ABSL_FLAG(std::string, profile, "smoke", "smoke (CI, minutes), cpu (hours, this machine) or paper (full scale)");
ABSL_FLAG(std::string, out, "", "output directory (default <workspace>/reports/runs/<experiment>/<profile>)");
ABSL_FLAG(int, seeds, 0, "number of seeded repeats (default: the profile's, else 5)");
ABSL_FLAG(int, jobs, 1, "training runs at a time (with --launcher=slurm: the array's throttle %N)");
ABSL_FLAG(std::string, dataset, "", "a dataset directory replacing the experiment's external dataset (e.g. Udacity)");
ABSL_FLAG(std::string, data_root, "", "where recipe datasets are kept (default <workspace>/reports/runs/datasets)");
ABSL_FLAG(bool, resplit, false,
          "each run seed splits each recording its own way (the protocol before the paper's: one split per "
          "recording, the run seeds varying initialisation, order and noise only)");
ABSL_FLAG(bool, plan_only, false, "print the plan (runs and their state, distinct stages) and stop");
ABSL_FLAG(bool, suite, false,
          "every experiment as one graph: shared stages trained once, one progress line, "
          "<out>/<experiment>/ and <out>/CLAIMS.md (default out: reports/runs/suite/<profile>)");
ABSL_FLAG(std::string, suite_specs, "", "--suite: the directory of experiment specs (default: the shipped ones)");
ABSL_FLAG(std::vector<std::string>, suite_experiments, {},
          "--suite: the experiments (default: every <name>.json of the specs directory)");
ABSL_FLAG(bool, no_reuse, false,
          "train every stage of every run in its run directory instead of sharing stages through <data_root>/stages");
ABSL_FLAG(bool, render, true, "render tables and figures at the end");
ABSL_FLAG(std::string, launcher, "local", "local (child processes, --jobs at a time) or slurm (sbatch jobs)");
ABSL_FLAG(bool, wait, false, "slurm: wait until the submitted jobs have ended, then print the status");
ABSL_FLAG(bool, status, false, "print each run's state (finished / running / pending / failed / new) and stop");
ABSL_FLAG(std::string, slurm_partition, "", "slurm: partition (default: the cluster's default)");
ABSL_FLAG(std::string, slurm_time, "", "slurm: --time of each job (default: the partition's limit)");
ABSL_FLAG(int, slurm_cpus_per_task, 1, "slurm: --cpus-per-task of each job");
ABSL_FLAG(std::string, slurm_mem, "", "slurm: --mem of each job (default: none asked)");
ABSL_FLAG(std::string, slurm_gres, "",
          "slurm: --gres of training and DQN jobs (default: gpu:1 at the paper profile, else none; 'none': none)");
ABSL_FLAG(std::string, slurm_account, "", "slurm: --account (default: the user's)");
ABSL_FLAG(std::string, slurm_extra, "", "slurm: further sbatch options, space-separated, e.g. '--qos=long'");
ABSL_FLAG(int, slurm_signal_seconds, 120,
          "slurm: USR1 this many seconds before the time limit, so runs stop with a checkpoint and requeue");
ABSL_FLAG(std::string, task, "",
          "what a Slurm job runs (set by the generated scripts): dataset:NAME, train:I, dqn:I or render");
ABSL_FLAG(std::string, bin_dir, "", "with --task: the staged binaries (a runfiles tree) instead of this binary's");

namespace {

namespace fs = std::filesystem;

// The workspace-relative root of this binary's runfiles.
std::string RunfilesRoot(const char* argv0) {
  if (const char* dir = std::getenv("RUNFILES_DIR")) return std::string(dir) + "/carnet_bench";
  const std::string self = argv0;
  if (fs::exists(self + ".runfiles/carnet_bench")) return fs::absolute(self + ".runfiles/carnet_bench").string();
  const size_t pos = self.find(".runfiles/");
  if (pos != std::string::npos) return fs::absolute(self.substr(0, pos + 10) + "carnet_bench").string();
  return fs::current_path().string();
}

// Relative paths are taken from the workspace under `bazel run`.
std::string FromWorkspace(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  const char* workspace = std::getenv("BUILD_WORKSPACE_DIRECTORY");
  return fs::absolute(workspace != nullptr ? fs::path(workspace) / path : fs::path(path)).lexically_normal().string();
}

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "error: %s\n", status.ToString().c_str());
  return 1;
}

namespace ex = carnet::experiments;

// Tables and figures from the run directories; 1 when rendering failed.
int Render(const std::string& runfiles, const std::string& out_dir) {
  auto published = carnet::reports::LoadPublished(runfiles + "/" + carnet::reports::kDefaultPublishedPath);
  if (!published.ok()) return Fail(published.status());
  auto rendered = carnet::reports::RenderExperiment(out_dir, *published);
  if (!rendered.ok()) return Fail(rendered.status());
  std::printf("rendered %zu table files and %zu figures: %s/README.md\n", rendered->tables.size(),
              rendered->figures.size(), out_dir.c_str());
  for (const std::string& s : rendered->skipped) std::printf("skipped figure %s\n", s.c_str());
  for (const std::string& e : rendered->figure_errors) std::fprintf(stderr, "error: figure %s\n", e.c_str());
  return rendered->figure_errors.empty() ? 0 : 1;
}

// The status table, from the run directories and, when something was
// submitted, from squeue and scontrol.
int PrintStatus(const ex::Plan& plan, const std::string& out_dir, int* unfinished) {
  const std::string slurm_dir = out_dir + "/slurm";
  auto record = ex::ReadSlurmRecord(slurm_dir);
  if (!record.ok() && !absl::IsNotFound(record.status())) return Fail(record.status());
  std::map<std::string, std::string> queue, finals;
  if (record.ok()) {
    auto q = ex::QueueStates();
    if (!q.ok()) {
      std::fprintf(stderr, "no Slurm answer (%s): queue states unknown\n", std::string(q.status().message()).c_str());
    } else {
      queue = *q;
    }
    for (const auto& [step, ids] : {std::pair{"train", record->train}, std::pair{"dqn", record->dqn}}) {
      auto job = record->jobs.find(step);
      if (job == record->jobs.end()) continue;
      for (int i : ids) {
        const std::string task = absl::StrCat(job->second, "_", i);
        if (queue.count(task) == 0 && ex::StateOf(out_dir, plan.runs[i]) != ex::RunState::kFinished) {
          finals[task] = ex::ScontrolState(task);
        }
      }
    }
  }
  std::printf("%s", ex::StatusTable(plan, out_dir, record.ok() ? &*record : nullptr, queue, finals, unfinished).c_str());
  return 0;
}

// --task: one step of a Slurm job (experiments/slurm_scripts.h).
int RunTask(const std::string& task, const ex::Plan& plan, const ex::RunnerOptions& options,
            const std::string& runfiles) {
  const size_t colon = task.find(':');
  const std::string step = task.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : task.substr(colon + 1);
  if (step == "dataset") {
    for (const ex::DatasetPlan& d : plan.datasets) {
      if (d.name != arg) continue;
      absl::Status s = ex::BuildDataset(d, options);
      return s.ok() ? 0 : Fail(s);
    }
    return Fail(absl::InvalidArgumentError(absl::StrCat("--task=", task, ": the plan has no dataset '", arg, "'")));
  }
  if (step == "render") {
    int unfinished = 0;
    if (int rc = PrintStatus(plan, options.out_dir, &unfinished); rc != 0) return rc;
    std::vector<std::string> lines;
    for (size_t i = 0; i < plan.runs.size(); ++i) {
      const ex::PlannedRun& run = plan.runs[i];
      if (ex::StateOf(options.out_dir, run) == ex::RunState::kFinished) continue;
      lines.push_back(absl::StrCat(run.dir, ": not finished, see ", options.out_dir, "/", run.dir, "/train.log and ",
                                   options.out_dir, "/slurm/logs/train_", i, ".log"));
      std::fprintf(stderr, "failed: %s\n", lines.back().c_str());
    }
    const std::string unfinished_file = options.out_dir + "/slurm/unfinished.txt";
    if (absl::Status s = carnet::WriteFileAtomically(unfinished_file, absl::StrJoin(lines, "\n") + (lines.empty() ? "" : "\n"));
        !s.ok()) {
      return Fail(s);
    }
    const int rc = Render(runfiles, options.out_dir);
    return rc != 0 || !lines.empty() ? 1 : 0;
  }
  int index = -1;
  if ((step != "train" && step != "dqn") || !absl::SimpleAtoi(arg, &index)) {
    return Fail(absl::InvalidArgumentError(
        absl::StrCat("--task=", task, ": expected dataset:NAME, train:INDEX, dqn:INDEX or render")));
  }
  absl::Status s = ex::RunStep(plan, index, step, options);
  if (absl::IsUnavailable(s)) {
    std::fprintf(stderr, "%s\n", std::string(s.message()).c_str());
    return ex::kRequeueExit;
  }
  return s.ok() ? 0 : Fail(s);
}

// --launcher=slurm: writes the scripts for what is unfinished and submits them.
int Submit(const std::string& spec_path, const ex::Plan& plan, const ex::PlanOptions& plan_options,
           const ex::RunnerOptions& options, const std::string& runfiles) {
  const std::string slurm_dir = options.out_dir + "/slurm";
  const bool plan_only = absl::GetFlag(FLAGS_plan_only);
  ex::SlurmOptions slurm;
  slurm.partition = absl::GetFlag(FLAGS_slurm_partition);
  slurm.time = absl::GetFlag(FLAGS_slurm_time);
  slurm.cpus_per_task = absl::GetFlag(FLAGS_slurm_cpus_per_task);
  slurm.mem = absl::GetFlag(FLAGS_slurm_mem);
  slurm.gres = ex::ResolveGres(absl::GetFlag(FLAGS_slurm_gres), plan.profile);
  slurm.account = absl::GetFlag(FLAGS_slurm_account);
  slurm.extra = absl::StrSplit(absl::GetFlag(FLAGS_slurm_extra), ' ', absl::SkipEmpty());
  slurm.throttle = std::max(0, options.jobs);
  slurm.signal_seconds = absl::GetFlag(FLAGS_slurm_signal_seconds);
  if (slurm.cpus_per_task < 1) return Fail(absl::InvalidArgumentError("--slurm_cpus_per_task: must be >= 1"));

  // The jobs must see the output, the datasets and the binaries.
  auto nodes = ex::PartitionNodes(slurm.partition);
  if (!nodes.ok()) {
    if (!plan_only) return Fail(absl::UnavailableError(absl::StrCat("--launcher=slurm: no Slurm cluster answers: ",
                                                                     nodes.status().message())));
    std::fprintf(stderr, "note: no Slurm cluster answers; scripts are written, shared paths not checked\n");
  } else {
    std::vector<std::pair<std::string, std::string>> paths = {{"--out", options.out_dir},
                                                              {"--data_root", plan_options.data_root}};
    if (!plan_options.external_dataset.empty()) paths.push_back({"--dataset", plan_options.external_dataset});
    if (absl::Status s = ex::CheckSharedPaths(paths, *nodes); !s.ok()) return Fail(s);
  }

  // A second submission while the last one's jobs queue would train the same
  // run directories twice at once.
  if (auto last = ex::ReadSlurmRecord(slurm_dir); last.ok() && !plan_only) {
    auto queue = ex::QueueStates();
    if (!queue.ok()) return Fail(queue.status());
    for (const auto& [name, id] : last->jobs) {
      for (const auto& entry : *queue) {
        if (entry.first == id || absl::StartsWith(entry.first, id + "_")) {
          return Fail(absl::FailedPreconditionError(absl::StrCat(
              slurm_dir, "/jobs.json: job ", name, " (", entry.first, ") of the last submission is still ",
              entry.second, "; wait for it (--status) or scancel ", id, " before submitting again")));
        }
      }
    }
  }

  ex::SlurmSubmission sub;
  sub.name = absl::StrCat("carnet-", plan.experiment, "-", plan.profile);
  sub.out_dir = options.out_dir;
  sub.slurm_dir = slurm_dir;
  std::string runs_txt;
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const ex::PlannedRun& run = plan.runs[i];
    absl::StrAppend(&runs_txt, i, " ", run.variant, " ", run.repeat, " ", run.dir, "\n");
    if (ex::StateOf(options.out_dir, run) == ex::RunState::kFinished) continue;
    sub.train.push_back(static_cast<int>(i));
    if (!run.dqn.is_null()) sub.dqn.push_back(static_cast<int>(i));
  }
  for (const ex::DatasetPlan& d : plan.datasets) {
    if (std::filesystem::exists(d.dir + "/manifest.json") || sub.train.empty()) continue;
    if (d.external) {
      return Fail(absl::NotFoundError(absl::StrCat("--dataset ", d.dir, ": no manifest.json (not a carnet dataset)")));
    }
    sub.datasets.push_back(d.name);
  }

  // The spec with its includes merged (the jobs re-plan from it) and the binaries.
  auto spec = ex::LoadSpec(spec_path);
  if (!spec.ok()) return Fail(spec.status());
  if (absl::Status s = ex::WriteRecord(plan, options.out_dir); !s.ok()) return Fail(s);
  if (absl::Status s = carnet::MakeDirs(slurm_dir + "/logs"); !s.ok()) return Fail(s);
  for (const auto& [name, text] : {std::pair{std::string("spec.json"), spec->dump(2) + "\n"},
                                   std::pair{std::string("runs.txt"), runs_txt}}) {
    if (absl::Status s = carnet::WriteFileAtomically(slurm_dir + "/" + name, text); !s.ok()) return Fail(s);
  }
  auto bin = ex::StageBinaries(runfiles, slurm_dir);
  if (!bin.ok()) return Fail(bin.status());
  sub.bin_dir = *bin;
  sub.runner_args = {absl::StrCat("--spec=", slurm_dir, "/spec.json"), absl::StrCat("--profile=", plan.profile),
                     absl::StrCat("--out=", options.out_dir), absl::StrCat("--data_root=", plan_options.data_root),
                     absl::StrCat("--bin_dir=", *bin)};
  if (plan_options.seeds > 0) sub.runner_args.push_back(absl::StrCat("--seeds=", plan_options.seeds));
  if (plan_options.resplit) sub.runner_args.push_back("--resplit");
  if (options.stage_store.empty()) sub.runner_args.push_back("--no_reuse");
  if (!plan_options.external_dataset.empty()) {
    sub.runner_args.push_back(absl::StrCat("--dataset=", plan_options.external_dataset));
  }
  for (const ex::SlurmFile& f : ex::SlurmScripts(sub, slurm)) {
    const std::string path = slurm_dir + "/" + f.name;
    if (absl::Status s = carnet::WriteFileAtomically(path, f.text); !s.ok()) return Fail(s);
    std::filesystem::permissions(path, std::filesystem::perms::owner_exec | std::filesystem::perms::group_exec,
                                 std::filesystem::perm_options::add);
  }
  std::printf("slurm: %zu dataset job(s), %zu training run(s), %zu DQN step(s), binaries %s\n", sub.datasets.size(),
              sub.train.size(), sub.dqn.size(), bin->c_str());
  if (plan_only) {
    std::printf("scripts in %s; submit them with: bash %s/submit.sh\n", slurm_dir.c_str(), slurm_dir.c_str());
    return 0;
  }
  auto out = ex::Shell(absl::StrCat("bash ", ex::ShellWord(slurm_dir + "/submit.sh"), " 2>&1"));
  if (!out.ok()) return Fail(out.status());
  std::printf("%s", out->c_str());
  std::fflush(stdout);  // the ids before --wait's progress lines
  auto jobs = ex::ParseSubmitted(*out);
  if (!jobs.ok()) return Fail(jobs.status());
  if (absl::Status s = ex::WriteSlurmRecord(slurm_dir, {*jobs, sub.train, sub.dqn}); !s.ok()) return Fail(s);
  const std::string render_log = slurm_dir + "/logs/render.log";
  if (!absl::GetFlag(FLAGS_wait)) {
    std::printf("submitted; follow with --status, tables when job %s ends (log %s)\n", (*jobs)["render"].c_str(),
                render_log.c_str());
    return 0;
  }
  std::vector<std::string> ids;
  for (const auto& [name, id] : *jobs) ids.push_back(id);
  if (absl::Status s = ex::WaitForJobs(ids, 5); !s.ok()) return Fail(s);
  int unfinished = 0;
  if (int rc = PrintStatus(plan, options.out_dir, &unfinished); rc != 0) return rc;
  const std::string render_state = ex::ScontrolState((*jobs)["render"]);
  std::printf("render job %s: %s (log %s)\n", (*jobs)["render"].c_str(),
              render_state.empty() ? "ended" : render_state.c_str(), render_log.c_str());
  return unfinished == 0 && absl::StartsWith(render_state, "COMPLETED") ? 0 : 1;
}

// "<stages of all runs> stages in <runs> runs, <distinct> distinct".
std::string StageCount(const std::vector<const ex::Plan*>& plans) {
  size_t runs = 0, stages = 0;
  for (const ex::Plan* p : plans) {
    for (const ex::PlannedRun& r : p->runs) ++runs, stages += r.stage_ids.size();
  }
  return absl::StrCat(stages, " stages in ", runs, " runs, ", ex::DistinctStages(plans), " distinct");
}

// --suite: every experiment planned together, trained as one pool (shared
// stages first, each trained once through the stage store), rendered into
// <out>/<experiment>/ with <out>/CLAIMS.md over all of them.
int RunSuite(const std::string& runfiles, const ex::PlanOptions& plan_options, ex::RunnerOptions options) {
  const std::string out = FromWorkspace(absl::GetFlag(FLAGS_out).empty()
                                            ? absl::StrCat("reports/runs/suite/", plan_options.profile)
                                            : absl::GetFlag(FLAGS_out));
  const std::string specs = absl::GetFlag(FLAGS_suite_specs).empty() ? runfiles + "/experiments/specs"
                                                                      : FromWorkspace(absl::GetFlag(FLAGS_suite_specs));
  // By default every experiment of the specs directory (ExperimentNamesIn).
  std::vector<std::string> names = absl::GetFlag(FLAGS_suite_experiments);
  if (names.empty()) {
    auto all = ex::ExperimentNamesIn(specs);
    if (!all.ok()) return Fail(all.status());
    names = std::move(*all);
  }
  std::vector<ex::Plan> plans;
  for (const std::string& name : names) {
    const std::string path = absl::StrCat(specs, "/", name, ".json");
    auto spec = ex::LoadSpec(path);
    if (!spec.ok()) return Fail(spec.status());
    ex::PlanOptions o = plan_options;
    if (!spec->contains("external_dataset")) o.external_dataset.clear();  // --dataset is for those that take one
    auto plan = ex::MakePlan(*spec, path, o);
    if (!plan.ok()) return Fail(plan.status());
    plans.push_back(std::move(*plan));
  }
  std::vector<const ex::Plan*> all;
  std::vector<ex::WorkItem> items;
  for (const ex::Plan& p : plans) {
    all.push_back(&p);
    for (const ex::PlannedRun& run : p.runs) items.push_back({&run, absl::StrCat(out, "/", p.experiment)});
  }
  std::printf("suite, profile %s: %zu experiments, %s, in %s (build %s)\n", plan_options.profile.c_str(),
              plans.size(), StageCount(all).c_str(), out.c_str(), carnet::ThisBuild().Describe().c_str());
  if (absl::GetFlag(FLAGS_plan_only)) {
    for (const ex::Plan& p : plans) {
      std::printf("  %-16s %s\n", p.experiment.c_str(), StageCount({&p}).c_str());
      for (const ex::PlannedRun& run : p.runs) {
        std::printf("    %-20s %-11s %s\n", run.variant.c_str(),
                    ex::RunStateName(ex::StateOf(absl::StrCat(out, "/", p.experiment), run)), run.dir.c_str());
      }
    }
    return 0;
  }
  // Datasets first (each recipe once), then every run in one pool.
  std::set<std::string> built;
  for (const ex::Plan& p : plans) {
    if (absl::Status s = ex::WriteRecord(p, absl::StrCat(out, "/", p.experiment)); !s.ok()) return Fail(s);
    for (const ex::DatasetPlan& d : p.datasets) {
      if (!built.insert(d.dir).second) continue;
      if (absl::Status s = ex::BuildDataset(d, options); !s.ok()) return Fail(s);
    }
  }
  options.sittings_log = out + "/sittings.jsonl";
  auto summary = ex::ExecuteWork(items, options, absl::StrCat("suite/", plan_options.profile, " runs"));
  if (!summary.ok()) return Fail(summary.status());
  std::printf("runs: %d trained, %d reused, %zu failed\n", summary->trained, summary->reused, summary->failures.size());
  if (summary->trained > 0) std::printf("time: %s\n", summary->DescribeTime().c_str());
  for (const std::string& f : summary->failures) std::fprintf(stderr, "failed: %s\n", f.c_str());
  int rc = summary->failures.empty() ? 0 : 1;
  auto ledger = ex::ReadStageLedger(items);
  if (!ledger.ok()) return Fail(ledger.status());
  std::printf("shared stages: %s\n", ledger->Describe().c_str());
  if (absl::Status s = carnet::WriteFileAtomically(out + "/stages.json", ledger->ToJson().dump(2) + "\n"); !s.ok()) {
    return Fail(s);
  }
  if (!ledger->TrainedTwice().empty()) rc = 1;
  // The parameter counts (no training), then every experiment and CLAIMS.md.
  const std::string param_count = runfiles + "/tools/param_count";
  if (fs::exists(param_count)) {
    const std::string command = absl::StrCat(ex::ShellWord(param_count), " --out=", ex::ShellWord(out + "/params"),
                                             " > ", ex::ShellWord(out + "/params.log"), " 2>&1");
    if (std::system(command.c_str()) != 0) {
      std::fprintf(stderr, "error: //tools:param_count failed, see %s/params.log\n", out.c_str());
      rc = 1;
    }
  }
  if (!absl::GetFlag(FLAGS_render)) return rc;
  auto published = carnet::reports::LoadPublished(runfiles + "/" + carnet::reports::kDefaultPublishedPath);
  if (!published.ok()) return Fail(published.status());
  auto tree = carnet::reports::RenderTree(out, *published);
  if (!tree.ok()) return Fail(tree.status());
  for (size_t i = 0; i < tree->experiments.size(); ++i) {
    for (const std::string& e : tree->rendered[i].figure_errors) {
      std::fprintf(stderr, "error: %s: figure %s\n", tree->experiments[i].c_str(), e.c_str());
      rc = 1;
    }
  }
  std::printf("rendered %zu experiments: %s/CLAIMS.md\n", tree->experiments.size(), out.c_str());
  for (const std::string& w : tree->waiting) std::printf("not rendered yet (a variant has no finished run): %s\n", w.c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  // --seeds=0 is the profile's count; below that, and --jobs below 1, used
  // to fall back silently.
  carnet::ExitOnFlagErrors("runner", {carnet::FlagAtLeast("seeds", absl::GetFlag(FLAGS_seeds), 0),
                                      carnet::FlagAtLeast("jobs", absl::GetFlag(FLAGS_jobs), 1),
                                      carnet::FlagOneOf("profile", absl::GetFlag(FLAGS_profile), {"smoke", "cpu", "paper"}),
                                      carnet::FlagOneOf("launcher", absl::GetFlag(FLAGS_launcher), {"local", "slurm"})});
  const std::string bin_dir = absl::GetFlag(FLAGS_bin_dir);
  const std::string runfiles = bin_dir.empty() ? RunfilesRoot(argv[0]) : bin_dir;
  ex::PlanOptions plan_options;
  plan_options.profile = absl::GetFlag(FLAGS_profile);
  plan_options.seeds = absl::GetFlag(FLAGS_seeds);
  plan_options.resplit = absl::GetFlag(FLAGS_resplit);
  plan_options.data_root = FromWorkspace(
      absl::GetFlag(FLAGS_data_root).empty() ? "reports/runs/datasets" : absl::GetFlag(FLAGS_data_root));
  if (!absl::GetFlag(FLAGS_dataset).empty()) plan_options.external_dataset = FromWorkspace(absl::GetFlag(FLAGS_dataset));

  ex::RunnerOptions options;
  options.jobs = absl::GetFlag(FLAGS_jobs);
  options.train_binary = runfiles + "/train/run";
  options.dqn_binary = runfiles + "/rl/train_dqn";
  options.tools = {{"simulator", runfiles + "/envs/record"}, {"synthetic", runfiles + "/data/make_synthetic"}};
  options.bin_dir = bin_dir;
  if (!absl::GetFlag(FLAGS_no_reuse)) options.stage_store = plan_options.data_root + "/stages";

  if (absl::GetFlag(FLAGS_suite)) {
    if (absl::GetFlag(FLAGS_launcher) != "local" || absl::GetFlag(FLAGS_status) || !absl::GetFlag(FLAGS_task).empty()) {
      return Fail(absl::InvalidArgumentError(
          "--suite runs locally; on Slurm submit the experiments one by one (they share stages through "
          "<data_root>/stages all the same)"));
    }
    return RunSuite(runfiles, plan_options, options);
  }

  std::string spec_path = absl::GetFlag(FLAGS_spec);
  const std::string experiment = absl::GetFlag(FLAGS_experiment);
  if (spec_path.empty()) {
    if (experiment.empty()) {
      std::fprintf(stderr, "usage: runner --experiment=NAME|--suite [--profile=smoke|cpu|paper] [--out=DIR] [--seeds=N] "
                           "[--jobs=N] [--dataset=DIR] [--no_reuse] [--launcher=local|slurm [--wait]] [--status]\n");
      return 2;
    }
    spec_path = absl::StrCat(runfiles, "/experiments/specs/", experiment, ".json");
  } else {
    spec_path = FromWorkspace(spec_path);
  }
  auto plan = ex::MakePlanFromFile(spec_path, plan_options);
  if (!plan.ok()) return Fail(plan.status());
  options.out_dir = FromWorkspace(absl::GetFlag(FLAGS_out).empty()
                                      ? absl::StrCat("reports/runs/", plan->experiment, "/", plan->profile)
                                      : absl::GetFlag(FLAGS_out));

  const std::string task = absl::GetFlag(FLAGS_task);
  if (!task.empty()) return RunTask(task, *plan, options, runfiles);
  if (absl::GetFlag(FLAGS_plan_only) && absl::GetFlag(FLAGS_launcher) == "local") {
    std::printf("%s, profile %s: %s\n", plan->experiment.c_str(), plan->profile.c_str(), StageCount({&*plan}).c_str());
  }

  // The training binaries beside it come from the same bazel build, so they carry this stamp too.
  std::printf("%s, profile %s: %zu runs in %s (build %s)\n", plan->experiment.c_str(), plan->profile.c_str(),
              plan->runs.size(), options.out_dir.c_str(), carnet::ThisBuild().Describe().c_str());
  for (const auto& d : plan->datasets) std::printf("  dataset %s: %s\n", d.name.c_str(), d.dir.c_str());
  if (absl::GetFlag(FLAGS_status)) {
    int unfinished = 0;
    return PrintStatus(*plan, options.out_dir, &unfinished);
  }
  const std::string launcher = absl::GetFlag(FLAGS_launcher);
  if (launcher == "slurm") return Submit(spec_path, *plan, plan_options, options, runfiles);
  if (launcher != "local") {
    return Fail(absl::InvalidArgumentError(absl::StrCat("--launcher=", launcher, ": expected local or slurm")));
  }
  if (absl::GetFlag(FLAGS_plan_only)) {
    for (const auto& run : plan->runs) {
      std::printf("  %-12s seed %-20llu %-11s %s\n", run.variant.c_str(), static_cast<unsigned long long>(run.seed),
                  ex::RunStateName(ex::StateOf(options.out_dir, run)), run.dir.c_str());
    }
    return 0;
  }
  if (absl::Status s = ex::WriteRecord(*plan, options.out_dir); !s.ok()) return Fail(s);
  if (absl::Status s = ex::BuildDatasets(*plan, options); !s.ok()) return Fail(s);
  options.sittings_log = options.out_dir + "/sittings.jsonl";
  auto summary = ex::ExecuteRuns(*plan, options);
  if (!summary.ok()) return Fail(summary.status());
  std::printf("runs: %d trained, %d reused, %zu failed\n", summary->trained, summary->reused, summary->failures.size());
  if (summary->trained > 0) std::printf("time: %s\n", summary->DescribeTime().c_str());
  for (const std::string& f : summary->failures) std::fprintf(stderr, "failed: %s\n", f.c_str());

  int rc = summary->failures.empty() ? 0 : 1;
  if (absl::GetFlag(FLAGS_render) && Render(runfiles, options.out_dir) != 0) rc = 1;
  return rc;
}
