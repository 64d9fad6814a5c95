// Finished stages shared between runs, by content. A stage's outputs (its
// best weights and result in final.pt, its metric rows, the artifacts it
// writes: sample strips, splits.json) depend only on what its key hashes, so
// every run whose stages 0..i resolve to the same key reuses them instead of
// training them again:
//
//   <root>/<kind>-<key>/
//     key.json        the document the key hashes (StageKeyDocument), to read
//     lock            flock()ed by the process training the stage (holds its pid)
//     checkpoints/    last.pt while it trains (resumable by any user), final.pt after
//     artifacts/      what the stage wrote into its run directory, copied into each user's
//
// A run directory keeps a hard link to final.pt (so it reads as before) and
// records the key in run.json ("shared_stages").
#ifndef CARNET_TRAIN_STAGE_STORE_H_
#define CARNET_TRAIN_STAGE_STORE_H_

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace carnet::train {

using Json = nlohmann::json;

// Bump when the numerics of any stage change (a loss, an initialisation, the
// loader's order, the schedule, the BLAS): every stored stage is then
// trained again. 2: GEMMs moved from the reference BLAS to OpenBLAS. 3: the
// World Models VAE's reference loss, each stage's health checks, and the
// chosen epoch's test pass over the whole split. 4: the autoencoder's and the
// joint stage's evaluations add the "sharpness" and "gradient_ratio" terms (a
// stored stage's result would lack them). 5: the World Models controller
// reads the window's first four frames, as CARNet's does, not the label's.
inline constexpr int kStageCodeVersion = 5;

// The run spec's "model" fields the numerics of a stage kind read, where it
// reads only some: the autoencoder (AePretrainStage) is built from the
// architecture and trained on the image loss alone, not on the recurrent
// cell, sensors, actions or heads that later stages add. Null: the whole
// model (every other kind).
const std::vector<std::string>* ModelFieldsRead(const std::string& kind);

// `model` as the key of the stage prefix `stages` sees it: only the union of
// their ModelFieldsRead where each of them names its fields, else the whole
// model. So pipelines that differ only in what a stage does not read share
// it. The planner's stage ids use it too: plan and store agree on which
// stages are one.
Json ModelForStages(const Json& model, const Json& stages);

// What stage `index` of the resolved run spec `resolved` depends on: the
// spec without its "name" and with only stages 0..index (data, seed,
// threads, fast_layers, device, those stages' resolved specs and the model
// as ModelForStages gives it), every "dataset" string replaced by the
// content hash of what it names (DatasetContentHash, so the same data under
// two paths is one key), and kStageCodeVersion.
absl::StatusOr<Json> StageKeyDocument(const Json& resolved, size_t index);
// 16 hex digits of XXH64 over the key document's canonical dump.
std::string StageKey(const Json& key_document);

// "manifest:<xxh64 of manifest.json>" for a dataset directory (the manifest
// holds every shard's checksum), "file:<xxh64 of its bytes>" for a file
// (the toy stages' .pt datasets), "" for "" (no dataset).
absl::StatusOr<std::string> DatasetContentHash(const std::string& path);

// One stored stage.
class StageEntry {
 public:
  StageEntry(const std::string& root, const std::string& kind, const std::string& key);

  const std::string& key() const { return key_; }
  const std::string& path() const { return path_; }
  std::string final_path() const { return path_ + "/checkpoints/final.pt"; }
  std::string last_path() const { return path_ + "/checkpoints/last.pt"; }
  std::string artifacts_dir() const { return path_ + "/artifacts"; }
  // final.pt is written last (atomically), so its presence means "finished".
  bool Finished() const;

  // Held while a process trains the entry; closing releases the flock (also
  // when the process dies, so a killed trainer's entry is taken over).
  class Lock {
   public:
    explicit Lock(int fd) : fd_(fd) {}
    ~Lock();
    Lock(const Lock&) = delete;
    Lock& operator=(const Lock&) = delete;

   private:
    int fd_;
  };
  // Creates the entry (and key.json) if needed and takes its lock, waiting
  // while another process holds it (after printing who); then removes the
  // temporaries a killed writer left.
  absl::StatusOr<std::unique_ptr<Lock>> Acquire(const Json& key_document) const;

  // Copies artifacts/ into `run_dir` (each file written atomically).
  absl::Status CopyArtifactsTo(const std::string& run_dir) const;
  // Makes `target` a hard link to final.pt (a copy across filesystems).
  absl::Status LinkFinalTo(const std::string& target) const;
  // Whether `path` is final.pt itself (LinkFinalTo's hard link, not a copy).
  bool IsLinkedAs(const std::string& path) const;

 private:
  std::string key_, path_;
};

// The error for a stored stage whose final.pt (`cause`: its reader's error)
// is damaged, read through a run's hard link `link`: it names the entry's
// file, not the link, and how to train the stage again (the entry and the
// link removed; the next run that needs the stage retrains it).
absl::Status DamagedStoredStage(const std::string& entry_path, const std::string& stage, const std::string& link,
                                const absl::Status& cause);
// Whether `a` and `b` are one file (hard links of one inode).
bool SameFile(const std::string& a, const std::string& b);


}  // namespace carnet::train

#endif  // CARNET_TRAIN_STAGE_STORE_H_
