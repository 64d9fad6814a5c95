// Reads a dataset written by DatasetWriter (format: data/dataset_format.h).
//
// Open() parses the manifest and checks every shard's size and header
// against it (cheap: no frame is read), so a truncated shard, a manifest that
// does not match the files or frames of the wrong size fail the open.
// Content checks (XXH3-64 of the whole shard, finite sensor values) run on
// the first read from each shard (once, thread-safe) or for all shards in
// VerifyAll(); any failure names the file, the log, the step and what was
// expected, and every later read from that shard returns the same error.
//
// Frames are copied out with pread rather than served from a long-lived
// memory mapping: mapped pages count in the process's resident memory, the
// page cache does not, so the loader's memory stays bounded however much of
// a large dataset it touches. Verification maps one shard at a time.
// All reads are thread-safe.
#ifndef CARNET_DATA_DATASET_H_
#define CARNET_DATA_DATASET_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "data/dataset_format.h"
#include "data/dataset_writer.h"

namespace carnet::data {

struct OpenOptions {
  // Check each shard's checksum and sensor values before its first read.
  bool verify_on_first_read = true;
};

class Dataset {
 public:
  static absl::StatusOr<std::unique_ptr<Dataset>> Open(const std::string& dir, OpenOptions options = OpenOptions());
  ~Dataset();
  Dataset(const Dataset&) = delete;
  Dataset& operator=(const Dataset&) = delete;

  const std::string& dir() const { return dir_; }
  const Manifest& manifest() const { return manifest_; }
  const DatasetSchema& schema() const { return manifest_.schema; }
  const RecordLayout& layout() const { return layout_; }
  int num_logs() const { return static_cast<int>(manifest_.logs.size()); }
  const LogInfo& log(int index) const { return manifest_.logs[index]; }
  std::vector<int64_t> LogLengths() const;
  int64_t total_steps() const { return manifest_.total_steps; }

  // Index of a camera / sensor column by name; NotFound lists the names.
  absl::StatusOr<int> CameraIndex(const std::string& name) const;
  absl::StatusOr<int> SensorIndex(const std::string& name) const;

  // Copy one frame of step `step` of log `log`: gray and seg are H*W bytes,
  // rgb H*W*3; sensors schema().sensors.size() floats.
  absl::Status ReadGray(int log, int64_t step, int camera, uint8_t* dst) const;
  absl::Status ReadRgb(int log, int64_t step, int camera, uint8_t* dst) const;
  absl::Status ReadSeg(int log, int64_t step, int camera, uint8_t* dst) const;
  absl::Status ReadSensors(int log, int64_t step, float* dst) const;

  // Checksum and sensor values of one shard (log's shard_in_log-th) / all.
  absl::Status VerifyShard(int log, int shard_in_log) const;
  absl::Status VerifyAll() const;

 private:
  struct Shard;
  Dataset() = default;
  absl::StatusOr<const Shard*> Locate(int log, int64_t step, int64_t* record_offset) const;
  absl::Status ReadBytes(int log, int64_t step, int64_t offset_in_record, int64_t size, void* dst) const;
  absl::Status VerifyContents(const Shard& shard) const;

  std::string dir_;
  OpenOptions options_;
  Manifest manifest_;
  RecordLayout layout_;
  std::vector<std::vector<std::unique_ptr<Shard>>> shards_;  // [log][shard_in_log]
};

}  // namespace carnet::data

#endif  // CARNET_DATA_DATASET_H_
