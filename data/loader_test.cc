#include "data/loader.h"

#include <ATen/ATen.h>

#include <cstdio>
#include <cstdlib>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/testing.h"
#include "data/synthetic.h"
#include "gtest/gtest.h"

namespace carnet::data {
namespace {

SyntheticOptions Options() {
  SyntheticOptions o;
  o.num_logs = 3;
  o.steps_per_log = 30;
  o.width = 8;
  o.height = 8;
  o.cameras = {"front", "rear"};
  o.writer.overwrite = true;
  o.writer.max_shard_bytes = 2000;  // several shards per log
  return o;
}

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestTempDir("loader");
    ASSERT_TRUE(WriteSyntheticDataset(dir_, Options()).ok());
    auto ds = Dataset::Open(dir_);
    ASSERT_TRUE(ds.ok());
    ds_ = std::move(*ds);
    auto w = MakeWindows(ds_->LogLengths(), {0, 1, 2}, {}, /*camera=*/1);
    ASSERT_TRUE(w.ok());
    windows_ = *w;  // 3 * (30 - 16) = 42
  }
  std::unique_ptr<Loader> Make(LoaderOptions o) {
    auto l = Loader::Create(*ds_, windows_, o);
    EXPECT_TRUE(l.ok()) << l.status();
    return l.ok() ? std::move(*l) : nullptr;
  }
  std::string dir_;
  std::unique_ptr<Dataset> ds_;
  std::vector<Window> windows_;
};

TEST_F(LoaderTest, BatchHoldsTheWindowsFramesSensorsAndLabels) {
  LoaderOptions o;
  o.batch_size = 4;
  o.seed = 11;
  auto loader = Make(o);
  ASSERT_EQ(loader->batches_per_epoch(), 10);  // 42 / 4, last 2 dropped
  auto batch = loader->Next();
  ASSERT_TRUE(batch.ok()) << batch.status();
  ASSERT_EQ(batch->frames.sizes(), (std::vector<int64_t>{4, 5, 1, 8, 8}));
  ASSERT_EQ(batch->sensors.sizes(), (std::vector<int64_t>{4, 5, 4}));
  ASSERT_EQ(batch->labels.sizes(), (std::vector<int64_t>{4}));
  EXPECT_EQ(batch->frames.scalar_type(), at::kFloat);
  EXPECT_LE(batch->frames.max().item<float>(), 1.0f);
  EXPECT_GE(batch->frames.min().item<float>(), 0.0f);
  const SyntheticOptions so = Options();
  for (int i = 0; i < 4; ++i) {
    const Window& w = batch->windows[i];
    EXPECT_EQ(w.camera, 1);
    for (int k = 0; k < 5; ++k) {
      const int64_t step = w.first_step + 4 * k;
      const std::vector<uint8_t> expected = SyntheticGrayFrame(so, w.log, static_cast<int>(step), 1);
      for (int p = 0; p < 64; ++p) {
        ASSERT_EQ(batch->frames[i][k][0][p / 8][p % 8].item<float>(), static_cast<float>(expected[p]) / 255.0f);
      }
      float s[4];
      ASSERT_TRUE(ds_->ReadSensors(w.log, step, s).ok());
      for (int c = 0; c < 4; ++c) EXPECT_EQ(batch->sensors[i][k][c].item<float>(), s[c]);
      if (k == 4) {
        EXPECT_EQ(batch->labels[i].item<int64_t>(), ActionClass(s[0], s[1], s[2]));
      }
    }
  }
}

TEST_F(LoaderTest, EachEpochIsAPermutationAndEpochsDiffer) {
  LoaderOptions o;
  o.batch_size = 5;
  o.drop_last = false;  // 42 = 8 * 5 + 2
  o.seed = 3;
  auto loader = Make(o);
  ASSERT_EQ(loader->batches_per_epoch(), 9);
  std::vector<std::vector<Window>> epochs(2);
  for (int e = 0; e < 2; ++e) {
    for (int k = 0; k < 9; ++k) {
      auto b = loader->Next();
      ASSERT_TRUE(b.ok());
      EXPECT_EQ(b->epoch, e);
      EXPECT_EQ(b->index_in_epoch, k);
      EXPECT_EQ(b->frames.size(0), k == 8 ? 2 : 5);
      epochs[e].insert(epochs[e].end(), b->windows.begin(), b->windows.end());
    }
  }
  for (const auto& ep : epochs) {
    std::set<std::tuple<int, int, int64_t>> seen;
    for (const Window& w : ep) seen.insert({w.log, w.camera, w.first_step});
    EXPECT_EQ(seen.size(), 42u);
  }
  EXPECT_FALSE(epochs[0] == epochs[1]);
  EXPECT_FALSE(epochs[0] == windows_);  // shuffled
}

TEST_F(LoaderTest, OrderIsBitwiseReproducibleForAnyThreadCount) {
  LoaderOptions o;
  o.batch_size = 4;
  o.seed = 77;
  o.num_threads = 1;
  auto a = Make(o);
  o.num_threads = 3;
  o.prefetch_batches = 2;
  auto b = Make(o);
  for (int k = 0; k < 25; ++k) {  // crosses two epoch boundaries
    auto x = a->Next();
    auto y = b->Next();
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(x->windows, y->windows);
    EXPECT_TRUE(at::equal(x->frames, y->frames));
    EXPECT_TRUE(at::equal(x->sensors, y->sensors));
    EXPECT_TRUE(at::equal(x->labels, y->labels));
  }
}

TEST_F(LoaderTest, ResumesFromASavedPosition) {
  LoaderOptions o;
  o.batch_size = 4;
  o.seed = 5;
  auto a = Make(o);
  for (int k = 0; k < 13; ++k) ASSERT_TRUE(a->Next().ok());
  const int64_t saved = a->position();
  EXPECT_EQ(saved, 13);
  auto b = Make(o);
  ASSERT_TRUE(b->Seek(saved).ok());
  for (int k = 0; k < 5; ++k) {
    auto x = a->Next();
    auto y = b->Next();
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(x->position, y->position);
    EXPECT_EQ(x->windows, y->windows);
    EXPECT_TRUE(at::equal(x->frames, y->frames));
  }
  // Seeking back replays.
  ASSERT_TRUE(b->Seek(0).ok());
  auto c = Make(o);
  EXPECT_EQ(b->Next()->windows, c->Next()->windows);
}

TEST_F(LoaderTest, UnshuffledSingleFramesAndResize) {
  auto frames = MakeSingleFrames(ds_->LogLengths(), {2}, {0, 1});
  ASSERT_TRUE(frames.ok());
  LoaderOptions o;
  o.batch_size = 6;
  o.window.num_frames = 1;
  o.shuffle = false;
  o.out_width = 4;
  o.out_height = 4;
  auto loader = Loader::Create(*ds_, *frames, o);
  ASSERT_TRUE(loader.ok()) << loader.status();
  auto b = (*loader)->Next();
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->frames.sizes(), (std::vector<int64_t>{6, 1, 1, 4, 4}));
  EXPECT_EQ(b->windows[1], (Window{2, 1, 0}));  // in order: step 0 front, step 0 rear, ...
  EXPECT_EQ(b->windows[2], (Window{2, 0, 1}));
  // INTER_AREA 2x: each output pixel is the rounded mean of a 2x2 block.
  const std::vector<uint8_t> full = SyntheticGrayFrame(Options(), 2, 1, 0);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      const int sum = full[(2 * y) * 8 + 2 * x] + full[(2 * y) * 8 + 2 * x + 1] + full[(2 * y + 1) * 8 + 2 * x] +
                      full[(2 * y + 1) * 8 + 2 * x + 1];
      const float got = b->frames[2][0][0][y][x].item<float>() * 255.0f;
      EXPECT_NEAR(got, sum / 4.0f, 0.51f) << y << "," << x;
    }
  }
}

TEST_F(LoaderTest, RejectsSamplesOutsideTheDataset) {
  std::vector<Window> bad = {{0, 0, 14}};  // frames 14..30, log has 30 steps
  auto l = Loader::Create(*ds_, bad, LoaderOptions());
  EXPECT_EQ(l.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(l.status().message().find("steps 14..30"), std::string::npos) << l.status();
  LoaderOptions o;
  o.sensors = {"throttle", "gear"};
  EXPECT_EQ(Loader::Create(*ds_, windows_, o).status().code(), absl::StatusCode::kNotFound);
  LoaderOptions big;
  big.batch_size = 100;
  EXPECT_FALSE(Loader::Create(*ds_, windows_, big).ok());  // no full batch
}

TEST_F(LoaderTest, ReadErrorsReachTheCaller) {
  // Corrupt a byte of the first shard of log 0; batches touching it fail.
  std::FILE* f = std::fopen((dir_ + "/shard_000000.bin").c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  std::fseek(f, 70, SEEK_SET);
  const int old = std::fgetc(f);
  std::fseek(f, 70, SEEK_SET);
  std::fputc(0x5A ^ old, f);
  std::fclose(f);
  auto ds = Dataset::Open(dir_);
  ASSERT_TRUE(ds.ok());
  LoaderOptions o;
  o.batch_size = 42;
  auto loader = Loader::Create(**ds, windows_, o);
  ASSERT_TRUE(loader.ok());
  auto b = (*loader)->Next();
  EXPECT_EQ(b.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(b.status().message().find("shard_000000.bin (log \"log_0\""), std::string::npos) << b.status();
}

}  // namespace
}  // namespace carnet::data
