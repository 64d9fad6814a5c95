// The carnet dataset format on disk, shared by the writer, the reader and
// the verifier.
//
//   DIR/manifest.json          written last; its presence makes DIR a dataset
//   DIR/shard_000000.bin ...   each holds consecutive steps of one log
//
// A shard is a 64-byte header followed by fixed-size step records:
//   header (little-endian): magic "CARNETS1", u32 format_version, u32
//     header_bytes (64), u32 width, u32 height, u32 num_cameras, u32 flags
//     (bit 0 rgb, bit 1 segmentation), u32 num_sensors, u32 reserved (0),
//     u64 record_bytes, u32 log_index, u32 shard_in_log, u64 first_step,
//     zero padding to 64 bytes.
//   record: gray frame of each camera (H*W bytes each, row-major), then RGB
//     frames (H*W*3, R,G,B interleaved) iff rgb, then segmentation class ids
//     (H*W) iff segmentation, then num_sensors float32 in schema order.
// The shard's size is therefore exactly 64 + num_steps * record_bytes, and
// the manifest records it together with its XXH3-64 checksum (whole file).
//
// manifest.json: {"format": "carnet_dataset", "schema_version": 1,
//   "schema": {width, height, cameras, rgb, segmentation, sensors},
//   "record_bytes", "total_steps",
//   "provenance": {"source", "details": {...}, "seed"},
//   "logs": [{"name", "num_steps", "shards": [{"file", "first_step",
//             "num_steps", "bytes", "xxh3_64": "<16 hex digits>"}]}]}
#ifndef CARNET_DATA_DATASET_FORMAT_H_
#define CARNET_DATA_DATASET_FORMAT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "data/dataset_writer.h"

namespace carnet::data {

inline constexpr int kSchemaVersion = 1;
inline constexpr int kShardFormatVersion = 1;
inline constexpr int64_t kShardHeaderBytes = 64;
inline constexpr char kShardMagic[8] = {'C', 'A', 'R', 'N', 'E', 'T', 'S', '1'};
inline constexpr char kManifestName[] = "manifest.json";
// Schema bounds (ValidateSchema): far above any use, far below overflow.
inline constexpr int kMaxImageSide = 8192;
inline constexpr size_t kMaxCameras = 64;
inline constexpr size_t kMaxSensors = 4096;

// Byte layout of one step record for a schema.
struct RecordLayout {
  int64_t frame_bytes = 0;  // H*W
  int num_cameras = 0;
  int64_t gray_offset = 0, rgb_offset = 0, seg_offset = 0, sensors_offset = 0;
  int num_sensors = 0;
  int64_t record_bytes = 0;

  static RecordLayout For(const DatasetSchema& schema);
  int64_t Gray(int camera) const { return gray_offset + camera * frame_bytes; }
  int64_t Rgb(int camera) const { return rgb_offset + camera * 3 * frame_bytes; }
  int64_t Seg(int camera) const { return seg_offset + camera * frame_bytes; }
};

struct ShardHeader {
  uint32_t format_version = kShardFormatVersion;
  uint32_t width = 0, height = 0, num_cameras = 0, flags = 0, num_sensors = 0;
  uint64_t record_bytes = 0;
  uint32_t log_index = 0, shard_in_log = 0;
  uint64_t first_step = 0;

  static ShardHeader For(const DatasetSchema& schema, uint32_t log_index, uint32_t shard_in_log,
                         uint64_t first_step);
  std::string Encode() const;  // exactly kShardHeaderBytes bytes
  // Parses `bytes` (>= kShardHeaderBytes); `file` names the shard in errors.
  static absl::StatusOr<ShardHeader> Decode(const uint8_t* bytes, int64_t size, const std::string& file);
};

struct ShardInfo {
  std::string file;  // relative to the dataset directory
  int64_t first_step = 0;
  int64_t num_steps = 0;
  int64_t bytes = 0;
  uint64_t xxh3_64 = 0;
};

struct LogInfo {
  std::string name;
  int64_t num_steps = 0;
  std::vector<ShardInfo> shards;
};

struct Manifest {
  int schema_version = kSchemaVersion;
  DatasetSchema schema;
  Provenance provenance;
  int64_t record_bytes = 0;
  int64_t total_steps = 0;
  std::vector<LogInfo> logs;
};

// Checks what every dataset schema must satisfy; errors name the field.
absl::Status ValidateSchema(const DatasetSchema& schema);

std::string ManifestToJson(const Manifest& manifest);
// Parses and validates (schema, shard sizes against the record layout, step
// counts adding up); `path` names the manifest in errors.
absl::StatusOr<Manifest> ManifestFromJson(const std::string& text, const std::string& path);

std::string ShardFileName(int64_t index);  // "shard_000042.bin"
std::string HashToHex(uint64_t hash);
absl::StatusOr<uint64_t> HexToHash(const std::string& hex);

}  // namespace carnet::data

#endif  // CARNET_DATA_DATASET_FORMAT_H_
