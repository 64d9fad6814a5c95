// libFuzzer targets of the readers of outside input (issue 39). Each target
// (`carnet_fuzz_target` in //bazel:defs.bzl) is one source that ends with
// CARNET_FUZZ_TARGET(MakeTarget):
//
//  - An input is a Bundle: named files (a bag; a manifest and its shard; a
//    CSV and its images), encoded as one byte string, so the regression
//    inputs of fuzz_corpus/<target>/ are single files. A custom mutator
//    mutates one member at a time (libFuzzer's own mutations, its -dict=
//    tokens and comparison operands included; JSON members also as trees),
//    so a multi-file input keeps the other members valid.
//  - Seeds are built in code by the writers (Target::seeds), so they follow
//    the formats as written today; `BINARY --write_seeds=DIR` writes them.
//  - A finding is what libFuzzer reports (a crash, a sanitizer report, a
//    timeout, a leak) and also an exception escaping the reader (readers
//    return absl::Status), an error with an empty message, or a target's
//    InvariantViolation: those abort, so libFuzzer keeps the input.
//
// Under --config=fuzz the binary is libFuzzer's (-fsanitize=fuzzer); in the
// normal build it is core/fuzz_replay_main.cc, which runs the files and
// directories it is given once each. Either build also takes
//   --write_seeds=DIR              write the seeds, one bundle per file
//   --unpack=BUNDLE --to=DIR       write a bundle's members as files
//   --pack=DIR --to=BUNDLE         the reverse (to add a hand-made input)
#ifndef CARNET_CORE_FUZZ_TARGET_H_
#define CARNET_CORE_FUZZ_TARGET_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet::fuzz {

// File name -> bytes.
using Bundle = std::map<std::string, std::string>;

// "CBUNDLE1", then per file: u32 name length, name, u64 size, bytes.
std::string EncodeBundle(const Bundle& bundle);
absl::StatusOr<Bundle> DecodeBundle(std::string_view bytes, const std::string& what);

// Writes every member as a file under `dir` (created; names must be plain
// relative paths, "a/b.jpg" creates a/), and reads a directory back.
absl::Status WriteBundle(const Bundle& bundle, const std::string& dir);
absl::StatusOr<Bundle> ReadBundleDir(const std::string& dir);

struct Target {
  // Reads one input. `scratch` is an empty directory for files the reader
  // needs on disk, emptied before each input. OK or the reader's error.
  std::function<absl::Status(const Bundle& input, const std::string& scratch)> run;
  // Valid inputs to start from; may use `scratch` to write them.
  std::function<absl::StatusOr<std::vector<Bundle>>(const std::string& scratch)> seeds;
};

// A target's own check on what the reader returned failed (a byte range
// outside the input, a count that does not add up): a finding, like a crash.
absl::Status InvariantViolation(std::string_view what);

// The error's template (its plain lower-case words): how often each check
// stopped an input, printed at exit.
std::string ErrorSignature(const absl::Status& status);

// One mutation of an encoded bundle in data[0, size), at most max_size bytes
// long; returns the new size. Not a bundle: libFuzzer's mutation of the bytes.
size_t MutateBundle(uint8_t* data, size_t size, size_t max_size, unsigned int seed);
// A member of `a` spliced with or replaced by one of `b`, written to `out`;
// 0 when there is none.
size_t CrossOverBundles(const uint8_t* a, size_t a_size, const uint8_t* b, size_t b_size, uint8_t* out,
                        size_t max_out_size, unsigned int seed);
// One change to the tree of a JSON document (a value of another type or an
// extreme one, a member removed, an unknown key, an element repeated);
// false when `text` is not JSON.
bool MutateJsonTree(std::string& text, std::minstd_rand& rng);

namespace internal {
// What CARNET_FUZZ_TARGET's LLVMFuzzerInitialize and LLVMFuzzerTestOneInput do.
int Initialize(int* argc, char*** argv, Target target);
int TestOneInput(const uint8_t* data, size_t size);
}  // namespace internal

}  // namespace carnet::fuzz

// Defines libFuzzer's entry points for the Target that `make_target()` returns.
#define CARNET_FUZZ_TARGET(make_target)                                                                  \
  extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {                                         \
    return ::carnet::fuzz::internal::Initialize(argc, argv, make_target());                              \
  }                                                                                                      \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {                              \
    return ::carnet::fuzz::internal::TestOneInput(data, size);                                           \
  }                                                                                                      \
  extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) { \
    return ::carnet::fuzz::MutateBundle(data, size, max_size, seed);                                     \
  }                                                                                                      \
  extern "C" size_t LLVMFuzzerCustomCrossOver(const uint8_t* a, size_t a_size, const uint8_t* b,         \
                                              size_t b_size, uint8_t* out, size_t max_out_size,          \
                                              unsigned int seed) {                                       \
    return ::carnet::fuzz::CrossOverBundles(a, a_size, b, b_size, out, max_out_size, seed);              \
  }

#endif  // CARNET_CORE_FUZZ_TARGET_H_
