// This process's memory, from /proc/self/status, for the benchmarks' JSON
// lines and run records: the peak resident set (what a machine must have)
// and the current one (to see whether something grows).
#ifndef CARNET_CORE_PROCESS_MEMORY_H_
#define CARNET_CORE_PROCESS_MEMORY_H_

namespace carnet {

// VmHWM, the peak resident set size so far, in MiB; -1 where unreadable.
double PeakRssMiB();
// VmRSS, the resident set size now, in MiB; -1 where unreadable.
double RssMiB();

}  // namespace carnet

#endif  // CARNET_CORE_PROCESS_MEMORY_H_
