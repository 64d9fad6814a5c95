#include "data/windows.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace carnet::data {
namespace {

absl::Status CheckLogs(const std::vector<int64_t>& log_lengths, const std::vector<int>& logs) {
  for (int l : logs) {
    if (l < 0 || l >= static_cast<int>(log_lengths.size())) {
      return absl::InvalidArgumentError(absl::StrCat("log index ", l, " out of range [0, ", log_lengths.size(), ")"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

int64_t WindowsInLog(int64_t log_steps, const WindowSpec& spec) {
  return std::max<int64_t>(0, log_steps - int64_t{spec.num_frames - 1} * spec.delta);
}

absl::StatusOr<std::vector<Window>> MakeWindows(const std::vector<int64_t>& log_lengths, const std::vector<int>& logs,
                                                const WindowSpec& spec, int camera) {
  if (spec.num_frames < 1 || spec.delta < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("window num_frames ", spec.num_frames, " and delta ", spec.delta, " must both be >= 1"));
  }
  if (absl::Status s = CheckLogs(log_lengths, logs); !s.ok()) return s;
  std::vector<Window> out;
  for (int l : logs) {
    const int64_t n = WindowsInLog(log_lengths[l], spec);
    for (int64_t p = 0; p < n; ++p) out.push_back({l, camera, p});
  }
  return out;
}

absl::StatusOr<std::vector<Window>> MakeSingleFrames(const std::vector<int64_t>& log_lengths,
                                                     const std::vector<int>& logs, const std::vector<int>& cameras) {
  if (absl::Status s = CheckLogs(log_lengths, logs); !s.ok()) return s;
  std::vector<Window> out;
  for (int l : logs) {
    for (int64_t t = 0; t < log_lengths[l]; ++t) {
      for (int c : cameras) out.push_back({l, c, t});
    }
  }
  return out;
}

}  // namespace carnet::data
