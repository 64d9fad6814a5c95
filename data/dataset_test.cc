#include "data/dataset.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "data/synthetic.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "xxhash.h"

namespace carnet::data {
namespace {

using ::testing::HasSubstr;

SyntheticOptions Small() {
  SyntheticOptions o;
  o.num_logs = 3;
  o.steps_per_log = 10;
  o.width = 8;
  o.height = 6;
  o.cameras = {"front", "left"};
  o.rgb = true;
  o.segmentation = true;
  o.writer.max_shard_bytes = kShardHeaderBytes + 4 * RecordLayout::For({8, 6, {"a", "b"}, true, true, {"1", "2", "3", "4"}}).record_bytes;
  return o;
}

// A fresh copy of the small dataset in its own directory.
std::string MakeSmall(const std::string& name) {
  const std::string dir = TestTempDir(name);
  SyntheticOptions o = Small();
  o.writer.overwrite = true;
  EXPECT_TRUE(WriteSyntheticDataset(dir, o).ok());
  return dir;
}

void PatchFile(const std::string& path, long offset, const void* bytes, size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  std::fseek(f, offset, SEEK_SET);
  ASSERT_EQ(std::fwrite(bytes, 1, n, f), n);
  std::fclose(f);
}

nlohmann::json ReadManifest(const std::string& dir) {
  return nlohmann::json::parse(*ReadFile(dir + "/manifest.json"));
}
void WriteManifest(const std::string& dir, const nlohmann::json& j) {
  ASSERT_TRUE(WriteFileAtomically(dir + "/manifest.json", j.dump()).ok());
}

TEST(DatasetTest, RoundTripIsBitwise) {
  const std::string dir = MakeSmall("roundtrip");
  auto ds = Dataset::Open(dir);
  ASSERT_TRUE(ds.ok()) << ds.status();
  const Dataset& d = **ds;
  EXPECT_EQ(d.num_logs(), 3);
  EXPECT_EQ(d.total_steps(), 30);
  EXPECT_EQ(d.log(1).name, "log_1");
  EXPECT_EQ(d.log(1).shards.size(), 3u);  // 4 + 4 + 2 steps
  EXPECT_EQ(*d.CameraIndex("left"), 1);
  EXPECT_EQ(*d.SensorIndex("brake"), 2);
  EXPECT_EQ(d.CameraIndex("rear").status().code(), absl::StatusCode::kNotFound);
  const SyntheticOptions o = Small();
  for (int log = 0; log < 3; ++log) {
    for (int t = 0; t < 10; ++t) {
      for (int c = 0; c < 2; ++c) {
        std::vector<uint8_t> gray(48), rgb(144), seg(48);
        ASSERT_TRUE(d.ReadGray(log, t, c, gray.data()).ok());
        ASSERT_TRUE(d.ReadRgb(log, t, c, rgb.data()).ok());
        ASSERT_TRUE(d.ReadSeg(log, t, c, seg.data()).ok());
        const std::vector<uint8_t> expected = SyntheticGrayFrame(o, log, t, c);
        EXPECT_EQ(gray, expected);
        for (size_t i = 0; i < 48; ++i) {
          EXPECT_EQ(rgb[3 * i + 1], static_cast<uint8_t>(255 - expected[i]));
          EXPECT_EQ(seg[i], expected[i] % 8);
        }
      }
      float s[4];
      ASSERT_TRUE(d.ReadSensors(log, t, s).ok());
      EXPECT_TRUE(s[0] == 0.0f || s[0] == 1.0f);
      EXPECT_TRUE(s[1] == -0.2f || s[1] == 0.0f || s[1] == 0.2f);
      EXPECT_TRUE(s[2] == 0.0f || s[2] == 0.375f);
    }
  }
  EXPECT_TRUE(d.VerifyAll().ok());
  std::vector<uint8_t> buf(48);
  EXPECT_EQ(d.ReadGray(0, 10, 0, buf.data()).code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(d.ReadGray(3, 0, 0, buf.data()).code(), absl::StatusCode::kOutOfRange);
}

TEST(DatasetTest, WritingTheSameDataTwiceGivesTheSameFiles) {
  const std::string a = MakeSmall("same_a"), b = MakeSmall("same_b");
  EXPECT_EQ(*ReadFile(a + "/manifest.json"), *ReadFile(b + "/manifest.json"));
  EXPECT_EQ(*ReadFile(a + "/shard_000004.bin"), *ReadFile(b + "/shard_000004.bin"));
}

TEST(DatasetTest, UnfinishedDatasetIsNotADataset) {
  const std::string dir = TestTempDir("unfinished");
  DatasetSchema schema{4, 4, {"front"}, false, false, {"throttle"}};
  auto w = DatasetWriter::Create(dir, schema, {"synthetic", "", 0});
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->BeginLog("a").ok());
  uint8_t frame[16] = {};
  ASSERT_TRUE((*w)->AddStep({{frame}, {}, {}, {0.f}}).ok());
  ASSERT_TRUE((*w)->EndLog().ok());
  auto ds = Dataset::Open(dir);  // no Finish: no manifest
  EXPECT_EQ(ds.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(ds.status().message()), HasSubstr("not a dataset (or not finished)"));
}

TEST(DatasetTest, TruncatedShardFailsOpen) {
  const std::string dir = MakeSmall("truncated");
  const std::string shard = dir + "/shard_000001.bin";
  const int64_t size = static_cast<int64_t>(ReadFile(shard)->size());
  ASSERT_EQ(::truncate(shard.c_str(), size - 5), 0);
  auto ds = Dataset::Open(dir);
  EXPECT_EQ(ds.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(ds.status().message()),
              HasSubstr(absl::StrCat("shard_000001.bin (log \"log_0\", steps 4..7): truncated: ", size - 5,
                                     " bytes, the manifest expects ", size)));
}

TEST(DatasetTest, CorruptedShardFailsOnFirstReadAndVerify) {
  const std::string dir = MakeSmall("corrupted");
  const uint8_t junk = 0xAB;
  PatchFile(dir + "/shard_000005.bin", 100, &junk, 1);  // log_1, steps 8..9
  auto ds = Dataset::Open(dir);
  ASSERT_TRUE(ds.ok()) << ds.status();  // sizes and headers still match
  std::vector<uint8_t> buf(48);
  EXPECT_TRUE((*ds)->ReadGray(1, 7, 0, buf.data()).ok());  // another shard
  const absl::Status read = (*ds)->ReadGray(1, 9, 0, buf.data());
  EXPECT_EQ(read.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(read.message()), HasSubstr("shard_000005.bin (log \"log_1\", steps 8..9): corrupted: XXH3-64 is"));
  EXPECT_EQ((*ds)->ReadGray(1, 8, 1, buf.data()).code(), absl::StatusCode::kDataLoss);  // stays failed
  EXPECT_EQ((*ds)->VerifyAll().code(), absl::StatusCode::kDataLoss);
  // With first-read checks off the bytes are served; VerifyAll still finds it.
  auto unchecked = Dataset::Open(dir, {/*verify_on_first_read=*/false});
  ASSERT_TRUE(unchecked.ok());
  EXPECT_TRUE((*unchecked)->ReadGray(1, 9, 0, buf.data()).ok());
  EXPECT_THAT(std::string((*unchecked)->VerifyAll().message()), HasSubstr("corrupted"));
}

TEST(DatasetTest, ManifestMismatchesAreDetected) {
  {
    const std::string dir = MakeSmall("mismatch_missing");
    ASSERT_EQ(std::remove((dir + "/shard_000003.bin").c_str()), 0);
    auto ds = Dataset::Open(dir);
    EXPECT_THAT(std::string(ds.status().message()),
                HasSubstr("shard_000003.bin (log \"log_1\", steps 0..3): listed in"));
  }
  {
    const std::string dir = MakeSmall("mismatch_steps");
    nlohmann::json j = ReadManifest(dir);
    j["logs"][2]["num_steps"] = 11;
    WriteManifest(dir, j);
    auto ds = Dataset::Open(dir);
    EXPECT_EQ(ds.status().code(), absl::StatusCode::kDataLoss);
    EXPECT_THAT(std::string(ds.status().message()), HasSubstr("logs[2] (log_2): num_steps 11 but its shards hold 10"));
  }
  {
    const std::string dir = MakeSmall("mismatch_swapped");
    nlohmann::json j = ReadManifest(dir);
    std::swap(j["logs"][0]["shards"][0]["file"], j["logs"][1]["shards"][0]["file"]);
    WriteManifest(dir, j);
    auto ds = Dataset::Open(dir);
    EXPECT_THAT(std::string(ds.status().message()), HasSubstr("header says log 1 shard 0 first step 0, the manifest expects log 0"));
  }
  {
    const std::string dir = MakeSmall("mismatch_checksum");
    nlohmann::json j = ReadManifest(dir);
    j["logs"][0]["shards"][0]["xxh3_64"] = "0123456789abcdef";
    WriteManifest(dir, j);
    auto ds = Dataset::Open(dir);
    ASSERT_TRUE(ds.ok());
    EXPECT_THAT(std::string((*ds)->VerifyAll().message()), HasSubstr("the manifest expects 0123456789abcdef"));
  }
  {
    const std::string dir = MakeSmall("mismatch_schema");
    nlohmann::json j = ReadManifest(dir);
    j["schema"]["sensors"].erase(3);  // a sensor column missing from the schema
    WriteManifest(dir, j);
    auto ds = Dataset::Open(dir);
    EXPECT_THAT(std::string(ds.status().message()), HasSubstr("record_bytes 496, but the schema gives 492"));
  }
  // Shapes and sizes that once threw or overflowed (//data:dataset_fuzz).
  {
    const std::string dir = MakeSmall("mismatch_shards_type");
    nlohmann::json j = ReadManifest(dir);
    j["logs"][0]["shards"] = 7;
    WriteManifest(dir, j);
    EXPECT_THAT(std::string(Dataset::Open(dir).status().message()), HasSubstr("logs[0]: shards is not an array"));
  }
  {
    const std::string dir = MakeSmall("mismatch_huge_steps");
    nlohmann::json j = ReadManifest(dir);
    j["logs"][0]["shards"][0]["num_steps"] = int64_t{1} << 62;
    WriteManifest(dir, j);
    EXPECT_THAT(std::string(Dataset::Open(dir).status().message()), HasSubstr("is impossibly large"));
  }
  {
    const std::string dir = MakeSmall("mismatch_huge_image");
    nlohmann::json j = ReadManifest(dir);
    j["schema"]["width"] = 1 << 30;
    WriteManifest(dir, j);
    EXPECT_THAT(std::string(Dataset::Open(dir).status().message()),
                HasSubstr("schema: image size 1073741824x"));
  }
}

TEST(DatasetTest, WrongImageSizeIsDetected) {
  const std::string dir = MakeSmall("wrong_size");
  // Shard 2 claims 12x4 frames (same byte count as 8x6).
  const uint32_t w = 12, h = 4;
  PatchFile(dir + "/shard_000002.bin", 16, &w, 4);
  PatchFile(dir + "/shard_000002.bin", 20, &h, 4);
  auto ds = Dataset::Open(dir);
  EXPECT_EQ(ds.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(ds.status().message()),
              HasSubstr("shard_000002.bin (log \"log_0\", steps 8..9): wrong image size: frames are 12x4, the "
                        "manifest's schema expects 8x6"));
}

TEST(DatasetTest, NonFiniteSensorValueIsDetectedWithLogAndStep) {
  const std::string dir = MakeSmall("nan_sensor");
  const RecordLayout layout = RecordLayout::For((*Dataset::Open(dir))->schema());
  // log_2 step 5 = shard 7 (steps 4..7), record 1; sensor "brake" (column 2).
  const std::string shard = dir + "/shard_000007.bin";
  const float nan = std::nanf("");
  PatchFile(shard, kShardHeaderBytes + layout.record_bytes + layout.sensors_offset + 8, &nan, 4);
  // Re-sign the shard so only the NaN is wrong.
  const std::string bytes = *ReadFile(shard);
  nlohmann::json j = ReadManifest(dir);
  j["logs"][2]["shards"][1]["xxh3_64"] = HashToHex(XXH3_64bits(bytes.data(), bytes.size()));
  WriteManifest(dir, j);
  auto ds = Dataset::Open(dir);
  ASSERT_TRUE(ds.ok());
  float s[4];
  const absl::Status st = (*ds)->ReadSensors(2, 4, s);
  EXPECT_EQ(st.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(st.message()), HasSubstr("log \"log_2\" step 5: sensor \"brake\" is nan, expected a finite value"));
}

}  // namespace
}  // namespace carnet::data
