#include "reports/provenance.h"

#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "reports/run_dir.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

absl::StatusOr<BuildStamp> ParseBuild(const json& j, const std::string& where) {
  if (!j.is_object() || !j.value("stamped", json()).is_boolean() || !j.value("git_commit", json()).is_string() ||
      !j.value("git_dirty", json()).is_string()) {
    return absl::DataLossError(absl::StrCat(where, ": a build needs stamped (bool), git_commit and git_dirty (strings)"));
  }
  BuildStamp b;
  b.stamped = j["stamped"].get<bool>();
  b.git_commit = j["git_commit"].get<std::string>();
  b.git_dirty = j["git_dirty"].get<std::string>();
  return b;
}

std::string Counts(const std::map<std::string, int>& m) {
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [k, n] : m) sorted.push_back({-n, k});
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::string> parts;
  for (const auto& [n, k] : sorted) parts.push_back(absl::StrCat(k, " (", -n, ")"));
  return absl::StrJoin(parts, ", ");
}

}  // namespace

bool Provenance::SingleCleanBuild() const {
  if (runs.empty() || builds.size() != 1) return false;
  return runs.front().builds.size() == 1 && runs.front().builds.front().clean();
}

std::string Provenance::Markdown() const {
  std::string md = absl::StrCat("## Provenance\n\n", runs.size(), " run.json files (training and DQN runs). ");
  if (SingleCleanBuild()) {
    absl::StrAppend(&md, "Every run was trained by one build, commit ", builds.begin()->first,
                    " with a clean tree (the binaries' stamps).");
  } else {
    absl::StrAppend(&md, "Builds that trained them (the binaries' stamps; \"unstamped\": run before build stamping, "
                         "or by a binary without one), with the number of runs: ",
                    Counts(builds), ".");
  }
  absl::StrAppend(&md, " Checkouts the runs were started from (run.json git_commit; the build may differ): ",
                  Counts(checkouts), ".\n");
  return md;
}

absl::StatusOr<Provenance> CollectProvenance(const std::string& out_dir) {
  namespace fs = std::filesystem;
  Provenance p;
  const fs::path runs = fs::path(out_dir) / "runs";
  std::error_code ec;
  if (!fs::is_directory(runs, ec)) return p;
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(runs, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_directory() && it->path().filename() == "checkpoints") {
      it.disable_recursion_pending();
    } else if (it->path().filename() == "run.json") {
      files.push_back(fs::relative(it->path(), out_dir).string());
    }
  }
  if (ec) return absl::InternalError(absl::StrCat(runs.string(), ": ", ec.message()));
  std::sort(files.begin(), files.end());
  for (const std::string& rel : files) {
    const std::string path = absl::StrCat(out_dir, "/", rel);
    ASSIGN_OR_RETURN(json j, ReadJsonFile(path));
    if (!j.is_object()) return absl::DataLossError(absl::StrCat(path, ": not a JSON object"));
    RunProvenance r;
    r.run_json = rel;
    if (j.contains("builds")) {
      if (!j["builds"].is_array() || j["builds"].empty()) {
        return absl::DataLossError(absl::StrCat(path, ": builds is not a non-empty list"));
      }
      for (const json& b : j["builds"]) {
        ASSIGN_OR_RETURN(BuildStamp stamp, ParseBuild(b, absl::StrCat(path, ": builds")));
        r.builds.push_back(stamp);
      }
    } else {
      r.builds.push_back(BuildStamp{});  // before build stamping
    }
    const std::string commit = j.value("git_commit", "unknown");
    r.checkout = commit == "unknown" ? "unknown"
                                     : absl::StrCat(commit.substr(0, 12), j.value("git_dirty", false) ? " (dirty)" : "");
    for (const BuildStamp& b : r.builds) ++p.builds[b.Describe()];
    ++p.checkouts[r.checkout];
    p.runs.push_back(std::move(r));
  }
  return p;
}

}  // namespace carnet::reports
