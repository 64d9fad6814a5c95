// The one experiment runner: plans an experiment spec (experiments/specs/),
// builds or reuses its datasets, trains what has not finished (--jobs at a
// time), then renders its tables and figures. Started through the thin
// targets, e.g.
//   bazel run //experiments:imitation_sim -- --profile=smoke
// Output: --out (default <workspace>/reports/runs/<experiment>/<profile>);
// datasets: --data_root (default <workspace>/reports/runs/datasets), shared
// between experiments by recipe hash.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "experiments/planner.h"
#include "experiments/runner.h"
#include "reports/published.h"
#include "core/build_stamp.h"
#include "reports/render.h"

ABSL_FLAG(std::string, experiment, "", "experiment name: experiments/specs/<name>.json");
ABSL_FLAG(std::string, spec, "", "an experiment spec file instead of --experiment");
ABSL_FLAG(std::string, profile, "smoke", "smoke (CI, minutes), cpu (hours, this machine) or paper (full scale)");
ABSL_FLAG(std::string, out, "", "output directory (default <workspace>/reports/runs/<experiment>/<profile>)");
ABSL_FLAG(int, seeds, 0, "number of seeded repeats (default: the profile's, else 5)");
ABSL_FLAG(int, jobs, 1, "training runs at a time");
ABSL_FLAG(std::string, dataset, "", "a dataset directory replacing the experiment's external dataset (e.g. Udacity)");
ABSL_FLAG(std::string, data_root, "", "where recipe datasets are kept (default <workspace>/reports/runs/datasets)");
ABSL_FLAG(bool, plan_only, false, "print the plan (runs and their state) and stop");
ABSL_FLAG(bool, render, true, "render tables and figures at the end");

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

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::string runfiles = RunfilesRoot(argv[0]);
  std::string spec_path = absl::GetFlag(FLAGS_spec);
  const std::string experiment = absl::GetFlag(FLAGS_experiment);
  if (spec_path.empty()) {
    if (experiment.empty()) {
      std::fprintf(stderr, "usage: runner --experiment=NAME [--profile=smoke|cpu|paper] [--out=DIR] [--seeds=N] "
                           "[--jobs=N] [--dataset=DIR]\n");
      return 2;
    }
    spec_path = absl::StrCat(runfiles, "/experiments/specs/", experiment, ".json");
  } else {
    spec_path = FromWorkspace(spec_path);
  }

  carnet::experiments::PlanOptions plan_options;
  plan_options.profile = absl::GetFlag(FLAGS_profile);
  plan_options.seeds = absl::GetFlag(FLAGS_seeds);
  plan_options.data_root = FromWorkspace(
      absl::GetFlag(FLAGS_data_root).empty() ? "reports/runs/datasets" : absl::GetFlag(FLAGS_data_root));
  if (!absl::GetFlag(FLAGS_dataset).empty()) plan_options.external_dataset = FromWorkspace(absl::GetFlag(FLAGS_dataset));
  auto plan = carnet::experiments::MakePlanFromFile(spec_path, plan_options);
  if (!plan.ok()) return Fail(plan.status());

  carnet::experiments::RunnerOptions options;
  options.out_dir = FromWorkspace(absl::GetFlag(FLAGS_out).empty()
                                      ? absl::StrCat("reports/runs/", plan->experiment, "/", plan->profile)
                                      : absl::GetFlag(FLAGS_out));
  options.jobs = absl::GetFlag(FLAGS_jobs);
  options.train_binary = runfiles + "/train/run";
  options.dqn_binary = runfiles + "/rl/train_dqn";
  options.tools = {{"simulator", runfiles + "/envs/record"}, {"synthetic", runfiles + "/data/make_synthetic"}};

  // The training binaries beside it come from the same bazel build, so they carry this stamp too.
  std::printf("%s, profile %s: %zu runs in %s (build %s)\n", plan->experiment.c_str(), plan->profile.c_str(),
              plan->runs.size(), options.out_dir.c_str(), carnet::ThisBuild().Describe().c_str());
  for (const auto& d : plan->datasets) std::printf("  dataset %s: %s\n", d.name.c_str(), d.dir.c_str());
  if (absl::GetFlag(FLAGS_plan_only)) {
    for (const auto& run : plan->runs) {
      std::printf("  %-12s seed %-20llu %-11s %s\n", run.variant.c_str(), static_cast<unsigned long long>(run.seed),
                  carnet::experiments::RunStateName(carnet::experiments::StateOf(options.out_dir, run)),
                  run.dir.c_str());
    }
    return 0;
  }
  if (absl::Status s = carnet::experiments::WriteRecord(*plan, options.out_dir); !s.ok()) return Fail(s);
  if (absl::Status s = carnet::experiments::BuildDatasets(*plan, options); !s.ok()) return Fail(s);
  auto summary = carnet::experiments::ExecuteRuns(*plan, options);
  if (!summary.ok()) return Fail(summary.status());
  std::printf("runs: %d trained, %d reused, %zu failed\n", summary->trained, summary->reused, summary->failures.size());
  for (const std::string& f : summary->failures) std::fprintf(stderr, "failed: %s\n", f.c_str());

  int rc = summary->failures.empty() ? 0 : 1;
  if (absl::GetFlag(FLAGS_render)) {
    auto published = carnet::reports::LoadPublished(runfiles + "/" + carnet::reports::kDefaultPublishedPath);
    if (!published.ok()) return Fail(published.status());
    auto rendered = carnet::reports::RenderExperiment(options.out_dir, *published);
    if (!rendered.ok()) return Fail(rendered.status());
    std::printf("rendered %zu table files and %zu figures: %s/README.md\n", rendered->tables.size(),
                rendered->figures.size(), options.out_dir.c_str());
    for (const std::string& s : rendered->skipped) std::printf("skipped figure %s\n", s.c_str());
    for (const std::string& e : rendered->figure_errors) std::fprintf(stderr, "error: figure %s\n", e.c_str());
    if (!rendered->figure_errors.empty()) rc = 1;
  }
  return rc;
}
