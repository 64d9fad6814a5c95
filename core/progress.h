// A one-line progress report for long loops: done/total, rate, ETA and a
// free-form tail (current losses). Redrawn in place on a terminal at most
// every 0.2 s; when stderr is not a terminal (CI, logs) it prints a plain
// line at most every `log_interval_s` seconds, and one at Finish().
#ifndef CARNET_CORE_PROGRESS_H_
#define CARNET_CORE_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace carnet {

class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "it", double log_interval_s = 60.0);
  ~Progress();

  // `done` items are complete (absolute, not an increment).
  void Update(int64_t done, std::string_view tail = "");
  // As above, with a tail that costs something to build (it reads files,
  // say): `tail()` is called only when a line is printed.
  void Update(int64_t done, const std::function<std::string()>& tail);
  void Finish(std::string_view tail = "");

  // Replaces the ETA of the rate (items left / items per second), which is
  // wrong when items differ in cost, with `eta()` seconds: called only when a
  // line is printed; NaN or negative prints "ETA ?".
  void SetEta(std::function<double()> eta);

  // "12.3 it/s, ETA 0:04:10" for the current state (exposed for tests); with
  // `eta_s`, that ETA instead of the rate's.
  static std::string FormatLine(std::string_view label, int64_t done, int64_t total, double elapsed_s,
                                std::string_view unit, std::string_view tail,
                                std::optional<double> eta_s = std::nullopt);

 private:
  void Print(bool final_line, std::string_view tail);
  std::string label_;
  int64_t total_;
  std::string unit_;
  double log_interval_s_;
  bool tty_;
  bool finished_ = false;
  int64_t done_ = 0;
  std::function<double()> eta_;  // empty: the rate's
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace carnet

#endif  // CARNET_CORE_PROGRESS_H_
