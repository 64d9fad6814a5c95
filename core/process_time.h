// Where a run's time went: this process's CPU time against the wall clock,
// and the machine's load, so that a slow stage says whether it was the code
// (CPU time per step up) or a shared machine (load above the run's threads,
// CPU time a small part of the wall time). For run records, never for results.
#ifndef CARNET_CORE_PROCESS_TIME_H_
#define CARNET_CORE_PROCESS_TIME_H_

namespace carnet {

// CPU seconds this process has used so far, all threads (CLOCK_PROCESS_CPUTIME_ID).
double ProcessCpuSeconds();

// The 1-minute load average; -1 where unreadable.
double LoadAverage1m();

// Seconds on a monotonic clock (an origin of its own: only differences mean something).
double MonotonicSeconds();

}  // namespace carnet

#endif  // CARNET_CORE_PROCESS_TIME_H_
