// Training samples as index ranges into a dataset (nothing is copied).
//
// A window (SPEC 2.1, reference code) is num_frames frames of one camera
// spaced delta steps apart: steps first, first+delta, ...,
// first+(num_frames-1)*delta, all inside one log. Windows slide by one step,
// so a log of n steps has max(0, n - (num_frames-1)*delta) of them. With the
// defaults (5, 4) a window is p-12, p-8, p-4, p, p+4 and its label frame is
// the last one.
//
// The AE pre-training view is single frames (num_frames = 1) of every step
// from every listed camera.
#ifndef CARNET_DATA_WINDOWS_H_
#define CARNET_DATA_WINDOWS_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::data {

struct WindowSpec {
  int num_frames = 5;
  int delta = 4;
};

struct Window {
  int32_t log = 0;
  int32_t camera = 0;
  int64_t first_step = 0;
  bool operator==(const Window& o) const { return log == o.log && camera == o.camera && first_step == o.first_step; }
};

// Step of frame k of window w.
inline int64_t FrameStep(const Window& w, const WindowSpec& spec, int k) { return w.first_step + int64_t{k} * spec.delta; }

int64_t WindowsInLog(int64_t log_steps, const WindowSpec& spec);

// Windows of `camera` in each of `logs` (indices into log_lengths), log by
// log in the order given, then by first step. InvalidArgument for
// num_frames < 1, delta < 1 or a log index out of range.
absl::StatusOr<std::vector<Window>> MakeWindows(const std::vector<int64_t>& log_lengths, const std::vector<int>& logs,
                                                const WindowSpec& spec, int camera);

// Every step of `logs` from every camera in `cameras` (step-major, so one
// step's cameras are adjacent before shuffling).
absl::StatusOr<std::vector<Window>> MakeSingleFrames(const std::vector<int64_t>& log_lengths,
                                                     const std::vector<int>& logs, const std::vector<int>& cameras);

}  // namespace carnet::data

#endif  // CARNET_DATA_WINDOWS_H_
