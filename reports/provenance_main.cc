// Lists the builds that trained an experiment output directory's runs
// (reports/provenance.h) and exits 1 unless they are one clean stamped build:
//   bazel run //reports:provenance -- --out=reports/runs/imitation_sim/cpu
// reports/publish_results.sh runs it before copying, and passes
// --allow_mixed_builds when asked to publish anyway.
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/user_path.h"
#include "reports/provenance.h"

ABSL_FLAG(std::string, out, "", "experiment output directory");
ABSL_FLAG(bool, allow_mixed_builds, false, "exit 0 even when the runs come from several, dirty or unstamped builds");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  if (absl::GetFlag(FLAGS_out).empty()) {
    std::fprintf(stderr, "usage: provenance --out=DIR [--allow_mixed_builds]\n");
    return 2;
  }
  const std::string out = carnet::FromWorkspace(absl::GetFlag(FLAGS_out));
  auto p = carnet::reports::CollectProvenance(out);
  if (!p.ok()) {
    std::fprintf(stderr, "error: %s\n", p.status().ToString().c_str());
    return 1;
  }
  std::printf("%s", p->Markdown().c_str());
  if (p->runs.empty()) {
    std::fprintf(stderr, "error: %s/runs holds no run.json\n", out.c_str());
    return 1;
  }
  if (!p->SingleCleanBuild() && !absl::GetFlag(FLAGS_allow_mixed_builds)) {
    std::fprintf(stderr, "error: the runs of %s do not all come from one clean stamped build (see above); rerun "
                         "them from one committed build, or pass --allow_mixed_builds to publish them with these "
                         "builds listed in README.md\n", out.c_str());
    return 1;
  }
  return 0;
}
