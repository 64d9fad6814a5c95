#include "train/testing.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "train/metrics_columns.h"
#include "train/toy_stage.h"

namespace carnet::train::testing {

const StageRegistry& ToyStages() {
  static const StageRegistry* registry = [] {
    auto* r = new StageRegistry;
    EXPECT_TRUE(RegisterToyStages(*r).ok());
    return r;
  }();
  return *registry;
}

ChildExit RunChild(const std::string& binary, const std::vector<std::string>& args) {
  const std::string log = TestTempDir(absl::StrCat("child.", ::getpid(), ".log"));
  std::vector<std::string> argv_strings = {binary};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ChildExit e;
  e.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  e.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.log = ReadFile(log).value_or("");
  return e;
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
    }
    ::closedir(d);
  }
  return names;
}

std::string OnlyRunDir(const std::string& out) {
  const auto entries = Entries(out);
  return entries.size() == 1 ? out + "/" + entries[0] : "";
}

bool HasTemporaries(const std::string& run_dir) {
  for (const std::string& d : {run_dir, run_dir + "/checkpoints"}) {
    for (const std::string& name : Entries(d)) {
      if (absl::StrContains(name, ".tmp.")) return true;
    }
  }
  return false;
}

std::vector<nlohmann::json> RowsWithoutTimes(const std::string& run_dir) {
  std::vector<nlohmann::json> rows;
  for (absl::string_view line :
       absl::StrSplit(ReadFile(run_dir + "/metrics.jsonl").value_or(""), '\n', absl::SkipEmpty())) {
    nlohmann::json row = nlohmann::json::parse(std::string(line));
    for (const char* timing : kTimingColumns) row.erase(timing);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace carnet::train::testing
