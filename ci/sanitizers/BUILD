# The suppressions, for the fuzz tests (//bazel:fuzz_test.sh reads them from runfiles).
exports_files(["lsan.supp"])
