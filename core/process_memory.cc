#include "core/process_memory.h"

#include <cstdlib>
#include <fstream>
#include <string>

namespace carnet {
namespace {

// One "Name:   1234 kB" field of /proc/self/status, in MiB.
double StatusFieldMiB(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::atof(line.c_str() + field.size() + 1) / 1024.0;
  }
  return -1;
}

}  // namespace

double PeakRssMiB() { return StatusFieldMiB("VmHWM"); }
double RssMiB() { return StatusFieldMiB("VmRSS"); }

}  // namespace carnet
