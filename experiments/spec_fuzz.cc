// Fuzz target: the spec readers. Two kinds of input:
//  - an experiment spec ("spec.json", including "_common.json" beside it):
//    LoadSpec, MakePlan for each profile, then every planned run's document
//    through the run spec parser (ParseRunSpec), as //experiments:run does;
//  - a run spec ("run.json"), as //train:run reads it.
// Seeds: the committed experiment specs, and the run documents they plan.
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/fuzz_target.h"
#include "experiments/planner.h"
#include "train/builtin_stages.h"
#include "train/spec.h"

namespace carnet::experiments {
namespace {

absl::Status Run(const fuzz::Bundle& input, const std::string& scratch) {
  if (absl::Status st = fuzz::WriteBundle(input, scratch); !st.ok()) return st;
  if (input.count("run.json") > 0) {
    return train::LoadRunSpec(scratch + "/run.json", train::BuiltinStages().DefaultsLookup()).status();
  }
  absl::StatusOr<Json> spec = LoadSpec(scratch + "/spec.json");
  if (!spec.ok()) return spec.status();
  for (const char* profile : {"smoke", "cpu", "paper"}) {
    PlanOptions options;
    options.profile = profile;
    options.data_root = scratch + "/data";
    absl::StatusOr<Plan> plan = MakePlan(*spec, "spec.json", options);
    if (!plan.ok()) return plan.status();
    for (const PlannedRun& run : plan->runs) {
      absl::StatusOr<train::RunSpec> parsed =
          train::ParseRunSpec(run.document, train::BuiltinStages().DefaultsLookup(), run.dir);
      // The planner passes a pipeline's stage objects through to the run
      // spec, so a misspelt stage key is refused here, by the run spec
      // parser (naming the run and key), when //train:run starts the run,
      // not when the experiment is planned: an error, not a finding.
      if (!parsed.ok()) return parsed.status();
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string& scratch) {
  const std::string dir = "experiments/specs";  // runfiles
  absl::StatusOr<std::string> common = ReadFile(dir + "/_common.json");
  if (!common.ok()) return common.status();
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.front() != '_' && entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<fuzz::Bundle> seeds;
  for (const std::string& file : files) {
    absl::StatusOr<std::string> text = ReadFile(file);
    if (!text.ok()) return text.status();
    seeds.push_back({{"spec.json", *text}, {"_common.json", *common}});
    // One planned run of each experiment as a run spec seed.
    absl::StatusOr<Json> spec = LoadSpec(file);
    if (!spec.ok()) return spec.status();
    PlanOptions options;
    options.data_root = scratch + "/data";
    absl::StatusOr<Plan> plan = MakePlan(*spec, file, options);
    if (!plan.ok()) return plan.status();
    if (!plan->runs.empty()) seeds.push_back({{"run.json", plan->runs.front().document.dump(2)}});
  }
  return seeds;
}

}  // namespace
}  // namespace carnet::experiments

carnet::fuzz::Target MakeTarget() { return {carnet::experiments::Run, carnet::experiments::Seeds}; }

CARNET_FUZZ_TARGET(MakeTarget)
