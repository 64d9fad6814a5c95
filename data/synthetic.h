// A synthetic dataset in the carnet format: smooth moving gradients per
// camera and controls that visit every action class, all from one seed. For
// tests, the loader benchmark and trying the pipeline without a simulator
// (`bazel run //data:make_synthetic -- --out=DIR`).
#ifndef CARNET_DATA_SYNTHETIC_H_
#define CARNET_DATA_SYNTHETIC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "data/dataset_writer.h"

namespace carnet::data {

struct SyntheticOptions {
  int num_logs = 4;
  int steps_per_log = 50;
  int width = 32, height = 32;
  std::vector<std::string> cameras = {"front"};
  bool rgb = false;
  bool segmentation = false;
  uint64_t seed = 1;
  WriterOptions writer;
};

// The canonical sensors ("throttle", "steer", "brake", "speed"): controls
// change every few steps, drawn uniformly from the 9 SPEC 4 actions mapped
// to controls (throttle 1 / coasting / brake 0.375; steer -0.2 / 0 / 0.2),
// so every action class appears.
absl::Status WriteSyntheticDataset(const std::string& dir, const SyntheticOptions& options);

// The gray frame WriteSyntheticDataset writes at (log, step, camera), so
// tests can check what a reader returns.
std::vector<uint8_t> SyntheticGrayFrame(const SyntheticOptions& options, int log, int step, int camera);

}  // namespace carnet::data

#endif  // CARNET_DATA_SYNTHETIC_H_
