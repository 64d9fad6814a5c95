// Regenerates the tables, figures and README.md of an experiment output
// directory from its experiment.json and run directories, without training:
//   bazel run //reports:render -- --out=reports/runs/imitation_sim/smoke
// or of every experiment below a directory, with CLAIMS.md across them:
//   bazel run //reports:render -- --tree=reports/results
// With --plan_power, after rendering it prints the power table of every
// claim test there (reports/power_plan.h): run it on a pilot before the long
// run, to see what that run could decide and how many seeds it would need:
//   bazel run //reports:render -- --tree=PILOT_OUT --plan_power
// With --readme_claims (and --tree), it prints the claims table, short, with
// links from the workspace root, for the top README's results section:
//   bazel run //reports:render -- --tree=reports/results/cpu --readme_claims
// Relative paths are taken from the workspace (BUILD_WORKSPACE_DIRECTORY).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "reports/claims_index.h"
#include "reports/power_plan.h"
#include "reports/published.h"
#include "reports/render.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, out, "", "experiment output directory (holds experiment.json)");
ABSL_FLAG(std::string, tree, "", "render every experiment output directory below this one, and CLAIMS.md across them");
ABSL_FLAG(std::string, published, carnet::reports::kDefaultPublishedPath, "the paper's numbers (published.json)");
ABSL_FLAG(bool, plan_power, false,
          "also print the power at the paper's effect and the seeds 80% power would need, per claim test");
ABSL_FLAG(bool, readme_claims, false,
          "with --tree: also print the claims table, short, with links relative to the workspace root");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  std::string out = absl::GetFlag(FLAGS_out);
  std::string tree = absl::GetFlag(FLAGS_tree);
  if (out.empty() == tree.empty()) {
    std::fprintf(stderr, "usage: render --out=DIR (an experiment output directory) | --tree=DIR (every one below DIR)\n");
    return 2;
  }
  auto published = carnet::reports::LoadPublished(absl::GetFlag(FLAGS_published));
  if (!published.ok()) {
    std::fprintf(stderr, "error: %s (pass --published=PATH)\n", published.status().ToString().c_str());
    return 1;
  }
  const std::string tree_as_given = tree;
  if (absl::GetFlag(FLAGS_readme_claims) && tree.empty()) {
    std::fprintf(stderr, "usage: --readme_claims needs --tree=DIR\n");
    return 2;
  }
  std::vector<carnet::reports::OutsideClaim> outside;
  std::vector<std::pair<std::string, carnet::reports::RenderSummary>> rendered;
  bool figure_errors = false;
  if (!out.empty()) {
    out = carnet::FromWorkspace(out);
    auto summary = carnet::reports::RenderExperiment(out, *published);
    if (!summary.ok()) {
      std::fprintf(stderr, "error: %s\n", summary.status().ToString().c_str());
      return 1;
    }
    rendered.emplace_back(out, std::move(*summary));
  } else {
    tree = carnet::FromWorkspace(tree);
    auto summary = carnet::reports::RenderTree(tree, *published);
    if (!summary.ok()) {
      std::fprintf(stderr, "error: %s\n", summary.status().ToString().c_str());
      return 1;
    }
    outside = summary->outside;
    for (const std::string& e : summary->figure_errors) std::fprintf(stderr, "error: figure %s\n", e.c_str());
    figure_errors = !summary->figure_errors.empty();
    for (size_t i = 0; i < summary->experiments.size(); ++i) {
      rendered.emplace_back(tree + "/" + summary->experiments[i], std::move(summary->rendered[i]));
    }
    std::printf("%s/CLAIMS.md: %zu experiments\n", tree.c_str(), rendered.size());
  }
  std::vector<carnet::reports::SummaryEntry> claims;
  for (const auto& [dir, summary] : rendered) {
    for (carnet::reports::SummaryEntry e : summary.claims) {
      if (!tree.empty()) e.experiment = dir.substr(tree.size() + 1);
      claims.push_back(std::move(e));
    }
    std::printf("%s: %d of %d runs finished; %zu table files, %zu figures\n", dir.c_str(), summary.runs_finished,
                summary.runs_planned, summary.tables.size(), summary.figures.size());
    for (const std::string& s : summary.skipped) std::printf("skipped figure %s\n", s.c_str());
    for (const std::string& e : summary.figure_errors) std::fprintf(stderr, "error: figure %s\n", e.c_str());
    figure_errors = figure_errors || !summary.figure_errors.empty();
  }
  if (absl::GetFlag(FLAGS_plan_power)) {
    const std::string plan = carnet::reports::PowerPlanMarkdown(claims);
    std::printf("\n%s", plan.empty() ? "No tested claim to plan for (a smoke run assesses none).\n" : plan.c_str());
  }
  if (absl::GetFlag(FLAGS_readme_claims)) {
    // The links start as --tree did: from the workspace root when it was relative.
    std::string prefix = tree_as_given;
    while (!prefix.empty() && prefix.back() == '/') prefix.pop_back();
    std::printf("\n%s", carnet::reports::ShortClaimsMarkdown(published->claims, claims, outside, prefix + "/").c_str());
  }
  return figure_errors ? 1 : 0;
}
