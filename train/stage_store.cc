#include "train/stage_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "xxhash.h"

namespace carnet::train {
namespace {

namespace fs = std::filesystem;

std::string Hex64(const std::string& bytes) {
  return absl::StrCat(absl::Hex(XXH64(bytes.data(), bytes.size(), 0), absl::kZeroPad16));
}

// Replaces the value of every "dataset" key below `j` by its content hash.
absl::Status HashDatasets(Json& j, const std::string& where) {
  if (!j.is_object() && !j.is_array()) return absl::OkStatus();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string path = j.is_object() ? absl::StrCat(where, ".", it.key()) : where + "[]";
    if (j.is_object() && it.key() == "dataset" && it->is_string()) {
      auto hash = DatasetContentHash(it->get<std::string>());
      if (!hash.ok()) return absl::Status(hash.status().code(), absl::StrCat(path, ": ", hash.status().message()));
      *it = *hash;
    } else {
      RETURN_IF_ERROR(HashDatasets(*it, path));
    }
  }
  return absl::OkStatus();
}

// Removes "*.tmp.*" files below `dir` (a killed writer's; the lock says no
// one writes there now).
void RemoveTemporaries(const std::string& dir) {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (absl::StrContains(it->path().filename().string(), ".tmp.")) stale.push_back(it->path());
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
}

}  // namespace

absl::StatusOr<std::string> DatasetContentHash(const std::string& path) {
  if (path.empty()) return std::string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    ASSIGN_OR_RETURN(std::string manifest, ReadFile(path + "/manifest.json"));
    return absl::StrCat("manifest:", Hex64(manifest));
  }
  if (!fs::is_regular_file(path, ec)) return absl::NotFoundError(absl::StrCat("dataset ", path, " does not exist"));
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  return absl::StrCat("file:", Hex64(bytes));
}

const std::vector<std::string>* ModelFieldsRead(const std::string& kind) {
  // AePretrainStage (train/carnet_stages.cc) reads spec.architecture and
  // spec.loss (image loss, its MS-SSIM levels; the loss form, to be safe).
  static const auto* const kAutoencoder =
      new std::vector<std::string>{"architecture", "image_loss", "loss_form", "ms_ssim_levels"};
  return kind == "ae_pretrain" ? kAutoencoder : nullptr;
}

Json ModelForStages(const Json& model, const Json& stages) {
  if (!model.is_object() || !stages.is_array() || stages.empty()) return model;
  std::set<std::string> read;
  for (const Json& stage : stages) {
    const std::vector<std::string>* fields =
        stage.is_object() && stage.contains("kind") && stage["kind"].is_string()
            ? ModelFieldsRead(stage["kind"].get<std::string>())
            : nullptr;
    if (fields == nullptr) return model;
    read.insert(fields->begin(), fields->end());
  }
  Json kept = Json::object();
  for (const std::string& field : read) {
    if (model.contains(field)) kept[field] = model[field];
  }
  return kept;
}

absl::StatusOr<Json> StageKeyDocument(const Json& resolved, size_t index) {
  if (!resolved.is_object() || !resolved.contains("stages") || !resolved["stages"].is_array() ||
      index >= resolved["stages"].size()) {
    return absl::InvalidArgumentError(absl::StrCat("stage key: the run spec has no stage ", index));
  }
  Json run = resolved;
  run.erase("name");  // names the run directory only; seeds derive from "seed" and stage names
  Json stages = Json::array();
  for (size_t i = 0; i <= index; ++i) stages.push_back(resolved["stages"][i]);
  if (run.contains("model")) run["model"] = ModelForStages(run["model"], stages);
  run["stages"] = std::move(stages);
  RETURN_IF_ERROR(HashDatasets(run, "stage key: spec"));
  return Json{{"code_version", kStageCodeVersion}, {"run", std::move(run)}};
}

std::string StageKey(const Json& key_document) { return Hex64(key_document.dump()); }

StageEntry::StageEntry(const std::string& root, const std::string& kind, const std::string& key)
    : key_(key), path_(absl::StrCat(root, "/", kind, "-", key)) {}

bool StageEntry::Finished() const {
  std::error_code ec;
  return fs::exists(final_path(), ec);
}

StageEntry::Lock::~Lock() { ::close(fd_); }

absl::StatusOr<std::unique_ptr<StageEntry::Lock>> StageEntry::Acquire(const Json& key_document) const {
  RETURN_IF_ERROR(MakeDirs(path_ + "/checkpoints"));
  RETURN_IF_ERROR(MakeDirs(artifacts_dir()));  // stages write into it as into a run directory
  const std::string lock_path = path_ + "/lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return absl::InternalError(absl::StrCat("cannot open ", lock_path, ": ", std::strerror(errno)));
  auto lock = std::make_unique<Lock>(fd);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) return absl::InternalError(absl::StrCat("cannot lock ", lock_path, ": ", std::strerror(errno)));
    char owner[64] = {0};
    const ssize_t got = ::pread(fd, owner, sizeof(owner) - 1, 0);
    std::fprintf(stderr, "shared stage %s: pid %s is training it; waiting for its lock\n", path_.c_str(),
                 got > 0 ? std::string(absl::StripAsciiWhitespace(owner)).c_str() : "?");
    while (::flock(fd, LOCK_EX) != 0) {
      if (errno != EINTR) return absl::InternalError(absl::StrCat("cannot lock ", lock_path, ": ", std::strerror(errno)));
    }
  }
  const std::string pid = absl::StrCat(::getpid(), "\n");
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    return absl::InternalError(absl::StrCat("cannot write ", lock_path, ": ", std::strerror(errno)));
  }
  RemoveTemporaries(path_);
  const std::string key_file = path_ + "/key.json";
  if (!fs::exists(key_file)) RETURN_IF_ERROR(WriteFileAtomically(key_file, key_document.dump(2) + "\n"));
  return lock;
}

absl::Status StageEntry::CopyArtifactsTo(const std::string& run_dir) const {
  const fs::path from = artifacts_dir();
  std::error_code ec;
  if (!fs::is_directory(from, ec)) return absl::OkStatus();  // the stage writes none
  for (auto it = fs::recursive_directory_iterator(from, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const fs::path target = fs::path(run_dir) / fs::relative(it->path(), from);
    RETURN_IF_ERROR(MakeDirs(target.parent_path().string()));
    ASSIGN_OR_RETURN(std::string bytes, ReadFile(it->path().string()));
    RETURN_IF_ERROR(WriteFileAtomically(target.string(), bytes));
  }
  if (ec) return absl::InternalError(absl::StrCat("cannot list ", from.string(), ": ", ec.message()));
  return absl::OkStatus();
}

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

bool StageEntry::IsLinkedAs(const std::string& path) const { return SameFile(final_path(), path); }

absl::Status DamagedStoredStage(const std::string& entry_path, const std::string& stage, const std::string& link,
                                const absl::Status& cause) {
  const std::string final_pt = entry_path + "/checkpoints/final.pt";
  std::string why(cause.message());
  // The cause names the file it read, the run's link: say it once, as the entry's.
  if (absl::StartsWith(why, link + ": ")) why = why.substr(link.size() + 2);
  return absl::DataLossError(absl::StrCat(
      final_pt, ": the stored stage \"", stage, "\" is damaged (", why, "); this run reads it through its hard link ",
      link, ". To train the stage again, remove the store entry and the link (rm -r ", entry_path, " ", link,
      ") and run again: the next run that needs the stage retrains it"));
}

absl::Status StageEntry::LinkFinalTo(const std::string& target) const {
  // Linked under a temporary name, then renamed: the target is whole or absent.
  const std::string temp = absl::StrCat(target, ".tmp.", ::getpid());
  std::error_code ec;
  fs::remove(temp, ec);
  if (::link(final_path().c_str(), temp.c_str()) != 0) {
    if (errno != EXDEV && errno != EPERM) {
      return absl::InternalError(absl::StrCat("cannot link ", final_path(), " to ", temp, ": ", std::strerror(errno)));
    }
    ASSIGN_OR_RETURN(std::string bytes, ReadFile(final_path()));
    return WriteFileAtomically(target, bytes);
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    fs::remove(temp, ec);
    return absl::InternalError(absl::StrCat("cannot rename ", temp, " to ", target, ": ", std::strerror(err)));
  }
  return absl::OkStatus();
}

}  // namespace carnet::train
