// Stopping a long run cleanly on SIGTERM (Slurm's preemption, scancel, or the
// runner passing on --signal): the handler only raises a flag, the loop polls
// it at a step boundary, writes its checkpoint and the binary exits
// kStoppedExitStatus, which the Slurm scripts and the local runner read as
// "run me again" (experiments/slurm_scripts.h).
#ifndef CARNET_CORE_STOP_SIGNAL_H_
#define CARNET_CORE_STOP_SIGNAL_H_

#include <atomic>

namespace carnet {

// EX_TEMPFAIL: stopped on a signal, checkpoint written.
inline constexpr int kStoppedExitStatus = 75;

// Installs the SIGTERM handler (SA_RESTART: blocking reads and waits carry
// on) and returns the flag it sets; the same flag on every call.
const std::atomic<bool>* StopOnSigterm();

}  // namespace carnet

#endif  // CARNET_CORE_STOP_SIGNAL_H_
