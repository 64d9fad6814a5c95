// Checks a directory of reference fixtures against our models and losses:
//   bazel run //tools:check_parity -- --golden_dir=DIR
// One line per compared output, then `parity: N passed, N failed`; exit 0
// only if every check passed.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "core/torch_runtime.h"
#include "tools/parity.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, golden_dir, "",
          "directory of fixture .pt files; relative paths are taken from where `bazel run` was called "
          "(default: the shared golden fixtures from the runfiles)");
ABSL_FLAG(int, threads, 2, "intra-op torch threads");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("check_parity", {carnet::FlagAtLeast("threads", absl::GetFlag(FLAGS_threads), 1)});
  std::string dir = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_golden_dir));
  if (dir.empty()) dir = "testdata/golden";
  carnet::SetTorchThreads(absl::GetFlag(FLAGS_threads));
  auto checks = carnet::tools::CheckFixtureDir(dir);
  if (!checks.ok()) {
    std::fprintf(stderr, "check_parity: %s\n", std::string(checks.status().message()).c_str());
    std::printf("parity: 0 passed, 1 failed\n");
    return 1;
  }
  int passed = 0, failed = 0;
  for (const auto& check : *checks) {
    std::printf("%s\n", carnet::tools::FormatCheck(check).c_str());
    (check.pass ? passed : failed)++;
  }
  std::printf("parity: %d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
