// Writes a dataset in the carnet on-disk format (data/dataset_format.h):
// logs (episodes) of time steps, each step one frame per camera (uint8
// grayscale; optionally RGB and segmentation class ids) plus a row of float
// sensors. Steps stream into bounded shard files; nothing is held in memory
// but the current step.
//
// Atomicity: each shard is written to a temporary file and renamed when
// complete; the manifest, which is what makes the files a dataset, is written
// last (atomically) by Finish(). A reader therefore sees either no dataset or
// a complete one. A writer destroyed before Finish() leaves no manifest.
//
// Used by the simulator's recorder (envs/) and the Udacity importers (data/).
#ifndef CARNET_DATA_DATASET_WRITER_H_
#define CARNET_DATA_DATASET_WRITER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet::data {

// What every step of a dataset holds. Fixed for the whole dataset.
struct DatasetSchema {
  int width = 256, height = 256;
  std::vector<std::string> cameras;  // e.g. {"front","left","right","rear"}; "front" is the reference camera
  bool rgb = false;                  // also store RGB frames
  bool segmentation = false;         // also store per-pixel class ids (uint8)
  std::vector<std::string> sensors;  // per-step float columns, order fixed by the schema
};

// Where the data came from; stored in the manifest.
struct Provenance {
  std::string source;        // "simulator", "udacity_bag", "udacity_csv", "synthetic"
  std::string details_json;  // a JSON object (or empty): config, source files, tool versions
  uint64_t seed = 0;         // the seed that generated the data (0 for recordings)
};

// One time step. The pointers only need to live during AddStep.
struct StepFrames {
  std::vector<const uint8_t*> gray;  // one per camera, height*width bytes, row-major
  std::vector<const uint8_t*> rgb;   // one per camera, height*width*3 (R,G,B), iff schema.rgb
  std::vector<const uint8_t*> seg;   // one per camera, height*width class ids, iff schema.segmentation
  std::vector<float> sensors;        // schema.sensors order; every value finite
};

struct WriterOptions {
  // A shard holds as many whole steps as fit in this many bytes (at least one).
  int64_t max_shard_bytes = int64_t{256} << 20;
  // Replace an existing dataset in `dir` (its manifest is removed first, so a
  // reader never pairs the old manifest with new shards). Otherwise Create
  // fails when `dir` already holds a manifest.
  bool overwrite = false;
};

class DatasetWriter {
 public:
  // Validates the schema (positive size, unique non-empty camera and sensor
  // names, at least one camera) and creates `dir`.
  static absl::StatusOr<std::unique_ptr<DatasetWriter>> Create(const std::string& dir, DatasetSchema schema,
                                                               Provenance provenance,
                                                               WriterOptions options = WriterOptions());
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // A log = one episode / one recording. Names are unique within a dataset.
  absl::Status BeginLog(const std::string& name);
  // Streams one step to disk. Rejects (naming log, step and field) a wrong
  // number of frames or sensors, null pointers and non-finite sensor values.
  absl::Status AddStep(const StepFrames& step);
  // Closes the current log. A log needs at least one step.
  absl::Status EndLog();
  // Writes the manifest (atomically, last). No log may be open.
  absl::Status Finish();

  const std::string& dir() const;
  int64_t steps_in_current_log() const;

 private:
  struct State;
  explicit DatasetWriter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace carnet::data

#endif  // CARNET_DATA_DATASET_WRITER_H_
