#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace carnet {
namespace {

std::string FormatDuration(double s) {
  if (!(s >= 0) || s > 1e8) return "?";
  const int64_t t = static_cast<int64_t>(s + 0.5);
  return absl::StrFormat("%d:%02d:%02d", t / 3600, (t / 60) % 60, t % 60);
}

}  // namespace

Progress::Progress(std::string label, int64_t total, std::string unit, double log_interval_s)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      log_interval_s_(log_interval_s),
      tty_(::isatty(::fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && tty_ && done_ > 0) std::fputc('\n', stderr);
}

std::string Progress::FormatLine(std::string_view label, int64_t done, int64_t total, double elapsed_s,
                                 std::string_view unit, std::string_view tail, std::optional<double> eta_s) {
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  std::string line = absl::StrFormat("%s %d/%d %.1f %s/s", std::string(label), done, total, rate, std::string(unit));
  if (done < total) {
    const double eta = eta_s ? *eta_s : rate > 0 ? (total - done) / rate : -1;
    absl::StrAppend(&line, ", ETA ", FormatDuration(eta));
  } else {
    absl::StrAppend(&line, ", took ", FormatDuration(elapsed_s));
  }
  if (!tail.empty()) absl::StrAppend(&line, " | ", std::string(tail));
  return line;
}

void Progress::Update(int64_t done, std::string_view tail) {
  Update(done, [tail] { return std::string(tail); });
}

void Progress::Update(int64_t done, const std::function<std::string()>& tail) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (tty_ ? 0.2 : log_interval_s_)) return;
  last_print_ = now;
  Print(false, tail());
}

void Progress::Finish(std::string_view tail) {
  if (finished_) return;
  finished_ = true;
  Print(true, tail);
}

void Progress::SetEta(std::function<double()> eta) { eta_ = std::move(eta); }

void Progress::Print(bool final_line, std::string_view tail) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::optional<double> eta = eta_ && done_ < total_ ? std::optional<double>(eta_()) : std::nullopt;
  const std::string line = FormatLine(label_, done_, total_, elapsed, unit_, tail, eta);
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace carnet
