// Runs one training spec by hand:
//   bazel run //train:run -- --spec=train/specs/toy_tiny.json --out=/tmp/runs
// The run directory is <out>/<name>-<spec hash>; started again, a killed run
// resumes and a finished one is reported without training.
// SIGTERM (Slurm's preemption, scancel, or the runner passing on --signal)
// stops it at the next step boundary; it exits 75 (EX_TEMPFAIL: run me again)
// and, started again, resumes from its last epoch checkpoint exactly.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "core/stop_signal.h"
#include "core/torch_runtime.h"
#include "core/user_path.h"
#include "train/builtin_stages.h"
#include "train/engine.h"

ABSL_FLAG(std::string, spec, "", "run spec (JSON), see train/spec.h");
ABSL_FLAG(std::string, out, "runs", "directory that holds the run directories");
ABSL_FLAG(std::string, stage_store, "",
          "a directory of stages shared between runs (train/stage_store.h); empty: train every stage here");
ABSL_FLAG(std::string, kill_at, "",
          "fault injection for tests: SIGKILL this process at the named point (see train/engine.h)");

int main(int argc, char** argv) {
  // Idle OpenMP threads sleep instead of spinning (the loader's threads need
  // the cores), and freed tensor memory is reused instead of page-faulted
  // in again every step: together about 2x on a training step here.
  carnet::ReexecWithPassiveOmpWait(argv);
  carnet::KeepFreedTensorMemory();
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("run", {carnet::FlagNonEmpty("spec", absl::GetFlag(FLAGS_spec)),
                                   carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out))});
  const std::atomic<bool>* stop = carnet::StopOnSigterm();
  const std::string spec_path = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_spec));
  const auto& registry = carnet::train::BuiltinStages();
  const auto spec = carnet::train::LoadRunSpec(spec_path, registry.DefaultsLookup());
  if (!spec.ok()) {
    std::fprintf(stderr, "%s\n", spec.status().ToString().c_str());
    return 1;
  }
  carnet::train::EngineOptions options;
  options.out_dir = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  options.stop = stop;
  options.stage_store = absl::GetFlag(FLAGS_stage_store);
  const std::string kill_at = absl::GetFlag(FLAGS_kill_at);
  if (!kill_at.empty()) {
    options.fault_hook = [kill_at](const std::string& point) {
      if (point == kill_at) ::raise(SIGKILL);
    };
  }
  const auto outcome = carnet::train::RunTraining(*spec, registry, options);
  if (!outcome.ok()) {
    std::fprintf(stderr, "%s\n", outcome.status().ToString().c_str());
    return stop->load() && absl::IsCancelled(outcome.status()) ? carnet::kStoppedExitStatus : 1;
  }
  std::printf("%s %s\n", outcome->already_finished ? "already finished:" : "finished:", outcome->run_dir.c_str());
  std::printf("%s\n", outcome->result.at("metrics").dump().c_str());
  return 0;
}
