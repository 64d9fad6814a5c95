#include "data/synthetic.h"

#include <random>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"

namespace carnet::data {
namespace {

// A diagonal gradient that scrolls with the step; each (log, camera) has its
// own offset, so frames differ across logs, steps and cameras.
void FillGray(const SyntheticOptions& o, int log, int step, int camera, uint8_t* out) {
  const int shift = 13 * log + 50 * camera + 3 * step;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) out[y * o.width + x] = static_cast<uint8_t>(x + 2 * y + shift);
  }
}

}  // namespace

std::vector<uint8_t> SyntheticGrayFrame(const SyntheticOptions& options, int log, int step, int camera) {
  std::vector<uint8_t> frame(static_cast<size_t>(options.width) * options.height);
  FillGray(options, log, step, camera, frame.data());
  return frame;
}

absl::Status WriteSyntheticDataset(const std::string& dir, const SyntheticOptions& o) {
  DatasetSchema schema;
  schema.width = o.width;
  schema.height = o.height;
  schema.cameras = o.cameras;
  schema.rgb = o.rgb;
  schema.segmentation = o.segmentation;
  schema.sensors = {"throttle", "steer", "brake", "speed"};
  const nlohmann::json details = {{"num_logs", o.num_logs}, {"steps_per_log", o.steps_per_log}};
  ASSIGN_OR_RETURN(auto writer, DatasetWriter::Create(dir, schema, {"synthetic", details.dump(), o.seed}, o.writer));

  const size_t frame = static_cast<size_t>(o.width) * o.height;
  const size_t cams = o.cameras.size();
  std::vector<uint8_t> gray(cams * frame), rgb(o.rgb ? cams * 3 * frame : 0), seg(o.segmentation ? cams * frame : 0);
  SeedTree seeds(o.seed);
  for (int log = 0; log < o.num_logs; ++log) {
    RETURN_IF_ERROR(writer->BeginLog(absl::StrCat("log_", log)));
    std::mt19937_64 rng = seeds.Rng(absl::StrCat("synthetic/log_", log));
    float speed = 5.0f;
    int action = 4;
    for (int t = 0; t < o.steps_per_log; ++t) {
      if (t % 3 == 0) action = static_cast<int>(rng() % 9);  // hold each action 3 steps
      const float acc = std::vector<float>{-3.f, 0.f, 3.f}[action / 3];
      const float steer = std::vector<float>{-0.2f, 0.f, 0.2f}[action % 3];
      const float throttle = acc > 0 ? 1.0f : 0.0f;
      const float brake = acc < 0 ? 3.0f / 8.0f : 0.0f;
      speed = std::max(0.0f, speed + 0.1f * acc);
      StepFrames step;
      for (size_t c = 0; c < cams; ++c) {
        uint8_t* g = gray.data() + c * frame;
        FillGray(o, log, t, static_cast<int>(c), g);
        step.gray.push_back(g);
        if (o.rgb) {
          uint8_t* r = rgb.data() + c * 3 * frame;
          for (size_t i = 0; i < frame; ++i) {
            r[3 * i] = g[i];
            r[3 * i + 1] = static_cast<uint8_t>(255 - g[i]);
            r[3 * i + 2] = static_cast<uint8_t>(g[i] / 2);
          }
          step.rgb.push_back(r);
        }
        if (o.segmentation) {
          uint8_t* s = seg.data() + c * frame;
          for (size_t i = 0; i < frame; ++i) s[i] = static_cast<uint8_t>(g[i] % 8);
          step.seg.push_back(s);
        }
      }
      step.sensors = {throttle, steer, brake, speed};
      RETURN_IF_ERROR(writer->AddStep(step));
    }
    RETURN_IF_ERROR(writer->EndLog());
  }
  return writer->Finish();
}

}  // namespace carnet::data
