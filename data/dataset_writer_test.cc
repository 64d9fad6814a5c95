#include "data/dataset_writer.h"

#include <dirent.h>
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <cstdlib>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "data/dataset_format.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "xxhash.h"

namespace carnet::data {
namespace {

std::set<std::string> Files(const std::string& dir) {
  std::set<std::string> out;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") out.insert(n);
  }
  closedir(d);
  return out;
}

DatasetSchema TinySchema() {
  DatasetSchema s;
  s.width = 4;
  s.height = 3;
  s.cameras = {"front", "rear"};
  s.rgb = true;
  s.segmentation = true;
  s.sensors = {"throttle", "steer", "brake", "speed"};
  return s;
}

// Deterministic frame bytes: distinct per (step, camera, kind).
std::vector<uint8_t> Pattern(int step, int camera, int kind, size_t n) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(step * 31 + camera * 7 + kind * 101 + i);
  return v;
}

TEST(DatasetWriterTest, WritesShardsAndManifestWithExactLayout) {
  const std::string dir = TestTempDir("writer_layout");
  const DatasetSchema schema = TinySchema();
  const RecordLayout layout = RecordLayout::For(schema);
  ASSERT_EQ(layout.record_bytes, 2 * 12 + 2 * 36 + 2 * 12 + 16);
  WriterOptions options;
  options.max_shard_bytes = kShardHeaderBytes + 3 * layout.record_bytes;  // 3 steps per shard
  auto writer = DatasetWriter::Create(dir, schema, {"synthetic", R"({"what":"test"})", 42}, options);
  ASSERT_TRUE(writer.ok()) << writer.status();
  const int steps[2] = {7, 2};
  for (int log = 0; log < 2; ++log) {
    ASSERT_TRUE((*writer)->BeginLog(absl::StrCat("log", log)).ok());
    for (int t = 0; t < steps[log]; ++t) {
      std::vector<std::vector<uint8_t>> keep;
      StepFrames f;
      for (int c = 0; c < 2; ++c) {
        keep.push_back(Pattern(t, c, 0, 12));
        f.gray.push_back(keep.back().data());
        keep.push_back(Pattern(t, c, 1, 36));
        f.rgb.push_back(keep.back().data());
        keep.push_back(Pattern(t, c, 2, 12));
        f.seg.push_back(keep.back().data());
      }
      f.sensors = {0.5f * t, -0.25f, 1.0f, 3.0f + log};
      ASSERT_TRUE((*writer)->AddStep(f).ok());
    }
    // No manifest until Finish: a reader sees no dataset yet.
    EXPECT_EQ(Files(dir).count(kManifestName), 0u);
    ASSERT_TRUE((*writer)->EndLog().ok());
  }
  ASSERT_TRUE((*writer)->Finish().ok());

  // 7 steps -> shards of 3,3,1; 2 steps -> one shard. No temporaries left.
  EXPECT_EQ(Files(dir), (std::set<std::string>{"manifest.json", "shard_000000.bin", "shard_000001.bin",
                                               "shard_000002.bin", "shard_000003.bin"}));
  auto text = ReadFile(dir + "/manifest.json");
  ASSERT_TRUE(text.ok());
  auto manifest = ManifestFromJson(*text, dir + "/manifest.json");
  ASSERT_TRUE(manifest.ok()) << manifest.status();
  EXPECT_EQ(manifest->total_steps, 9);
  EXPECT_EQ(manifest->provenance.seed, 42u);
  EXPECT_EQ(manifest->provenance.source, "synthetic");
  EXPECT_EQ(nlohmann::json::parse(manifest->provenance.details_json)["what"], "test");
  ASSERT_EQ(manifest->logs.size(), 2u);
  EXPECT_EQ(manifest->logs[0].shards.size(), 3u);
  EXPECT_EQ(manifest->logs[0].shards[2].first_step, 6);
  EXPECT_EQ(manifest->logs[0].shards[2].num_steps, 1);
  for (const auto& log : manifest->logs) {
    for (const auto& shard : log.shards) {
      auto bytes = ReadFile(dir + "/" + shard.file);
      ASSERT_TRUE(bytes.ok());
      EXPECT_EQ(static_cast<int64_t>(bytes->size()), shard.bytes);
      EXPECT_EQ(XXH3_64bits(bytes->data(), bytes->size()), shard.xxh3_64);
    }
  }
  // Step 4 of log0 = step 1 of its second shard: check bytes at their offsets.
  auto shard1 = ReadFile(dir + "/shard_000001.bin");
  ASSERT_TRUE(shard1.ok());
  const uint8_t* rec = reinterpret_cast<const uint8_t*>(shard1->data()) + kShardHeaderBytes + layout.record_bytes;
  EXPECT_EQ(std::vector<uint8_t>(rec + layout.Rgb(1), rec + layout.Rgb(1) + 36), Pattern(4, 1, 1, 36));
  EXPECT_EQ(std::vector<uint8_t>(rec + layout.Seg(0), rec + layout.Seg(0) + 12), Pattern(4, 0, 2, 12));
  float sensors[4];
  std::memcpy(sensors, rec + layout.sensors_offset, 16);
  EXPECT_EQ(sensors[0], 2.0f);
  EXPECT_EQ(sensors[3], 3.0f);
  auto header = ShardHeader::Decode(reinterpret_cast<const uint8_t*>(shard1->data()), 64, "s");
  ASSERT_TRUE(header.ok());
  EXPECT_EQ(header->first_step, 3u);
  EXPECT_EQ(header->shard_in_log, 1u);
  EXPECT_EQ(header->flags, 3u);

  // A second writer on the same directory refuses unless told to overwrite.
  auto again = DatasetWriter::Create(dir, schema, {"synthetic", "", 1});
  EXPECT_EQ(again.status().code(), absl::StatusCode::kAlreadyExists);
  WriterOptions overwrite;
  overwrite.overwrite = true;
  auto replaced = DatasetWriter::Create(dir, schema, {"synthetic", "", 1}, overwrite);
  ASSERT_TRUE(replaced.ok());
  EXPECT_EQ(Files(dir).count(kManifestName), 0u);  // old manifest gone before new shards appear
}

TEST(DatasetWriterTest, RejectsBadStepsNamingLogStepAndField) {
  DatasetSchema schema;
  schema.width = 2;
  schema.height = 2;
  schema.cameras = {"front"};
  schema.sensors = {"throttle", "steer"};
  auto writer = DatasetWriter::Create(TestTempDir("writer_errors"), schema, {"synthetic", "", 0});
  ASSERT_TRUE(writer.ok());
  const uint8_t frame[4] = {1, 2, 3, 4};
  EXPECT_FALSE((*writer)->AddStep({{frame}, {}, {}, {0, 0}}).ok());  // no open log
  ASSERT_TRUE((*writer)->BeginLog("ep0").ok());
  EXPECT_EQ((*writer)->BeginLog("ep1").code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*writer)->AddStep({{frame}, {}, {}, {0.5f, 0.1f}}).ok());

  absl::Status nan = (*writer)->AddStep({{frame}, {}, {}, {0.5f, std::nanf("")}});
  EXPECT_EQ(nan.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(nan.message().find("log \"ep0\" step 1: sensor \"steer\" is nan"), std::string::npos) << nan;
  absl::Status missing = (*writer)->AddStep({{frame}, {}, {}, {0.5f}});
  EXPECT_NE(missing.message().find("1 sensor values, expected 2"), std::string::npos) << missing;
  absl::Status rgb = (*writer)->AddStep({{frame}, {frame}, {}, {0.5f, 0.f}});
  EXPECT_NE(rgb.message().find("1 rgb frames, expected 0"), std::string::npos) << rgb;
  absl::Status null = (*writer)->AddStep({{nullptr}, {}, {}, {0.5f, 0.f}});
  EXPECT_NE(null.message().find("gray frame of camera \"front\" is null"), std::string::npos) << null;
  EXPECT_EQ((*writer)->steps_in_current_log(), 1);  // rejected steps wrote nothing

  EXPECT_EQ((*writer)->Finish().code(), absl::StatusCode::kFailedPrecondition);  // log still open
  ASSERT_TRUE((*writer)->EndLog().ok());
  EXPECT_EQ((*writer)->BeginLog("ep0").code(), absl::StatusCode::kInvalidArgument);  // name reused
  ASSERT_TRUE((*writer)->BeginLog("empty").ok());
  EXPECT_EQ((*writer)->EndLog().code(), absl::StatusCode::kFailedPrecondition);  // no steps
}

TEST(DatasetWriterTest, RejectsBadSchemas) {
  DatasetSchema s = TinySchema();
  s.cameras = {"front", "front"};
  EXPECT_EQ(DatasetWriter::Create(TestTempDir("bad1"), s, {}).status().code(), absl::StatusCode::kInvalidArgument);
  s = TinySchema();
  s.width = 0;
  EXPECT_EQ(DatasetWriter::Create(TestTempDir("bad2"), s, {}).status().code(), absl::StatusCode::kInvalidArgument);
  s = TinySchema();
  s.cameras.clear();
  EXPECT_EQ(DatasetWriter::Create(TestTempDir("bad3"), s, {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DatasetWriter::Create(TestTempDir("bad4"), TinySchema(), {"x", "[1,2]", 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace carnet::data
