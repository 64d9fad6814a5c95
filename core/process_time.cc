#include "core/process_time.h"

#include <stdlib.h>
#include <time.h>

namespace carnet {
namespace {

double Seconds(clockid_t clock) {
  timespec ts;
  if (clock_gettime(clock, &ts) != 0) return 0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

double ProcessCpuSeconds() { return Seconds(CLOCK_PROCESS_CPUTIME_ID); }

double LoadAverage1m() {
  double load[1];
  return getloadavg(load, 1) == 1 ? load[0] : -1;
}

double MonotonicSeconds() { return Seconds(CLOCK_MONOTONIC); }

}  // namespace carnet
