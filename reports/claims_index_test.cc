#include "reports/claims_index.h"

#include <cstdlib>
#include <string>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

using ::testing::HasSubstr;

SummaryEntry Entry(const std::string& claim, const std::string& part, const std::string& experiment,
                   const std::string& table, double diff) {
  SummaryEntry e;
  e.experiment = experiment;
  e.result.test.claim = claim;
  e.result.test.part = part;
  e.result.table = table;
  e.result.a_model = "A";
  e.result.b_model = "B";
  e.result.unit = "points";
  e.result.label = "not reproduced";
  e.result.comparison.tested = true;
  e.result.comparison.test.diff = diff;
  e.result.comparison.ci95 = {diff - 1, diff + 1};
  return e;
}

TEST(ClaimsIndexTest, OneLinePerClaimInThePapersOrder) {
  const std::vector<std::string> claims = {"c1", "c2", "c3", "c4"};
  const std::vector<SummaryEntry> entries = {
      Entry("c2", "", "imitation_sim", "t_val", 1.5), Entry("c2", "", "imitation_sim", "t_test", 2.5),
      Entry("c1", "", "ablation_latent", "lat", -0.25), Entry("c4", "GRU", "ablation_rnn", "rnn", 3),
      Entry("c4", "MS-SSIM", "ablation_loss", "loss", 4)};
  const std::string md = ClaimsIndexMarkdown(claims, entries, {{"c3", "params", "params/tables/params.md", "2.61x", "reproduced"}});
  const std::vector<std::string> lines = [&] {
    std::vector<std::string> out;
    size_t start = 0;
    for (size_t end; (end = md.find('\n', start)) != std::string::npos; start = end + 1) {
      if (md.compare(start, 2, "| ") == 0 && md.compare(start, 3, "| #") != 0) out.push_back(md.substr(start, end - start));
    }
    return out;
  }();
  ASSERT_EQ(lines.size(), 4u) << md;
  EXPECT_EQ(lines[0], "| 1 | c1 | [ablation_latent / lat](ablation_latent/tables/lat.md) | A - B = -0.25 points, "
                      "95% CI [-1.25, +0.75] | - | - | none | not reproduced |");
  EXPECT_THAT(lines[1], HasSubstr("[imitation_sim / t_val](imitation_sim/tables/t_val.md) (and 1 more test below)"));
  EXPECT_THAT(lines[2], HasSubstr("| 3 | c3 | [params](params/tables/params.md) | 2.61x |  |  |  | reproduced |"));
  EXPECT_THAT(lines[3], HasSubstr("(1) GRU: [ablation_rnn / rnn]"));
  EXPECT_THAT(lines[3], HasSubstr("(2) MS-SSIM: [ablation_loss / loss]"));
  EXPECT_THAT(lines[3], HasSubstr("(2) A - B = +4.00 points"));
  EXPECT_THAT(ClaimsIndexMarkdown({"c9"}, {}, {}), HasSubstr("| 1 | c9 | not tested by these experiments |  |  |  |  | untested |"));
}

TEST(ClaimsIndexTest, ThePapersEffectThePowerAtItAndTheFlaggedRuns) {
  SummaryEntry e = Entry("c1", "", "imitation_sim", "t_test", 6.5);
  e.result.a_model = "CARNet";
  e.result.b_model = "World Models";
  e.result.comparison.a = {70, 71, 72, 73, 74};
  e.result.comparison.b = {60, 64, 66, 42, 68};
  e.result.has_paper_diff = true;
  e.result.paper_diff = 5.71;
  e.result.paper_b = 71.37;
  e.result.power = {5.71, 0.62, 9};
  e.result.b_flagged = 1;
  std::string md = ClaimsIndexMarkdown({"c1"}, {e}, {});
  EXPECT_THAT(md, HasSubstr("| CARNet - World Models = +6.50 points, 95% CI [+5.50, +7.50] | +5.71 points | "
                            "0.62 (80%: 9 seeds) | World Models: 1 of 5 † | not reproduced |"))
      << md;
  // A relative claim: the paper's relative difference on our mean of B, here +8.0% of 2500 = +200.
  e.result.test.relative = true;
  e.result.paper_diff = 200;
  e.result.paper_b = 2500;
  e.result.power = {180, 0.3, 1200};
  e.result.a_flagged = 2;
  e.result.b_flagged = 0;
  md = ClaimsIndexMarkdown({"c1"}, {e}, {});
  EXPECT_THAT(md, HasSubstr("| +180.00 points (paper +200.00, +8.0% of B) | 0.30 (80%: > 1000 seeds) | CARNet: 2 of 5 † |"))
      << md;
  // "No noticeable gain": no effect to have power at; the margin instead.
  e.result.test.kind = ClaimKind::kNoGain;
  e.result.test.margin = 2;
  e.result.power = {};
  md = ClaimsIndexMarkdown({"c1"}, {e}, {});
  EXPECT_THAT(md, HasSubstr("| none (margin +-2.00 points) | - |")) << md;
  // Its power: the equivalence test's at no difference.
  e.result.power = {0, 0.42, 9};
  md = ClaimsIndexMarkdown({"c1"}, {e}, {});
  EXPECT_THAT(md, HasSubstr("| none (margin +-2.00 points) | 0.42 (80%: 9 seeds) |")) << md;
  e.result.power = {};
  // A claim the paper gives no number for: the smallest effect the test could see.
  e.result.test.kind = ClaimKind::kGreater;
  e.result.has_paper_diff = false;
  e.result.comparison.mde80 = 3.25;
  md = ClaimsIndexMarkdown({"c1"}, {e}, {});
  EXPECT_THAT(md, HasSubstr("| - | 80% at +-3.25 |")) << md;
}

TEST(ClaimsIndexTest, TheShortTableLinksTheExperimentsFromOutsideTheTree) {
  SummaryEntry e = Entry("c1", "", "imitation_sim", "t_test", 6.5);
  e.result.has_paper_diff = true;
  e.result.paper_diff = 5.71;
  e.result.power = {5.71, 0.62, 9};
  const std::string md =
      ShortClaimsMarkdown({"c1", "c2", "c3"}, {e}, {{"c2", "params", "params/tables/params.md", "2.61x", "reproduced"}},
                          "reports/results/cpu/");
  EXPECT_THAT(md, HasSubstr("| # | Claim | Our effect, CI | Paper's effect | Power at it | Flagged runs | Verdict |"));
  EXPECT_THAT(md, HasSubstr("| 1 | c1 | +6.50 points, 95% CI [+5.50, +7.50] | +5.71 points | 0.62 (80%: 9 seeds) | none | "
                            "not reproduced ([imitation_sim](reports/results/cpu/imitation_sim/README.md)) |"))
      << md;
  EXPECT_THAT(md, HasSubstr("| 2 | c2 | 2.61x |  |  |  | reproduced ([params](reports/results/cpu/params/tables/params.md)) |"))
      << md;
  EXPECT_THAT(md, HasSubstr("| 3 | c3 |  |  |  |  | untested |")) << md;
}

TEST(ClaimsIndexTest, ReadsTheParameterClaim) {
  const std::string dir = TestTempDir("params");
  EXPECT_TRUE(ReadParamClaims(dir, "params")->empty());
  ASSERT_TRUE(MakeDirs(dir + "/tables").ok());
  ASSERT_TRUE(WriteFileAtomically(dir + "/tables/params_claims.csv",
                                  "claim,verdict,ours,paper,detail\n\"CARNet has fewer\",reproduced,2.6100,2.5,\"a, b\"\n")
                  .ok());
  auto claims = ReadParamClaims(dir, "params");
  ASSERT_TRUE(claims.ok()) << claims.status();
  ASSERT_EQ(claims->size(), 1u);
  EXPECT_EQ((*claims)[0].claim, "CARNet has fewer");
  EXPECT_EQ((*claims)[0].verdict, "reproduced");
  EXPECT_THAT((*claims)[0].effect, HasSubstr("2.6100x"));
}

}  // namespace
}  // namespace carnet::reports
