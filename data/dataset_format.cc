#include "data/dataset_format.h"

#include <cstring>
#include <limits>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/json_fields.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"

namespace carnet::data {
namespace {

using nlohmann::json;

void Put32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void Put64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint32_t Get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t Get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// A required member of a manifest object, read strictly (core/json_fields.h);
// a bad manifest is lost data, not a bad argument.
template <typename T>
absl::Status Field(const json& j, const std::string& key, const std::string& where, T* out) {
  const absl::Status s = JsonFields(j, where).Read(key, out, /*required=*/true);
  return s.ok() ? s : absl::DataLossError(s.message());
}

}  // namespace

RecordLayout RecordLayout::For(const DatasetSchema& schema) {
  RecordLayout l;
  l.frame_bytes = static_cast<int64_t>(schema.width) * schema.height;
  l.num_cameras = static_cast<int>(schema.cameras.size());
  l.num_sensors = static_cast<int>(schema.sensors.size());
  l.gray_offset = 0;
  l.rgb_offset = l.gray_offset + l.num_cameras * l.frame_bytes;
  l.seg_offset = l.rgb_offset + (schema.rgb ? 3 * l.num_cameras * l.frame_bytes : 0);
  l.sensors_offset = l.seg_offset + (schema.segmentation ? l.num_cameras * l.frame_bytes : 0);
  l.record_bytes = l.sensors_offset + 4 * static_cast<int64_t>(l.num_sensors);
  return l;
}

ShardHeader ShardHeader::For(const DatasetSchema& schema, uint32_t log_index, uint32_t shard_in_log,
                             uint64_t first_step) {
  ShardHeader h;
  h.width = schema.width;
  h.height = schema.height;
  h.num_cameras = static_cast<uint32_t>(schema.cameras.size());
  h.flags = (schema.rgb ? 1u : 0u) | (schema.segmentation ? 2u : 0u);
  h.num_sensors = static_cast<uint32_t>(schema.sensors.size());
  h.record_bytes = static_cast<uint64_t>(RecordLayout::For(schema).record_bytes);
  h.log_index = log_index;
  h.shard_in_log = shard_in_log;
  h.first_step = first_step;
  return h;
}

std::string ShardHeader::Encode() const {
  std::string out(kShardMagic, sizeof(kShardMagic));
  Put32(out, format_version);
  Put32(out, static_cast<uint32_t>(kShardHeaderBytes));
  Put32(out, width);
  Put32(out, height);
  Put32(out, num_cameras);
  Put32(out, flags);
  Put32(out, num_sensors);
  Put32(out, 0);
  Put64(out, record_bytes);
  Put32(out, log_index);
  Put32(out, shard_in_log);
  Put64(out, first_step);
  out.resize(kShardHeaderBytes, '\0');
  return out;
}

absl::StatusOr<ShardHeader> ShardHeader::Decode(const uint8_t* p, int64_t size, const std::string& file) {
  if (size < kShardHeaderBytes) {
    return absl::DataLossError(
        absl::StrCat(file, ": truncated shard: ", size, " bytes, shorter than its ", kShardHeaderBytes, "-byte header"));
  }
  if (std::memcmp(p, kShardMagic, sizeof(kShardMagic)) != 0) {
    return absl::DataLossError(absl::StrCat(file, ": not a carnet shard (bad magic; expected \"CARNETS1\")"));
  }
  ShardHeader h;
  h.format_version = Get32(p + 8);
  if (h.format_version != kShardFormatVersion) {
    return absl::DataLossError(absl::StrCat(file, ": shard format_version ", h.format_version, ", expected ",
                                            kShardFormatVersion));
  }
  const uint32_t header_bytes = Get32(p + 12);
  if (header_bytes != kShardHeaderBytes) {
    return absl::DataLossError(
        absl::StrCat(file, ": shard header_bytes ", header_bytes, ", expected ", kShardHeaderBytes));
  }
  h.width = Get32(p + 16);
  h.height = Get32(p + 20);
  h.num_cameras = Get32(p + 24);
  h.flags = Get32(p + 28);
  h.num_sensors = Get32(p + 32);
  h.record_bytes = Get64(p + 40);
  h.log_index = Get32(p + 48);
  h.shard_in_log = Get32(p + 52);
  h.first_step = Get64(p + 56);
  return h;
}

absl::Status ValidateSchema(const DatasetSchema& s) {
  // Bounds keep every record size and offset far from int64 overflow.
  if (s.width <= 0 || s.height <= 0 || s.width > kMaxImageSide || s.height > kMaxImageSide) {
    return absl::InvalidArgumentError(absl::StrCat("schema: image size ", s.width, "x", s.height,
                                                   " must be positive and at most ", kMaxImageSide));
  }
  if (s.cameras.size() > kMaxCameras || s.sensors.size() > kMaxSensors) {
    return absl::InvalidArgumentError(absl::StrCat("schema: ", s.cameras.size(), " cameras and ", s.sensors.size(),
                                                   " sensors; at most ", kMaxCameras, " and ", kMaxSensors));
  }
  if (s.cameras.empty()) return absl::InvalidArgumentError("schema: cameras is empty; at least one camera is needed");
  std::set<std::string> seen;
  for (const auto& c : s.cameras) {
    if (c.empty() || !seen.insert(c).second) {
      return absl::InvalidArgumentError(absl::StrCat("schema: camera name \"", c, "\" is empty or repeated"));
    }
  }
  seen.clear();
  for (const auto& c : s.sensors) {
    if (c.empty() || !seen.insert(c).second) {
      return absl::InvalidArgumentError(absl::StrCat("schema: sensor name \"", c, "\" is empty or repeated"));
    }
  }
  return absl::OkStatus();
}

std::string ShardFileName(int64_t index) { return absl::StrFormat("shard_%06d.bin", index); }

std::string HashToHex(uint64_t hash) { return absl::StrFormat("%016x", hash); }

absl::StatusOr<uint64_t> HexToHash(const std::string& hex) {
  if (hex.size() != 16) return absl::InvalidArgumentError(absl::StrCat("checksum \"", hex, "\" is not 16 hex digits"));
  uint64_t v = 0;
  for (char c : hex) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else return absl::InvalidArgumentError(absl::StrCat("checksum \"", hex, "\" is not lowercase hex"));
    v = (v << 4) | static_cast<uint64_t>(d);
  }
  return v;
}

std::string ManifestToJson(const Manifest& m) {
  json details = json::object();
  if (!m.provenance.details_json.empty()) details = json::parse(m.provenance.details_json);
  json logs = json::array();
  for (const auto& log : m.logs) {
    json shards = json::array();
    for (const auto& s : log.shards) {
      shards.push_back({{"file", s.file},
                        {"first_step", s.first_step},
                        {"num_steps", s.num_steps},
                        {"bytes", s.bytes},
                        {"xxh3_64", HashToHex(s.xxh3_64)}});
    }
    logs.push_back({{"name", log.name}, {"num_steps", log.num_steps}, {"shards", shards}});
  }
  json j = {
      {"format", "carnet_dataset"},
      {"schema_version", m.schema_version},
      {"schema",
       {{"width", m.schema.width},
        {"height", m.schema.height},
        {"cameras", m.schema.cameras},
        {"rgb", m.schema.rgb},
        {"segmentation", m.schema.segmentation},
        {"sensors", m.schema.sensors}}},
      {"record_bytes", m.record_bytes},
      {"total_steps", m.total_steps},
      {"provenance", {{"source", m.provenance.source}, {"details", details}, {"seed", m.provenance.seed}}},
      {"logs", logs},
  };
  return j.dump(1) + "\n";
}

absl::StatusOr<Manifest> ManifestFromJson(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": not valid JSON: ", e.what()));
  }
  Manifest m;
  std::string format;
  RETURN_IF_ERROR(Field(j, "format", path, &format));
  if (format != "carnet_dataset") {
    return absl::DataLossError(absl::StrCat(path, ": format \"", format, "\", expected \"carnet_dataset\""));
  }
  RETURN_IF_ERROR(Field(j, "schema_version", path, &m.schema_version));
  if (m.schema_version != kSchemaVersion) {
    return absl::DataLossError(
        absl::StrCat(path, ": schema_version ", m.schema_version, ", this reader knows ", kSchemaVersion));
  }
  const std::string schema_where = absl::StrCat(path, ": schema");
  json schema;
  RETURN_IF_ERROR(Field(j, "schema", path, &schema));
  RETURN_IF_ERROR(Field(schema, "width", schema_where, &m.schema.width));
  RETURN_IF_ERROR(Field(schema, "height", schema_where, &m.schema.height));
  RETURN_IF_ERROR(Field(schema, "cameras", schema_where, &m.schema.cameras));
  RETURN_IF_ERROR(Field(schema, "rgb", schema_where, &m.schema.rgb));
  RETURN_IF_ERROR(Field(schema, "segmentation", schema_where, &m.schema.segmentation));
  RETURN_IF_ERROR(Field(schema, "sensors", schema_where, &m.schema.sensors));
  if (absl::Status s = ValidateSchema(m.schema); !s.ok()) return absl::DataLossError(absl::StrCat(path, ": ", s.message()));

  RETURN_IF_ERROR(Field(j, "record_bytes", path, &m.record_bytes));
  const int64_t expected_record = RecordLayout::For(m.schema).record_bytes;
  if (m.record_bytes != expected_record) {
    return absl::DataLossError(absl::StrCat(path, ": record_bytes ", m.record_bytes, ", but the schema gives ",
                                            expected_record));
  }
  RETURN_IF_ERROR(Field(j, "total_steps", path, &m.total_steps));

  const std::string prov_where = absl::StrCat(path, ": provenance");
  json prov;
  RETURN_IF_ERROR(Field(j, "provenance", path, &prov));
  RETURN_IF_ERROR(Field(prov, "source", prov_where, &m.provenance.source));
  RETURN_IF_ERROR(Field(prov, "seed", prov_where, &m.provenance.seed));
  json details;
  RETURN_IF_ERROR(Field(prov, "details", prov_where, &details));
  m.provenance.details_json = details.dump();

  json logs;
  RETURN_IF_ERROR(Field(j, "logs", path, &logs));
  if (!logs.is_array()) return absl::DataLossError(absl::StrCat(path, ": logs is not an array"));
  int64_t total = 0;
  std::set<std::string> names, files;
  for (size_t li = 0; li < logs.size(); ++li) {
    const std::string where = absl::StrCat(path, ": logs[", li, "]");
    LogInfo log;
    RETURN_IF_ERROR(Field(logs[li], "name", where, &log.name));
    RETURN_IF_ERROR(Field(logs[li], "num_steps", where, &log.num_steps));
    json shards;
    RETURN_IF_ERROR(Field(logs[li], "shards", where, &shards));
    if (!names.insert(log.name).second) {
      return absl::DataLossError(absl::StrCat(where, ": log name \"", log.name, "\" is repeated"));
    }
    if (!shards.is_array()) return absl::DataLossError(absl::StrCat(where, ": shards is not an array"));
    int64_t next_step = 0;
    for (size_t si = 0; si < shards.size(); ++si) {
      const std::string swhere = absl::StrCat(where, " (", log.name, ") shards[", si, "]");
      ShardInfo s;
      RETURN_IF_ERROR(Field(shards[si], "file", swhere, &s.file));
      RETURN_IF_ERROR(Field(shards[si], "first_step", swhere, &s.first_step));
      RETURN_IF_ERROR(Field(shards[si], "num_steps", swhere, &s.num_steps));
      RETURN_IF_ERROR(Field(shards[si], "bytes", swhere, &s.bytes));
      std::string hex;
      RETURN_IF_ERROR(Field(shards[si], "xxh3_64", swhere, &hex));
      absl::StatusOr<uint64_t> hash = HexToHash(hex);
      if (!hash.ok()) return absl::DataLossError(absl::StrCat(swhere, ": ", hash.status().message()));
      s.xxh3_64 = *hash;
      if (s.file.empty() || s.file.find('/') != std::string::npos || !files.insert(s.file).second) {
        return absl::DataLossError(absl::StrCat(swhere, ": file \"", s.file, "\" is empty, has a '/' or is repeated"));
      }
      if (s.num_steps > (std::numeric_limits<int64_t>::max() - kShardHeaderBytes) / m.record_bytes ||
          s.num_steps > std::numeric_limits<int64_t>::max() - next_step) {
        return absl::DataLossError(absl::StrCat(swhere, ": num_steps ", s.num_steps, " is impossibly large"));
      }
      if (s.first_step != next_step || s.num_steps <= 0) {
        return absl::DataLossError(absl::StrCat(swhere, ": steps [", s.first_step, ", +", s.num_steps,
                                                ") do not continue the log at step ", next_step));
      }
      const int64_t expected_bytes = kShardHeaderBytes + s.num_steps * m.record_bytes;
      if (s.bytes != expected_bytes) {
        return absl::DataLossError(absl::StrCat(swhere, ": bytes ", s.bytes, ", but ", s.num_steps, " steps of ",
                                                m.record_bytes, " bytes need ", expected_bytes));
      }
      next_step += s.num_steps;
      log.shards.push_back(std::move(s));
    }
    if (next_step != log.num_steps) {
      return absl::DataLossError(
          absl::StrCat(where, " (", log.name, "): num_steps ", log.num_steps, " but its shards hold ", next_step));
    }
    if (log.num_steps > std::numeric_limits<int64_t>::max() - total) {
      return absl::DataLossError(absl::StrCat(where, ": num_steps ", log.num_steps, " overflows the total"));
    }
    total += log.num_steps;
    m.logs.push_back(std::move(log));
  }
  if (total != m.total_steps) {
    return absl::DataLossError(absl::StrCat(path, ": total_steps ", m.total_steps, " but the logs hold ", total));
  }
  return m;
}

}  // namespace carnet::data
