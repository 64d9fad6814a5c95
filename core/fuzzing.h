// A mutation fuzzer for the readers of outside input (issue 21). gcc has no
// libFuzzer, so this is a small structure-aware driver of our own:
//
//  - An input is a Bundle: named files (a bag; a manifest and its shard; a
//    CSV and its images), so a mutation changes one file of a multi-file
//    input and keeps the rest valid.
//  - It starts from valid inputs the target builds in code (Target::seeds,
//    so they follow the format as the writers write it today) plus every
//    file of --corpus (inputs that once found a bug: regression tests).
//  - Each iteration copies one pool input and applies 1-4 mutations: bit
//    flips, interesting integers (0, -1, INT_MAX, 2^31, ...) over 1/2/4/8
//    bytes, insert / delete / duplicate / truncate ranges, splices from
//    another input, the target's dictionary tokens, and in text members
//    numbers swapped for extreme ones (-1, 1e309, nan, 18446744073709551616).
//  - JSON members are also mutated as trees: a value replaced (other types,
//    extremes), removed, duplicated, an unknown key added.
//  - Feedback without coverage: a mutated input that is accepted, or that
//    is refused with an error not seen before (digits masked), joins the
//    pool, so mutations reach past the first check.
//  - A finding is a crash (signal, or a sanitizer report under
//    --config=asan), a hang (--timeout_s), an exception escaping the reader
//    (readers return absl::Status), an error with an empty message, or a
//    target's InvariantViolation. The first input that found it is written
//    to --findings (once per kind and error shape; repeats are counted in
//    the summary); add it to the target's corpus once fixed.
//
// Deterministic: the same --seed, pool and --iterations give the same inputs.
// Usage of a target binary:
//   bazel run --config=asan //data:ros_message_fuzz -- --seconds=600
//   bazel run //data:ros_message_fuzz -- --unpack=FINDING --to=DIR  (look at one)
#ifndef CARNET_CORE_FUZZING_H_
#define CARNET_CORE_FUZZING_H_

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
  std::string name;
  // Reads one input. `scratch` is an empty directory for files the reader
  // needs on disk; it is emptied after each input. OK or the reader's error.
  std::function<absl::Status(const Bundle& input, const std::string& scratch)> run;
  // Valid inputs to start from; may use `scratch` to write them.
  std::function<absl::StatusOr<std::vector<Bundle>>(const std::string& scratch)> seeds;
  // Members that hold text: they also get token and number mutations.
  std::vector<std::string> text_members;
  // Tokens to splice into text members (keys, keywords, delimiters).
  std::vector<std::string> dictionary;
  // An input running longer than this is a hang (--timeout_s overrides).
  double timeout_s = 10;
};

class Mutator {
 public:
  Mutator(uint64_t seed, std::vector<std::string> text_members, std::vector<std::string> dictionary);
  // A mutated copy of `base`; `pool` supplies splice material.
  Bundle Mutate(const Bundle& base, const std::vector<Bundle>& pool);
  // Uniform in [0, n): which pool input to mutate next.
  size_t Pick(size_t n) { return Below(n); }

 private:
  void MutateBytes(std::string& bytes, bool text, const std::vector<Bundle>& pool);
  // One change to the parsed tree of a JSON member; false if it is not JSON.
  bool MutateJson(std::string& text);
  size_t Below(size_t n);  // uniform in [0, n), 0 when n == 0
  std::mt19937_64 rng_;
  std::vector<std::string> text_members_;
  std::vector<std::string> dictionary_;
};

// A target's own check on what the reader returned failed (a byte range
// outside the input, a count that does not add up): a finding, like a crash.
absl::Status InvariantViolation(std::string_view what);
bool IsInvariantViolation(const absl::Status& status);

// The error's shape, digits masked, for the "new error" feedback.
std::string ErrorSignature(const absl::Status& status);

// A target binary's main(): flags --iterations, --seconds, --seed, --corpus,
// --findings, --timeout_s, --max_bytes, --unpack/--pack with --to.
int FuzzMain(int argc, char** argv, const Target& target);

}  // namespace carnet::fuzz

#endif  // CARNET_CORE_FUZZING_H_
