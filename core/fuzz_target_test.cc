#include "core/fuzz_target.h"

#include <filesystem>
#include <stdexcept>

#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace carnet::fuzz {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

std::string Encoded(const Bundle& b) { return EncodeBundle(b); }

// MutateBundle in place on a copy of `b`, with `slack` bytes of room.
std::string Mutated(const Bundle& b, unsigned seed, size_t slack = 64) {
  std::string buffer = EncodeBundle(b);
  const size_t size = buffer.size();
  buffer.resize(size + slack);
  const size_t n = MutateBundle(reinterpret_cast<uint8_t*>(buffer.data()), size, buffer.size(), seed);
  EXPECT_LE(n, size + slack);
  buffer.resize(n);
  return buffer;
}

TEST(BundleTest, RoundTripsAndRefusesDamage) {
  const Bundle b = {{"manifest.json", "{\"a\": 1}"}, {"images/0.png", std::string("\0\x01\xff", 3)}, {"empty", ""}};
  const std::string encoded = EncodeBundle(b);
  EXPECT_EQ(encoded.size(), 8 + (4 + 13 + 8 + 8) + (4 + 12 + 8 + 3) + (4 + 5 + 8 + 0));
  absl::StatusOr<Bundle> back = DecodeBundle(encoded, "x");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, b);
  // Every truncation is refused with a message (never read past the end).
  for (size_t n = 0; n < encoded.size(); ++n) {
    absl::StatusOr<Bundle> cut = DecodeBundle(std::string_view(encoded).substr(0, n), "cut");
    if (cut.ok()) {
      EXPECT_LT(cut->size(), b.size()) << n;  // ends exactly between members
    } else {
      EXPECT_THAT(std::string(cut.status().message()), HasSubstr("cut: ")) << n;
    }
  }
  EXPECT_FALSE(DecodeBundle(EncodeBundle({{"../escape", "x"}}), "b").ok());
  EXPECT_FALSE(DecodeBundle(EncodeBundle({{"/abs", "x"}}), "b").ok());
  EXPECT_THAT(std::string(DecodeBundle("not a bundle", "f.bundle").status().message()), HasSubstr("f.bundle: not a"));
}

TEST(BundleTest, WritesAndReadsADirectory) {
  const std::string dir = TestTempDir("bundle_dir");
  const Bundle b = {{"a.csv", "1,2\n"}, {"sub/b.bin", std::string(300, '\x7f')}};
  ASSERT_TRUE(WriteBundle(b, dir).ok());
  absl::StatusOr<Bundle> back = ReadBundleDir(dir);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, b);
  EXPECT_FALSE(WriteBundle({{"../x", "1"}}, dir).ok());
  EXPECT_EQ(ReadBundleDir(dir + "/missing").status().code(), absl::StatusCode::kNotFound);
}

TEST(MutateBundleTest, ChangesOneMemberAndKeepsTheFraming) {
  const Bundle base = {{"a.bin", std::string(40, 'a')}, {"b.bin", std::string(40, 'b')}};
  int changed = 0, dropped = 0;
  for (unsigned seed = 0; seed < 2000; ++seed) {
    absl::StatusOr<Bundle> out = DecodeBundle(Mutated(base, seed), "mutated");
    ASSERT_TRUE(out.ok()) << seed << ": " << out.status();
    if (out->size() == 1) {
      ++dropped;
      continue;
    }
    ASSERT_EQ(out->size(), 2u) << seed;
    // The stand-in mutation (no libFuzzer linked) flips one bit of one member.
    const bool a = out->at("a.bin") != base.at("a.bin"), b = out->at("b.bin") != base.at("b.bin");
    EXPECT_FALSE(a && b) << seed;
    changed += a || b;
  }
  EXPECT_GT(changed, 1800);
  EXPECT_GT(dropped, 25);  // 1/32 of 2000 = 62
  EXPECT_LT(dropped, 120);
}

TEST(MutateBundleTest, MutatesJsonMembersAsTrees) {
  const Bundle base = {{"spec.json", "{\"stages\": [{\"kind\": \"ae\", \"epochs\": 3}], \"seed\": 1}"}};
  int parses = 0, unknown_key = 0;
  for (unsigned seed = 0; seed < 2000; ++seed) {
    absl::StatusOr<Bundle> out = DecodeBundle(Mutated(base, seed, 256), "mutated");
    ASSERT_TRUE(out.ok()) << seed;
    const Json j = Json::parse(out->at("spec.json"), nullptr, /*allow_exceptions=*/false);
    parses += !j.is_discarded();
    unknown_key += out->at("spec.json").find("carnet_unknown_key") != std::string::npos;
  }
  // About 7 in 32 mutations are tree mutations (all parse), the rest bit flips.
  EXPECT_GT(parses, 300);
  EXPECT_GT(unknown_key, 10);
}

TEST(MutateBundleTest, NeverGrowsPastMaxSize) {
  const Bundle base = {{"t.json", "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]"}};
  const std::string encoded = EncodeBundle(base);
  for (unsigned seed = 0; seed < 500; ++seed) {
    std::string buffer = encoded;
    const size_t n = MutateBundle(reinterpret_cast<uint8_t*>(buffer.data()), buffer.size(), buffer.size(), seed);
    EXPECT_LE(n, encoded.size()) << seed;
  }
}

TEST(MutateJsonTreeTest, ReachesEveryKindOfChange) {
  const std::string base = "{\"width\": 64, \"name\": \"town\", \"lanes\": [1, 2]}";
  std::minstd_rand rng(1);
  int removed = 0, unknown = 0, retyped = 0, repeated = 0;
  for (int i = 0; i < 2000; ++i) {
    std::string text = base;
    if (!MutateJsonTree(text, rng)) continue;
    const Json j = Json::parse(text);  // always JSON
    if (!j.is_object()) continue;
    removed += j.size() < 3;
    unknown += j.contains("carnet_unknown_key");
    retyped += j.contains("width") && !j["width"].is_number_integer();
    repeated += j.contains("lanes") && j["lanes"].is_array() && j["lanes"].size() == 3;
  }
  EXPECT_GT(removed, 50);
  EXPECT_GT(unknown, 20);
  EXPECT_GT(retyped, 20);
  EXPECT_GT(repeated, 5);
  std::string not_json = "{\"cut";
  EXPECT_FALSE(MutateJsonTree(not_json, rng));
  EXPECT_EQ(not_json, "{\"cut");
}

TEST(CrossOverTest, TakesAMemberFromTheOtherInput) {
  const std::string a = Encoded({{"m.csv", "aaaaaaaa"}, {"x.png", "xx"}});
  const std::string b = Encoded({{"m.csv", "bbbbbbbb"}});
  std::string out(a.size() + b.size(), '\0');
  int whole = 0;
  for (unsigned seed = 0; seed < 200; ++seed) {
    const size_t n = CrossOverBundles(reinterpret_cast<const uint8_t*>(a.data()), a.size(),
                                      reinterpret_cast<const uint8_t*>(b.data()), b.size(),
                                      reinterpret_cast<uint8_t*>(out.data()), out.size(), seed);
    ASSERT_GT(n, 0u);
    absl::StatusOr<Bundle> c = DecodeBundle(std::string_view(out).substr(0, n), "crossed");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->at("x.png"), "xx");  // untouched
    const std::string& m = c->at("m.csv");
    // Our head, their tail: a's then b's characters.
    EXPECT_EQ(m.find_first_not_of('a'), m.find_first_of('b')) << m;
    whole += m == "bbbbbbbb";
  }
  EXPECT_GT(whole, 50);
  EXPECT_EQ(CrossOverBundles(reinterpret_cast<const uint8_t*>(a.data()), a.size(),
                             reinterpret_cast<const uint8_t*>("junk"), 4, reinterpret_cast<uint8_t*>(out.data()),
                             out.size(), 1),
            0u);
}

TEST(ErrorSignatureTest, KeepsTheTemplateOfTheMessage) {
  EXPECT_EQ(ErrorSignature(absl::InvalidArgumentError("message definition of pkg/A line 3: bad array type x[")),
            ErrorSignature(absl::InvalidArgumentError("message definition of b_c/D line 12: bad array type [[")));
  EXPECT_EQ(ErrorSignature(absl::InvalidArgumentError("line 12: field \"width\" is 7x")),
            "INVALID_ARGUMENT line field is");
  EXPECT_NE(ErrorSignature(absl::InvalidArgumentError("line 1: truncated")),
            ErrorSignature(absl::DataLossError("line 1: truncated")));
}

// The entry points as libFuzzer calls them, on a target that records what it saw.
Bundle g_seen;
std::string g_scratch;

Target Recording() {
  Target t;
  t.run = [](const Bundle& input, const std::string& scratch) -> absl::Status {
    g_seen = input;
    g_scratch = scratch;
    EXPECT_TRUE(std::filesystem::is_empty(scratch));  // emptied before each input
    if (absl::Status st = WriteBundle(input, scratch); !st.ok()) return st;
    if (input.count("throw")) throw std::runtime_error("planted");
    if (input.count("empty")) return absl::InvalidArgumentError("");
    if (input.count("invariant")) return InvariantViolation("a range outside the input");
    return input.count("refuse") ? absl::InvalidArgumentError("refused") : absl::OkStatus();
  };
  t.seeds = [](const std::string&) -> absl::StatusOr<std::vector<Bundle>> {
    return std::vector<Bundle>{{{"a", "1"}}, {{"b", "2"}}};
  };
  return t;
}

int RunOne(const Bundle& b) {
  const std::string bytes = EncodeBundle(b);
  return internal::TestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

TEST(EntryPointsTest, RunTheTargetAndTurnWhatReadersMustNotDoIntoCrashes) {
  int argc = 1;
  char name[] = "fuzz_target_test";
  char* args[] = {name, nullptr};
  char** argv = args;
  ASSERT_EQ(internal::Initialize(&argc, &argv, Recording()), 0);
  EXPECT_EQ(RunOne({{"file.pt", "x"}, {"dir/y", "z"}}), 0);
  EXPECT_EQ(g_seen, (Bundle{{"file.pt", "x"}, {"dir/y", "z"}}));
  EXPECT_EQ(RunOne({{"refuse", ""}}), 0);  // a refusal is the reader doing its job
  EXPECT_EQ(internal::TestOneInput(reinterpret_cast<const uint8_t*>("junk"), 4), -1);  // not kept
  EXPECT_DEATH(RunOne({{"throw", ""}}), "an exception escaped the reader: planted");
  EXPECT_DEATH(RunOne({{"empty", ""}}), "an error without a message");
  EXPECT_DEATH(RunOne({{"invariant", ""}}), "invariant violated: a range outside the input");
}

TEST(EntryPointsTest, WritesItsSeedsAndUnpacksABundle) {
  const std::string dir = TestTempDir("seeds");
  const std::string flag = "--write_seeds=" + dir;
  std::vector<char> arg(flag.begin(), flag.end());
  arg.push_back('\0');
  char name[] = "fuzz_target_test";
  char* args[] = {name, arg.data(), nullptr};
  EXPECT_EXIT(
      {
        int argc = 2;
        char** argv = args;
        internal::Initialize(&argc, &argv, Recording());
      },
      ::testing::ExitedWithCode(0), "2 seeds written to");
  absl::StatusOr<Bundle> files = ReadBundleDir(dir);
  ASSERT_TRUE(files.ok()) << files.status();
  ASSERT_EQ(files->size(), 2u);
  EXPECT_EQ(DecodeBundle(files->at("seed_001"), "seed_001").value(), (Bundle{{"b", "2"}}));
}

}  // namespace
}  // namespace carnet::fuzz
