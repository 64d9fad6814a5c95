#include "core/fuzzing.h"

#include <set>

#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::fuzz {
namespace {

using ::testing::HasSubstr;

TEST(BundleTest, RoundTripsAndRefusesDamage) {
  const Bundle b = {{"manifest.json", "{\"a\": 1}"}, {"images/0.png", std::string("\0\x01\xff", 3)}, {"empty", ""}};
  const std::string encoded = EncodeBundle(b);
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
}

TEST(MutatorTest, DeterministicFromItsSeed) {
  const std::vector<Bundle> pool = {{{"t", "{\"width\": 64, \"name\": \"town\"}"}, {"b", std::string(64, 'x')}}};
  Mutator a(7, {"t"}, {"null"}), b(7, {"t"}, {"null"}), c(8, {"t"}, {"null"});
  bool differs_from_other_seed = false;
  for (int i = 0; i < 200; ++i) {
    const Bundle x = a.Mutate(pool[0], pool), y = b.Mutate(pool[0], pool), z = c.Mutate(pool[0], pool);
    EXPECT_EQ(x, y) << i;
    differs_from_other_seed |= (x != z);
  }
  EXPECT_TRUE(differs_from_other_seed);
}

TEST(MutatorTest, ReachesEveryKindOfChange) {
  // Over many mutations of one text member: most inputs change, lengths go
  // both ways, extreme numbers and dictionary tokens appear.
  const Bundle base = {{"t", "{\"width\": 64, \"height\": 48}"}};
  Mutator m(1, {"t"}, {"\"lanes\""});
  int changed = 0, longer = 0, shorter = 0, extreme = 0, token = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string t = m.Mutate(base, {base}).at("t");
    changed += t != base.at("t");
    longer += t.size() > base.at("t").size();
    shorter += t.size() < base.at("t").size();
    extreme += t.find("1e309") != std::string::npos || t.find("nan") != std::string::npos;
    token += t.find("\"lanes\"") != std::string::npos;
  }
  EXPECT_GT(changed, 1800);
  EXPECT_GT(longer, 200);
  EXPECT_GT(shorter, 200);
  EXPECT_GT(extreme, 10);
  EXPECT_GT(token, 50);
}

TEST(MutatorTest, SometimesDropsAMember) {
  const Bundle base = {{"a", "1"}, {"b", "2"}};
  Mutator m(3, {}, {});
  int dropped = 0;
  for (int i = 0; i < 2000; ++i) dropped += m.Mutate(base, {base}).size() < 2;
  EXPECT_GT(dropped, 20);   // about 1/32 of 2000 = 62
  EXPECT_LT(dropped, 140);
}

TEST(ErrorSignatureTest, KeepsTheTemplateOfTheMessage) {
  EXPECT_EQ(ErrorSignature(absl::InvalidArgumentError("message definition of pkg/A line 3: bad array type x[")),
            ErrorSignature(absl::InvalidArgumentError("message definition of b_c/D line 12: bad array type [[")));
  EXPECT_NE(ErrorSignature(absl::InvalidArgumentError("spec.json: stages[0].epochs: must be positive")),
            ErrorSignature(absl::InvalidArgumentError("spec.json: stages[0].epochs: unknown key")));
  EXPECT_EQ(ErrorSignature(absl::InvalidArgumentError("line 12: field \"width\" is 7x")),
            ErrorSignature(absl::InvalidArgumentError("line 3: field \"height\" is 9x")));
  EXPECT_NE(ErrorSignature(absl::InvalidArgumentError("line 1: truncated")),
            ErrorSignature(absl::DataLossError("line 1: truncated")));
}

}  // namespace
}  // namespace carnet::fuzz
