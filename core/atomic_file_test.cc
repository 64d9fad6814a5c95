#include "core/atomic_file.h"

#include <dirent.h>
#include <stdlib.h>

#include <string>
#include <vector>

#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet {
namespace {

// A fresh directory per test.
std::string TempDir() { return FreshTestDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }

std::vector<std::string> List(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = opendir(dir.c_str());
  while (dirent* e = readdir(d)) {
    std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  closedir(d);
  return names;
}

TEST(AtomicFile, WritesAndReplaces) {
  const std::string dir = TempDir();
  const std::string path = dir + "/a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  EXPECT_EQ(ReadFile(path).value(), "first");
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  EXPECT_EQ(ReadFile(path).value(), "second");
  EXPECT_EQ(List(dir), std::vector<std::string>{"a.txt"});
}

TEST(AtomicFile, UncommittedWriterLeavesOldFile) {
  const std::string dir = TempDir();
  const std::string path = dir + "/b.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  {
    auto writer = AtomicFileWriter::Open(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Write("half of the new").ok());
    EXPECT_EQ(writer->bytes_written(), 15);
  }  // destroyed without Commit(): as if the process died mid-write
  EXPECT_EQ(ReadFile(path).value(), "old");
  EXPECT_EQ(List(dir), std::vector<std::string>{"b.bin"});
}

TEST(AtomicFile, ErrorsNameThePath) {
  auto missing = ReadFile("/nonexistent/dir/file");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/dir/file"), std::string::npos);
  absl::Status s = WriteFileAtomically("/nonexistent/dir/file", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/dir/file"), std::string::npos);
}

TEST(AtomicFile, MakeDirsCreatesParents) {
  const std::string dir = TempDir() + "/x/y/z";
  ASSERT_TRUE(MakeDirs(dir).ok());
  ASSERT_TRUE(MakeDirs(dir).ok());  // idempotent
  EXPECT_TRUE(WriteFileAtomically(dir + "/f", "ok").ok());
}

}  // namespace
}  // namespace carnet
