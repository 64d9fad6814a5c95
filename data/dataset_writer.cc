#include "data/dataset_writer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "data/dataset_format.h"
#include "nlohmann/json.hpp"
#include "xxhash.h"

namespace carnet::data {

struct DatasetWriter::State {
  std::string dir;
  DatasetSchema schema;
  WriterOptions options;
  RecordLayout layout;
  int64_t steps_per_shard = 1;
  Manifest manifest;
  std::set<std::string> log_names;
  bool finished = false;

  // The open log, if any.
  bool log_open = false;
  LogInfo log;
  // The open shard of that log, if any.
  std::optional<AtomicFileWriter> shard;
  ShardInfo shard_info;
  XXH3_state_t* hash = nullptr;
  std::string record;  // one step, reused

  ~State() {
    if (hash != nullptr) XXH3_freeState(hash);
  }

  std::string Where() const { return absl::StrCat(dir, ": log \"", log.name, "\" step ", log.num_steps); }

  absl::Status WriteShardBytes(std::string_view bytes) {
    RETURN_IF_ERROR(shard->Write(bytes));
    XXH3_64bits_update(hash, bytes.data(), bytes.size());
    return absl::OkStatus();
  }

  absl::Status OpenShard() {
    int64_t shard_count = 0;
    for (const auto& l : manifest.logs) shard_count += static_cast<int64_t>(l.shards.size());
    shard_count += static_cast<int64_t>(log.shards.size());
    shard_info = ShardInfo();
    shard_info.file = ShardFileName(shard_count);
    shard_info.first_step = log.num_steps;
    ASSIGN_OR_RETURN(AtomicFileWriter w, AtomicFileWriter::Open(absl::StrCat(dir, "/", shard_info.file)));
    shard.emplace(std::move(w));
    XXH3_64bits_reset(hash);
    const ShardHeader header =
        ShardHeader::For(schema, static_cast<uint32_t>(manifest.logs.size()), static_cast<uint32_t>(log.shards.size()),
                         static_cast<uint64_t>(log.num_steps));
    return WriteShardBytes(header.Encode());
  }

  absl::Status CloseShard() {
    shard_info.bytes = shard->bytes_written();
    shard_info.xxh3_64 = XXH3_64bits_digest(hash);
    RETURN_IF_ERROR(shard->Commit());
    shard.reset();
    log.shards.push_back(shard_info);
    return absl::OkStatus();
  }
};

DatasetWriter::DatasetWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
DatasetWriter::~DatasetWriter() = default;

const std::string& DatasetWriter::dir() const { return state_->dir; }
int64_t DatasetWriter::steps_in_current_log() const { return state_->log_open ? state_->log.num_steps : 0; }

absl::StatusOr<std::unique_ptr<DatasetWriter>> DatasetWriter::Create(const std::string& dir, DatasetSchema schema,
                                                                     Provenance provenance, WriterOptions options) {
  RETURN_IF_ERROR(ValidateSchema(schema));
  if (!provenance.details_json.empty()) {
    const auto details = nlohmann::json::parse(provenance.details_json, nullptr, /*allow_exceptions=*/false);
    if (details.is_discarded() || !details.is_object()) {
      return absl::InvalidArgumentError(
          absl::StrCat("provenance.details_json is not a JSON object: ", provenance.details_json));
    }
  }
  if (options.max_shard_bytes <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("max_shard_bytes ", options.max_shard_bytes, " must be positive"));
  }
  RETURN_IF_ERROR(MakeDirs(dir));
  const std::string manifest_path = absl::StrCat(dir, "/", kManifestName);
  struct stat st;
  if (::stat(manifest_path.c_str(), &st) == 0) {
    if (!options.overwrite) {
      return absl::AlreadyExistsError(
          absl::StrCat(manifest_path, " exists: ", dir, " already holds a dataset (pass overwrite to replace it)"));
    }
    if (::unlink(manifest_path.c_str()) != 0) {
      return absl::InternalError(absl::StrCat("cannot remove ", manifest_path, ": ", std::strerror(errno)));
    }
  }
  auto state = std::make_unique<State>();
  state->dir = dir;
  state->layout = RecordLayout::For(schema);
  state->steps_per_shard =
      std::max<int64_t>(1, (options.max_shard_bytes - kShardHeaderBytes) / state->layout.record_bytes);
  state->schema = schema;
  state->options = options;
  state->manifest.schema = std::move(schema);
  state->manifest.provenance = std::move(provenance);
  state->manifest.record_bytes = state->layout.record_bytes;
  state->hash = XXH3_createState();
  state->record.assign(static_cast<size_t>(state->layout.record_bytes), '\0');
  return std::unique_ptr<DatasetWriter>(new DatasetWriter(std::move(state)));
}

absl::Status DatasetWriter::BeginLog(const std::string& name) {
  State& s = *state_;
  if (s.finished) return absl::FailedPreconditionError(absl::StrCat(s.dir, ": BeginLog after Finish"));
  if (s.log_open) {
    return absl::FailedPreconditionError(
        absl::StrCat(s.dir, ": BeginLog(\"", name, "\") while log \"", s.log.name, "\" is open"));
  }
  if (name.empty() || !s.log_names.insert(name).second) {
    return absl::InvalidArgumentError(absl::StrCat(s.dir, ": log name \"", name, "\" is empty or already used"));
  }
  s.log = LogInfo();
  s.log.name = name;
  s.log_open = true;
  return absl::OkStatus();
}

absl::Status DatasetWriter::AddStep(const StepFrames& step) {
  State& s = *state_;
  if (!s.log_open) return absl::FailedPreconditionError(absl::StrCat(s.dir, ": AddStep with no open log"));
  const RecordLayout& l = s.layout;
  const size_t cams = static_cast<size_t>(l.num_cameras);
  auto check_frames = [&](const std::vector<const uint8_t*>& frames, bool wanted, const char* what) -> absl::Status {
    const size_t expected = wanted ? cams : 0;
    if (frames.size() != expected) {
      return absl::InvalidArgumentError(
          absl::StrCat(s.Where(), ": ", frames.size(), " ", what, " frames, expected ", expected));
    }
    for (size_t c = 0; c < frames.size(); ++c) {
      if (frames[c] == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat(s.Where(), ": ", what, " frame of camera \"", s.schema.cameras[c], "\" is null"));
      }
    }
    return absl::OkStatus();
  };
  RETURN_IF_ERROR(check_frames(step.gray, true, "gray"));
  RETURN_IF_ERROR(check_frames(step.rgb, s.schema.rgb, "rgb"));
  RETURN_IF_ERROR(check_frames(step.seg, s.schema.segmentation, "segmentation"));
  if (step.sensors.size() != static_cast<size_t>(l.num_sensors)) {
    return absl::InvalidArgumentError(
        absl::StrCat(s.Where(), ": ", step.sensors.size(), " sensor values, expected ", l.num_sensors));
  }
  for (size_t i = 0; i < step.sensors.size(); ++i) {
    if (!std::isfinite(step.sensors[i])) {
      return absl::InvalidArgumentError(absl::StrCat(s.Where(), ": sensor \"", s.schema.sensors[i], "\" is ",
                                                     step.sensors[i], ", expected a finite value"));
    }
  }

  char* rec = s.record.data();
  for (size_t c = 0; c < cams; ++c) {
    std::memcpy(rec + l.Gray(static_cast<int>(c)), step.gray[c], static_cast<size_t>(l.frame_bytes));
    if (s.schema.rgb) std::memcpy(rec + l.Rgb(static_cast<int>(c)), step.rgb[c], static_cast<size_t>(3 * l.frame_bytes));
    if (s.schema.segmentation) {
      std::memcpy(rec + l.Seg(static_cast<int>(c)), step.seg[c], static_cast<size_t>(l.frame_bytes));
    }
  }
  // float32 little-endian (the only byte order this project builds for).
  static_assert(sizeof(float) == 4, "float32 sensors");
  std::memcpy(rec + l.sensors_offset, step.sensors.data(), 4 * step.sensors.size());

  if (!s.shard.has_value()) RETURN_IF_ERROR(s.OpenShard());
  RETURN_IF_ERROR(s.WriteShardBytes(s.record));
  ++s.shard_info.num_steps;
  ++s.log.num_steps;
  if (s.shard_info.num_steps == s.steps_per_shard) RETURN_IF_ERROR(s.CloseShard());
  return absl::OkStatus();
}

absl::Status DatasetWriter::EndLog() {
  State& s = *state_;
  if (!s.log_open) return absl::FailedPreconditionError(absl::StrCat(s.dir, ": EndLog with no open log"));
  if (s.log.num_steps == 0) {
    return absl::FailedPreconditionError(absl::StrCat(s.dir, ": log \"", s.log.name, "\" has no steps"));
  }
  if (s.shard.has_value()) RETURN_IF_ERROR(s.CloseShard());
  s.manifest.total_steps += s.log.num_steps;
  s.manifest.logs.push_back(std::move(s.log));
  s.log = LogInfo();
  s.log_open = false;
  return absl::OkStatus();
}

absl::Status DatasetWriter::Finish() {
  State& s = *state_;
  if (s.finished) return absl::FailedPreconditionError(absl::StrCat(s.dir, ": Finish called twice"));
  if (s.log_open) {
    return absl::FailedPreconditionError(absl::StrCat(s.dir, ": Finish while log \"", s.log.name, "\" is open"));
  }
  RETURN_IF_ERROR(WriteFileAtomically(absl::StrCat(s.dir, "/", kManifestName), ManifestToJson(s.manifest)));
  s.finished = true;
  return absl::OkStatus();
}

}  // namespace carnet::data
