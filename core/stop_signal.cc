#include "core/stop_signal.h"

#include <signal.h>

namespace carnet {
namespace {

std::atomic<bool> stop_requested{false};

void OnTerm(int) { stop_requested.store(true); }

}  // namespace

const std::atomic<bool>* StopOnSigterm() {
  struct sigaction action = {};
  action.sa_handler = OnTerm;
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, nullptr);
  return &stop_requested;
}

}  // namespace carnet
