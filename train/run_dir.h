// The run directory of one training run (CONTRACTS.md has every field):
//   spec.json      resolved spec (its hash names the directory)
//   run.json       seed, derived sub-seeds, git_commit / git_dirty / git_known
//                  (the checkout the first start ran in, which need not be
//                  what was built), "builds" (the stamps of the binaries that
//                  trained the run, see RunBuilds), library versions,
//                  threads, host, device
//   metrics.csv    one row per epoch: stage,epoch,train_loss,val_loss,
//                  val_metric,lr,epoch_seconds, then extra columns
//   metrics.jsonl  the same rows as JSON objects
//   checkpoints/   atomic checkpoints (see train/engine.h)
//   result.json    written last, when the run has finished
//   lock           flock()ed by the process that owns the directory
// A DQN run directory (rl/dqn_training.h) has the same lifecycle with
// config.json as its identity file: both go through ReadFinishedResult,
// RunDirectory::Start, WriteRunRecord and WriteResult below.
#ifndef CARNET_TRAIN_RUN_DIR_H_
#define CARNET_TRAIN_RUN_DIR_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/build_stamp.h"
#include "train/metrics_columns.h"
#include "train/spec.h"

namespace carnet::train {

// What a directory holds a run of: the file that names the run (spec.json of
// a training run, config.json of a DQN run) and its exact text. A directory
// whose file holds another text belongs to another run and is refused.
struct RunIdentity {
  std::string file;  // relative to the run directory
  std::string text;
};

// result.json of the finished run in `path` (parsed), or nullopt when there
// is none: a finished run is read back, never trained again. Takes no lock
// and creates nothing. FailedPrecondition when the identity file exists and
// holds another run; DataLoss when result.json is not a JSON object.
absl::StatusOr<std::optional<Json>> ReadFinishedResult(const std::string& path, const RunIdentity& identity);

class RunDirectory {
 public:
  // How a run starts (or resumes) in `path`: Open, RemoveStaleTemporaries,
  // then the identity file is written, or, when there, must hold
  // `identity.text` (FailedPrecondition naming the file otherwise).
  static absl::StatusOr<std::unique_ptr<RunDirectory>> Start(const std::string& path, const RunIdentity& identity);

  // Creates `path` (and checkpoints/) if needed and takes its lock without
  // waiting: while another process holds it this fails with
  // FailedPrecondition naming the directory and that process.
  static absl::StatusOr<std::unique_ptr<RunDirectory>> Open(const std::string& path);
  ~RunDirectory();  // releases the lock
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  std::string CheckpointFile(const std::string& name) const { return path_ + "/checkpoints/" + name; }

  // Deletes temporaries a killed writer left behind ("*.tmp.<pid>"); safe
  // because the lock says no one else writes here.
  absl::Status RemoveStaleTemporaries() const;

  // Rewrites metrics.csv and metrics.jsonl from all rows so far, atomically.
  absl::Status WriteMetrics(const std::vector<Json>& rows) const;

  // run.json, the provenance of the run's first start: `fields` (the run's
  // own: seed, sub-seeds, threads, ...) and git_commit, git_dirty, git_known
  // (DescribeGit), builds (RunBuilds), versions, torch_threads and host. At
  // a later start only "builds" gains this binary's build (rewritten only
  // then). Call after the thread count is set.
  absl::Status WriteRunRecord(const Json& fields) const;

  // run.json "peak_rss_mib"[part]: the peak resident set (VmHWM) of this
  // process so far, recorded when it has trained `part` (a stage, or "dqn");
  // a part trained over several processes (resumed) keeps the largest
  // figure. It sits in run.json, not result.json: it varies from run to run.
  absl::Status RecordPeakRss(const std::string& part) const;

  // run.json "stage_times"[part] = `times` (train/engine.cc: the stage's
  // wall, step and evaluation seconds over all its epochs, the last
  // sitting's CPU and wall time, the load average at its start and end):
  // where the time went, beside the results it does not belong in.
  absl::Status RecordStageTimes(const std::string& part, const Json& times) const;

  // result.json, atomically: written last, it marks the run finished.
  absl::Status WriteResult(const Json& result) const;

 private:
  RunDirectory(std::string path, int lock_fd) : path_(std::move(path)), lock_fd_(lock_fd) {}
  std::string path_;
  int lock_fd_;
};

// kMetricsColumns as strings.
const std::vector<std::string>& MetricsColumns();
// The CSV text of `rows`: the fixed columns, then the sorted union of the
// other keys; a missing or null value is an empty cell.
std::string MetricsCsv(const std::vector<Json>& rows);

struct GitState {
  std::string commit = "unknown";
  bool dirty = false;
  bool known = false;
};
// The checkout the binary was started from: $BUILD_WORKSPACE_DIRECTORY under
// `bazel run`, else the working directory. "unknown" outside a git checkout.
GitState DescribeGit();

// {"stamped": bool, "git_commit": "..", "git_dirty": "true"|"false"|"unknown"}.
Json BuildStampJson(const BuildStamp& build);

// run.json's "builds": every binary build that worked on a run, in order of
// first use, `build` appended unless already there. `previous` is the
// run.json already in the directory (nullptr: none); one written before
// build stamping (no "builds") starts the list with an unstamped entry.
Json RunBuilds(const Json* previous, const BuildStamp& build);

// {"libtorch": .., "mujoco": .., "opencv": .., "nlohmann_json": ..}.
Json LibraryVersions();
std::string HostName();

}  // namespace carnet::train

#endif  // CARNET_TRAIN_RUN_DIR_H_
