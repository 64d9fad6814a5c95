// Files written so that a reader (or a crash) never sees half of them: the
// data goes to a temporary file in the same directory, is fsynced, then
// renamed over the target.
#ifndef CARNET_CORE_ATOMIC_FILE_H_
#define CARNET_CORE_ATOMIC_FILE_H_

#include <cstdio>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet {

// Replaces `path` with `contents` atomically. On error the old file (if any)
// is untouched and no temporary file is left behind.
absl::Status WriteFileAtomically(const std::string& path, std::string_view contents);

// The whole file; NotFound or DataLoss naming the path.
absl::StatusOr<std::string> ReadFile(const std::string& path);

// Creates `dir` and its parents (like mkdir -p).
absl::Status MakeDirs(const std::string& dir);

// Streams a large file to a temporary and publishes it with Commit().
// Destroying an uncommitted writer removes the temporary: the target is
// either the old file or the complete new one.
class AtomicFileWriter {
 public:
  static absl::StatusOr<AtomicFileWriter> Open(const std::string& path);
  AtomicFileWriter(AtomicFileWriter&& other) noexcept;
  AtomicFileWriter& operator=(AtomicFileWriter&&) = delete;
  ~AtomicFileWriter();

  absl::Status Write(std::string_view bytes);
  int64_t bytes_written() const { return bytes_written_; }
  // fsync, close, rename over the target, fsync the directory.
  absl::Status Commit();

 private:
  AtomicFileWriter(std::string path, std::string temp_path, std::FILE* file)
      : path_(std::move(path)), temp_path_(std::move(temp_path)), file_(file) {}
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  int64_t bytes_written_ = 0;
};

}  // namespace carnet

#endif  // CARNET_CORE_ATOMIC_FILE_H_
