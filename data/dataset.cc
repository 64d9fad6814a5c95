#include "data/dataset.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "xxhash.h"

namespace carnet::data {

struct Dataset::Shard {
  std::string path;
  const LogInfo* log = nullptr;
  const ShardInfo* info = nullptr;
  int fd = -1;
  // Result of the one-time content check.
  mutable std::mutex mu;
  mutable bool checked = false;
  mutable absl::Status status;

  ~Shard() {
    if (fd >= 0) ::close(fd);
  }
  std::string Where() const {
    return absl::StrCat(path, " (log \"", log->name, "\", steps ", info->first_step, "..",
                        info->first_step + info->num_steps - 1, ")");
  }
};

namespace {

// Enough descriptors for one per shard (datasets of many short logs).
void RaiseFileLimit(size_t wanted) {
  rlimit lim;
  if (getrlimit(RLIMIT_NOFILE, &lim) != 0) return;
  const rlim_t need = static_cast<rlim_t>(wanted + 64);
  if (lim.rlim_cur >= need) return;
  lim.rlim_cur = std::min(need, lim.rlim_max);
  setrlimit(RLIMIT_NOFILE, &lim);
}

}  // namespace

Dataset::~Dataset() = default;

absl::StatusOr<std::unique_ptr<Dataset>> Dataset::Open(const std::string& dir, OpenOptions options) {
  const std::string manifest_path = absl::StrCat(dir, "/", kManifestName);
  absl::StatusOr<std::string> text = ReadFile(manifest_path);
  if (!text.ok()) {
    return absl::NotFoundError(absl::StrCat(dir, " is not a dataset (or not finished): cannot read ", manifest_path,
                                            ": ", text.status().message()));
  }
  std::unique_ptr<Dataset> ds(new Dataset());
  ds->dir_ = dir;
  ds->options_ = options;
  ASSIGN_OR_RETURN(ds->manifest_, ManifestFromJson(*text, manifest_path));
  ds->layout_ = RecordLayout::For(ds->manifest_.schema);
  const DatasetSchema& schema = ds->manifest_.schema;
  const ShardHeader expected_header = ShardHeader::For(schema, 0, 0, 0);

  size_t num_shards = 0;
  for (const auto& log : ds->manifest_.logs) num_shards += log.shards.size();
  RaiseFileLimit(num_shards);

  ds->shards_.resize(ds->manifest_.logs.size());
  for (size_t li = 0; li < ds->manifest_.logs.size(); ++li) {
    const LogInfo& log = ds->manifest_.logs[li];
    for (size_t si = 0; si < log.shards.size(); ++si) {
      auto shard = std::make_unique<Shard>();
      shard->path = absl::StrCat(dir, "/", log.shards[si].file);
      shard->log = &log;
      shard->info = &log.shards[si];
      shard->fd = ::open(shard->path.c_str(), O_RDONLY | O_CLOEXEC);
      if (shard->fd < 0) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": listed in ", manifest_path,
                                                " but cannot be opened: ", std::strerror(errno)));
      }
      struct stat st;
      if (::fstat(shard->fd, &st) != 0) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": cannot stat: ", std::strerror(errno)));
      }
      if (st.st_size != shard->info->bytes) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": ", st.st_size < shard->info->bytes ? "truncated" : "too long",
                                                ": ", st.st_size, " bytes, the manifest expects ", shard->info->bytes,
                                                " (", shard->info->num_steps, " steps of ", ds->layout_.record_bytes,
                                                " bytes + ", kShardHeaderBytes, "-byte header)"));
      }
      uint8_t raw[kShardHeaderBytes];
      if (::pread(shard->fd, raw, sizeof(raw), 0) != static_cast<ssize_t>(sizeof(raw))) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": cannot read its header"));
      }
      ASSIGN_OR_RETURN(const ShardHeader h, ShardHeader::Decode(raw, sizeof(raw), shard->Where()));
      if (h.width != expected_header.width || h.height != expected_header.height) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": wrong image size: frames are ", h.width, "x",
                                                h.height, ", the manifest's schema expects ", schema.width, "x",
                                                schema.height));
      }
      if (h.num_cameras != expected_header.num_cameras || h.flags != expected_header.flags ||
          h.num_sensors != expected_header.num_sensors || h.record_bytes != expected_header.record_bytes) {
        return absl::DataLossError(absl::StrCat(
            shard->Where(), ": header does not match the manifest's schema: cameras ", h.num_cameras, " (expected ",
            expected_header.num_cameras, "), flags ", h.flags, " (expected ", expected_header.flags, "), sensors ",
            h.num_sensors, " (expected ", expected_header.num_sensors, "), record_bytes ", h.record_bytes,
            " (expected ", expected_header.record_bytes, ")"));
      }
      if (h.log_index != li || h.shard_in_log != si || h.first_step != static_cast<uint64_t>(shard->info->first_step)) {
        return absl::DataLossError(absl::StrCat(shard->Where(), ": header says log ", h.log_index, " shard ",
                                                h.shard_in_log, " first step ", h.first_step, ", the manifest expects log ",
                                                li, " shard ", si, " first step ", shard->info->first_step));
      }
      ds->shards_[li].push_back(std::move(shard));
    }
  }
  return ds;
}

std::vector<int64_t> Dataset::LogLengths() const {
  std::vector<int64_t> out;
  for (const auto& log : manifest_.logs) out.push_back(log.num_steps);
  return out;
}

absl::StatusOr<int> Dataset::CameraIndex(const std::string& name) const {
  const auto& c = schema().cameras;
  auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) {
    return absl::NotFoundError(
        absl::StrCat(dir_, ": no camera \"", name, "\"; the dataset has: ", absl::StrJoin(c, ", ")));
  }
  return static_cast<int>(it - c.begin());
}

absl::StatusOr<int> Dataset::SensorIndex(const std::string& name) const {
  const auto& c = schema().sensors;
  auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) {
    return absl::NotFoundError(
        absl::StrCat(dir_, ": no sensor \"", name, "\"; the dataset has: ", absl::StrJoin(c, ", ")));
  }
  return static_cast<int>(it - c.begin());
}

absl::StatusOr<const Dataset::Shard*> Dataset::Locate(int log, int64_t step, int64_t* record_offset) const {
  if (log < 0 || log >= num_logs()) {
    return absl::OutOfRangeError(absl::StrCat(dir_, ": log index ", log, " out of range [0, ", num_logs(), ")"));
  }
  const LogInfo& info = manifest_.logs[log];
  if (step < 0 || step >= info.num_steps) {
    return absl::OutOfRangeError(
        absl::StrCat(dir_, ": log \"", info.name, "\" step ", step, " out of range [0, ", info.num_steps, ")"));
  }
  // The shard whose first_step is the last one <= step.
  auto it = std::upper_bound(info.shards.begin(), info.shards.end(), step,
                             [](int64_t s, const ShardInfo& sh) { return s < sh.first_step; });
  const size_t si = static_cast<size_t>(it - info.shards.begin()) - 1;
  const Shard* shard = shards_[log][si].get();
  *record_offset = kShardHeaderBytes + (step - shard->info->first_step) * layout_.record_bytes;
  return shard;
}

absl::Status Dataset::ReadBytes(int log, int64_t step, int64_t offset_in_record, int64_t size, void* dst) const {
  int64_t offset = 0;
  ASSIGN_OR_RETURN(const Shard* shard, Locate(log, step, &offset));
  if (options_.verify_on_first_read) {
    std::lock_guard<std::mutex> lock(shard->mu);
    if (!shard->checked) {
      shard->status = VerifyContents(*shard);
      shard->checked = true;
    }
    RETURN_IF_ERROR(shard->status);
  }
  offset += offset_in_record;
  char* out = static_cast<char*>(dst);
  while (size > 0) {
    const ssize_t n = ::pread(shard->fd, out, static_cast<size_t>(size), offset);
    if (n <= 0) {
      return absl::DataLossError(absl::StrCat(shard->Where(), ": step ", step, ": read at byte ", offset,
                                              " failed: ", n == 0 ? "end of file" : std::strerror(errno)));
    }
    out += n;
    offset += n;
    size -= n;
  }
  return absl::OkStatus();
}

absl::Status Dataset::ReadGray(int log, int64_t step, int camera, uint8_t* dst) const {
  return ReadBytes(log, step, layout_.Gray(camera), layout_.frame_bytes, dst);
}

absl::Status Dataset::ReadRgb(int log, int64_t step, int camera, uint8_t* dst) const {
  if (!schema().rgb) return absl::FailedPreconditionError(absl::StrCat(dir_, ": dataset has no RGB frames"));
  return ReadBytes(log, step, layout_.Rgb(camera), 3 * layout_.frame_bytes, dst);
}

absl::Status Dataset::ReadSeg(int log, int64_t step, int camera, uint8_t* dst) const {
  if (!schema().segmentation) {
    return absl::FailedPreconditionError(absl::StrCat(dir_, ": dataset has no segmentation frames"));
  }
  return ReadBytes(log, step, layout_.Seg(camera), layout_.frame_bytes, dst);
}

absl::Status Dataset::ReadSensors(int log, int64_t step, float* dst) const {
  return ReadBytes(log, step, layout_.sensors_offset, 4 * static_cast<int64_t>(layout_.num_sensors), dst);
}

absl::Status Dataset::VerifyContents(const Shard& shard) const {
  const size_t bytes = static_cast<size_t>(shard.info->bytes);
  void* map = ::mmap(nullptr, bytes, PROT_READ, MAP_PRIVATE, shard.fd, 0);
  if (map == MAP_FAILED) return absl::DataLossError(absl::StrCat(shard.Where(), ": mmap failed: ", std::strerror(errno)));
  ::madvise(map, bytes, MADV_SEQUENTIAL);
  const uint8_t* p = static_cast<const uint8_t*>(map);
  // One pass: hash every byte and check every sensor value. Pages already
  // hashed are dropped from this mapping every few MiB (they stay in the
  // page cache), so verifying a large shard does not grow resident memory.
  constexpr size_t kReleaseEvery = size_t{8} << 20;
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  size_t released = 0;
  XXH3_state_t* state = XXH3_createState();
  XXH3_64bits_reset(state);
  XXH3_64bits_update(state, p, kShardHeaderBytes);
  absl::Status bad_value;
  const size_t record = static_cast<size_t>(layout_.record_bytes);
  for (int64_t i = 0; i < shard.info->num_steps; ++i) {
    const uint8_t* rec = p + kShardHeaderBytes + i * record;
    XXH3_64bits_update(state, rec, record);
    for (int s = 0; bad_value.ok() && s < layout_.num_sensors; ++s) {
      float v;
      std::memcpy(&v, rec + layout_.sensors_offset + 4 * s, 4);
      if (!std::isfinite(v)) {
        bad_value = absl::DataLossError(absl::StrCat(shard.Where(), ": log \"", shard.log->name, "\" step ",
                                                     shard.info->first_step + i, ": sensor \"", schema().sensors[s],
                                                     "\" is ", v, ", expected a finite value"));
      }
    }
    const size_t done = (rec + record - p) / page * page;
    if (done - released >= kReleaseEvery) {
      ::madvise(const_cast<uint8_t*>(p) + released, done - released, MADV_DONTNEED);
      released = done;
    }
  }
  const uint64_t hash = XXH3_64bits_digest(state);
  XXH3_freeState(state);
  ::munmap(map, bytes);
  // A checksum mismatch explains everything else, so it is reported first.
  if (hash != shard.info->xxh3_64) {
    return absl::DataLossError(absl::StrCat(shard.Where(), ": corrupted: XXH3-64 is ", HashToHex(hash),
                                            ", the manifest expects ", HashToHex(shard.info->xxh3_64)));
  }
  return bad_value;
}

absl::Status Dataset::VerifyShard(int log, int shard_in_log) const {
  if (log < 0 || log >= num_logs() || shard_in_log < 0 || shard_in_log >= static_cast<int>(shards_[log].size())) {
    return absl::OutOfRangeError(absl::StrCat(dir_, ": no shard ", shard_in_log, " in log ", log));
  }
  const Shard& shard = *shards_[log][shard_in_log];
  std::lock_guard<std::mutex> lock(shard.mu);
  if (!shard.checked) {
    shard.status = VerifyContents(shard);
    shard.checked = true;
  }
  return shard.status;
}

absl::Status Dataset::VerifyAll() const {
  for (int li = 0; li < num_logs(); ++li) {
    for (int si = 0; si < static_cast<int>(shards_[li].size()); ++si) RETURN_IF_ERROR(VerifyShard(li, si));
  }
  return absl::OkStatus();
}

}  // namespace carnet::data
