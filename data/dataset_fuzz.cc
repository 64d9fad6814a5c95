// Fuzz target: the dataset reader (data/dataset.h): the manifest parser, the
// shard headers and the step records. Input members: the files of a small
// dataset directory (manifest.json, shard_*.bin). Each input is read twice:
// as given, then with the manifest's shard sizes and checksums made to match
// the mutated shards, so mutations of a shard get past the checksum to the
// header and record checks behind it.
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/fuzz_target.h"
#include "data/dataset.h"
#include "data/dataset_writer.h"
#include "nlohmann/json.hpp"
#include "xxhash.h"

namespace carnet::data {
namespace {

// Opens and reads every step of every camera and sensor.
absl::Status ReadAll(const std::string& dir) {
  absl::StatusOr<std::unique_ptr<Dataset>> opened = Dataset::Open(dir);
  if (!opened.ok()) return opened.status();
  const Dataset& ds = **opened;
  const DatasetSchema& schema = ds.schema();
  std::vector<uint8_t> frame(static_cast<size_t>(ds.layout().frame_bytes) * 3);
  std::vector<float> sensors(schema.sensors.size());
  for (int l = 0; l < ds.num_logs(); ++l) {
    for (int s = 0; s < static_cast<int>(ds.log(l).shards.size()); ++s) {
      if (absl::Status st = ds.VerifyShard(l, s); !st.ok()) return st;
    }
    for (int64_t t = 0; t < ds.log(l).num_steps; ++t) {
      for (int c = 0; c < static_cast<int>(schema.cameras.size()); ++c) {
        if (absl::Status st = ds.ReadGray(l, t, c, frame.data()); !st.ok()) return st;
        if (schema.rgb) {
          if (absl::Status st = ds.ReadRgb(l, t, c, frame.data()); !st.ok()) return st;
        }
        if (schema.segmentation) {
          if (absl::Status st = ds.ReadSeg(l, t, c, frame.data()); !st.ok()) return st;
        }
      }
      if (absl::Status st = ds.ReadSensors(l, t, sensors.data()); !st.ok()) return st;
    }
  }
  return absl::OkStatus();
}

// The manifest with every listed shard's "bytes" and "xxh3_64" taken from
// the bundle's file of that name, or nullopt when it is not that shape.
std::optional<std::string> MatchingManifest(const fuzz::Bundle& input) {
  auto it = input.find(kManifestName);
  if (it == input.end()) return std::nullopt;
  nlohmann::json m = nlohmann::json::parse(it->second, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object() || !m.contains("logs") || !m["logs"].is_array()) return std::nullopt;
  for (auto& log : m["logs"]) {
    if (!log.is_object() || !log.contains("shards") || !log["shards"].is_array()) return std::nullopt;
    for (auto& shard : log["shards"]) {
      if (!shard.is_object() || !shard.contains("file") || !shard["file"].is_string()) return std::nullopt;
      auto file = input.find(shard["file"].get<std::string>());
      if (file == input.end()) return std::nullopt;
      shard["bytes"] = file->second.size();
      shard["xxh3_64"] = HashToHex(XXH3_64bits(file->second.data(), file->second.size()));
    }
  }
  return m.dump(2);
}

absl::Status Run(const fuzz::Bundle& input, const std::string& scratch) {
  const std::string as_given = scratch + "/as_given";
  if (absl::Status st = fuzz::WriteBundle(input, as_given); !st.ok()) return st;
  const absl::Status as_given_status = ReadAll(as_given);
  std::optional<std::string> matching = MatchingManifest(input);
  if (!matching.has_value()) return as_given_status;
  fuzz::Bundle fixed = input;
  fixed[kManifestName] = *matching;
  const std::string dir = scratch + "/checksums_match";
  if (absl::Status st = fuzz::WriteBundle(fixed, dir); !st.ok()) return st;
  // The deeper of the two reads: what the feedback should see.
  return ReadAll(dir);
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string& scratch) {
  std::vector<fuzz::Bundle> seeds;
  struct Kind {
    DatasetSchema schema;
    int64_t max_shard_bytes;
  };
  const Kind kinds[] = {
      // RGB and segmentation, two cameras, shards of two steps.
      {{4, 3, {"front", "left"}, true, true, {"speed", "steer"}}, 2 * (2 * 12 + 2 * 36 + 2 * 12 + 8)},
      {{5, 2, {"front"}, false, false, {"throttle"}}, 1 << 20},  // gray only, one shard per log
  };
  int n = 0;
  for (const Kind& kind : kinds) {
    const std::string dir = absl::StrCat(scratch, "/seed", n++);
    WriterOptions options;
    options.max_shard_bytes = kind.max_shard_bytes;
    absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
        DatasetWriter::Create(dir, kind.schema, {"synthetic", "{\"what\": \"fuzz seed\"}", 7}, options);
    if (!writer.ok()) return writer.status();
    const int64_t frame = kind.schema.width * kind.schema.height;
    const int cams = static_cast<int>(kind.schema.cameras.size());
    std::vector<uint8_t> gray(frame, 50), rgb(frame * 3, 120), seg(frame, 3);
    for (int log = 0; log < 2; ++log) {
      if (absl::Status st = (*writer)->BeginLog(absl::StrCat("log", log)); !st.ok()) return st;
      for (int t = 0; t < 3 + log; ++t) {
        StepFrames step;
        step.gray.assign(cams, gray.data());
        if (kind.schema.rgb) step.rgb.assign(cams, rgb.data());
        if (kind.schema.segmentation) step.seg.assign(cams, seg.data());
        for (size_t s = 0; s < kind.schema.sensors.size(); ++s) step.sensors.push_back(0.25f * t + s);
        if (absl::Status st = (*writer)->AddStep(step); !st.ok()) return st;
      }
      if (absl::Status st = (*writer)->EndLog(); !st.ok()) return st;
    }
    if (absl::Status st = (*writer)->Finish(); !st.ok()) return st;
    absl::StatusOr<fuzz::Bundle> bundle = fuzz::ReadBundleDir(dir);
    if (!bundle.ok()) return bundle.status();
    seeds.push_back(*std::move(bundle));
  }
  return seeds;
}

}  // namespace
}  // namespace carnet::data

carnet::fuzz::Target MakeTarget() { return {carnet::data::Run, carnet::data::Seeds}; }

CARNET_FUZZ_TARGET(MakeTarget)
