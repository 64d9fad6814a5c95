// Prints where a suite's time went (reports/suite_time.h) as markdown, from
// an output tree alone (a suite's --out, or a published one):
//   bazel run //reports:suite_time -- --tree=reports/results/cpu
// Relative paths are taken from the workspace (BUILD_WORKSPACE_DIRECTORY).
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/user_path.h"
#include "reports/suite_time.h"

ABSL_FLAG(std::string, tree, "", "a suite output tree (experiment directories, sittings.jsonl)");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::string tree = absl::GetFlag(FLAGS_tree);
  if (tree.empty()) {
    std::fprintf(stderr, "usage: suite_time --tree=DIR\n");
    return 2;
  }
  auto time = carnet::reports::ReadSuiteTime(carnet::FromWorkspace(tree));
  if (!time.ok()) {
    std::fprintf(stderr, "error: %s\n", time.status().ToString().c_str());
    return 1;
  }
  std::printf("%s", carnet::reports::SuiteTimeMarkdown(*time).c_str());
  return 0;
}
