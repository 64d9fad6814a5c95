// Regenerates the tables, figures and README.md of an experiment output
// directory from its experiment.json and run directories, without training:
//   bazel run //reports:render -- --out=reports/runs/imitation_sim/smoke
// A relative --out is taken from the workspace (BUILD_WORKSPACE_DIRECTORY).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "reports/published.h"
#include "reports/render.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, out, "", "experiment output directory (holds experiment.json)");
ABSL_FLAG(std::string, published, carnet::reports::kDefaultPublishedPath, "the paper's numbers (published.json)");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) {
    std::fprintf(stderr, "usage: render --out=DIR (an experiment output directory)\n");
    return 2;
  }
  out = carnet::FromWorkspace(out);
  auto published = carnet::reports::LoadPublished(absl::GetFlag(FLAGS_published));
  if (!published.ok()) {
    std::fprintf(stderr, "error: %s (pass --published=PATH)\n", published.status().ToString().c_str());
    return 1;
  }
  auto summary = carnet::reports::RenderExperiment(out, *published);
  if (!summary.ok()) {
    std::fprintf(stderr, "error: %s\n", summary.status().ToString().c_str());
    return 1;
  }
  std::printf("%s: %d of %d runs finished; %zu table files, %zu figures\n", out.c_str(), summary->runs_finished,
              summary->runs_planned, summary->tables.size(), summary->figures.size());
  for (const std::string& s : summary->skipped) std::printf("skipped figure %s\n", s.c_str());
  for (const std::string& e : summary->figure_errors) std::fprintf(stderr, "error: figure %s\n", e.c_str());
  return summary->figure_errors.empty() ? 0 : 1;
}
