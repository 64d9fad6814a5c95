#include "train/run_dir.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "core/atomic_file.h"
#include "core/process_memory.h"
#include "core/status_macros.h"
#include "core/torch_runtime.h"
#include "mujoco/mujoco.h"
#include "opencv2/core/version.hpp"

namespace carnet::train {
namespace {

// stdout of `command`, or nullopt when it failed.
std::optional<std::string> Capture(const std::string& command) {
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return std::nullopt;
  std::string out;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  if (::pclose(pipe) != 0) return std::nullopt;
  return out;
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string CsvCell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

absl::StatusOr<Json> ReadJsonObject(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return absl::DataLossError(absl::StrCat(path, ": not a JSON object"));
  return j;
}

// The identity file of `path` holds `identity.text` or is absent (false).
absl::StatusOr<bool> IdentityMatches(const std::string& path, const RunIdentity& identity) {
  const std::string file = path + "/" + identity.file;
  if (!Exists(file)) return false;
  ASSIGN_OR_RETURN(const std::string existing, ReadFile(file));
  if (existing != identity.text) {
    return absl::FailedPreconditionError(
        absl::StrCat(file, " differs from this run's: the directory holds another run"));
  }
  return true;
}

}  // namespace

absl::StatusOr<std::optional<Json>> ReadFinishedResult(const std::string& path, const RunIdentity& identity) {
  const std::string result = path + "/result.json";
  if (!Exists(result)) return std::optional<Json>();
  RETURN_IF_ERROR(IdentityMatches(path, identity).status());
  ASSIGN_OR_RETURN(Json j, ReadJsonObject(result));
  return std::optional<Json>(std::move(j));
}

absl::StatusOr<std::unique_ptr<RunDirectory>> RunDirectory::Start(const std::string& path,
                                                                  const RunIdentity& identity) {
  ASSIGN_OR_RETURN(std::unique_ptr<RunDirectory> dir, Open(path));
  RETURN_IF_ERROR(dir->RemoveStaleTemporaries());
  ASSIGN_OR_RETURN(const bool present, IdentityMatches(path, identity));
  if (!present) RETURN_IF_ERROR(WriteFileAtomically(dir->File(identity.file), identity.text));
  return dir;
}

absl::StatusOr<std::unique_ptr<RunDirectory>> RunDirectory::Open(const std::string& path) {
  RETURN_IF_ERROR(MakeDirs(path + "/checkpoints"));
  const std::string lock_path = path + "/lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return absl::InternalError(absl::StrCat("cannot open ", lock_path, ": ", std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char owner[64] = {0};
    const ssize_t got = ::pread(fd, owner, sizeof(owner) - 1, 0);
    ::close(fd);
    if (err == EWOULDBLOCK) {
      return absl::FailedPreconditionError(
          absl::StrCat("run directory ", path, " is in use by another process (pid ",
                       got > 0 ? std::string(absl::StripAsciiWhitespace(owner)) : "?", "); not touching it"));
    }
    return absl::InternalError(absl::StrCat("cannot lock ", lock_path, ": ", std::strerror(err)));
  }
  const std::string pid = absl::StrCat(::getpid(), "\n");
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    ::close(fd);
    return absl::InternalError(absl::StrCat("cannot write ", lock_path, ": ", std::strerror(errno)));
  }
  return std::unique_ptr<RunDirectory>(new RunDirectory(path, fd));
}

RunDirectory::~RunDirectory() { ::close(lock_fd_); }  // closing releases the flock

absl::Status RunDirectory::RemoveStaleTemporaries() const {
  for (const std::string& dir : {path_, path_ + "/checkpoints"}) {
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) return absl::InternalError(absl::StrCat("cannot list ", dir, ": ", std::strerror(errno)));
    std::vector<std::string> stale;
    while (const dirent* e = ::readdir(d)) {
      if (absl::StrContains(e->d_name, ".tmp.")) stale.push_back(dir + "/" + e->d_name);
    }
    ::closedir(d);
    for (const std::string& f : stale) {
      if (std::remove(f.c_str()) != 0) {
        return absl::InternalError(absl::StrCat("cannot remove ", f, ": ", std::strerror(errno)));
      }
    }
  }
  return absl::OkStatus();
}

const std::vector<std::string>& MetricsColumns() {
  static const auto* columns = new std::vector<std::string>(kMetricsColumns.begin(), kMetricsColumns.end());
  return *columns;
}

std::string MetricsCsv(const std::vector<Json>& rows) {
  std::vector<std::string> columns = MetricsColumns();
  const std::set<std::string> fixed(columns.begin(), columns.end());
  std::set<std::string> extra;
  for (const Json& row : rows) {
    for (const auto& item : row.items()) {
      if (!fixed.count(item.key())) extra.insert(item.key());
    }
  }
  columns.insert(columns.end(), extra.begin(), extra.end());
  std::string csv = absl::StrCat(absl::StrJoin(columns, ","), "\n");
  for (const Json& row : rows) {
    std::vector<std::string> cells;
    for (const std::string& c : columns) cells.push_back(row.contains(c) ? CsvCell(row.at(c)) : "");
    absl::StrAppend(&csv, absl::StrJoin(cells, ","), "\n");
  }
  return csv;
}

absl::Status RunDirectory::WriteMetrics(const std::vector<Json>& rows) const {
  std::string jsonl;
  for (const Json& row : rows) absl::StrAppend(&jsonl, row.dump(), "\n");
  RETURN_IF_ERROR(WriteFileAtomically(File("metrics.jsonl"), jsonl));
  return WriteFileAtomically(File("metrics.csv"), MetricsCsv(rows));
}

absl::Status RunDirectory::WriteRunRecord(const Json& fields) const {
  const std::string file = File("run.json");
  if (Exists(file)) {
    // A resumed run: add this binary's build if another one started it.
    ASSIGN_OR_RETURN(Json record, ReadJsonObject(file));
    const Json builds = RunBuilds(&record, ThisBuild());
    if (record.contains("builds") && record["builds"] == builds) return absl::OkStatus();
    record["builds"] = builds;
    return WriteFileAtomically(file, record.dump(2) + "\n");
  }
  const GitState git = DescribeGit();
  Json record = fields;
  record["git_commit"] = git.commit;
  record["git_dirty"] = git.dirty;
  record["git_known"] = git.known;
  record["builds"] = RunBuilds(nullptr, ThisBuild());
  record["versions"] = LibraryVersions();
  record["torch_threads"] = TorchThreads();
  record["host"] = HostName();
  return WriteFileAtomically(file, record.dump(2) + "\n");
}

absl::Status RunDirectory::RecordPeakRss(const std::string& part) const {
  const std::string file = File("run.json");
  ASSIGN_OR_RETURN(Json record, ReadJsonObject(file));
  const double peak = PeakRssMiB();
  if (peak < 0) return absl::OkStatus();  // no /proc here: nothing to record
  Json& entry = record["peak_rss_mib"][part];
  if (entry.is_number() && entry.get<double>() >= peak) return absl::OkStatus();
  entry = std::round(peak * 10) / 10;  // to 0.1 MiB, for the people who read run.json
  return WriteFileAtomically(file, record.dump(2) + "\n");
}

absl::Status RunDirectory::RecordStageTimes(const std::string& part, const Json& times) const {
  const std::string file = File("run.json");
  ASSIGN_OR_RETURN(Json record, ReadJsonObject(file));
  record["stage_times"][part] = times;
  return WriteFileAtomically(file, record.dump(2) + "\n");
}

absl::Status RunDirectory::WriteResult(const Json& result) const {
  return WriteFileAtomically(File("result.json"), result.dump(2) + "\n");
}

GitState DescribeGit() {
  const char* workspace = std::getenv("BUILD_WORKSPACE_DIRECTORY");
  const std::string dir = workspace != nullptr ? workspace : ".";
  GitState state;
  const auto head = Capture(absl::StrCat("git -C ", ShellQuote(dir), " rev-parse HEAD 2>/dev/null"));
  if (!head.has_value()) return state;
  state.commit = std::string(absl::StripAsciiWhitespace(*head));
  const auto status =
      Capture(absl::StrCat("git -C ", ShellQuote(dir), " status --porcelain --untracked-files=no 2>/dev/null"));
  state.known = status.has_value();
  state.dirty = status.has_value() && !absl::StripAsciiWhitespace(*status).empty();
  return state;
}

Json BuildStampJson(const BuildStamp& build) {
  return Json{{"stamped", build.stamped}, {"git_commit", build.git_commit}, {"git_dirty", build.git_dirty}};
}

Json RunBuilds(const Json* previous, const BuildStamp& build) {
  Json builds = Json::array();
  if (previous != nullptr) {
    if (previous->contains("builds") && (*previous)["builds"].is_array()) {
      builds = (*previous)["builds"];
    } else {
      builds.push_back(BuildStampJson(BuildStamp{}));
    }
  }
  const Json entry = BuildStampJson(build);
  for (const Json& b : builds) {
    if (b == entry) return builds;
  }
  builds.push_back(entry);
  return builds;
}

Json LibraryVersions() {
  return Json{{"libtorch", TorchVersion()},
              {"blas", BlasLibrary()},
              {"mujoco", absl::StrCat(mjVERSION_HEADER / 100, ".", mjVERSION_HEADER / 10 % 10, ".",
                                      mjVERSION_HEADER % 10)},
              {"opencv", CV_VERSION},
              {"nlohmann_json", absl::StrCat(NLOHMANN_JSON_VERSION_MAJOR, ".", NLOHMANN_JSON_VERSION_MINOR, ".",
                                             NLOHMANN_JSON_VERSION_PATCH)}};
}

std::string HostName() {
  char name[256] = {0};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

}  // namespace carnet::train
