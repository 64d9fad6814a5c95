#include "reports/claims_figure.h"

#include <cmath>
#include <string>

#include "core/testing.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

using ::testing::HasSubstr;

SummaryEntry Entry(const std::string& claim, const std::string& part, const std::string& experiment, Verdict verdict,
                   double diff, Interval ci, double paper_effect) {
  SummaryEntry e;
  e.experiment = experiment;
  ClaimResult& r = e.result;
  r.test.claim = claim;
  r.test.part = part;
  r.verdict = verdict;
  r.label = VerdictLabel(verdict, "2.00 points");
  r.comparison.tested = true;
  r.comparison.test.diff = diff;
  r.comparison.ci95 = ci;
  r.power.effect = paper_effect;
  return e;
}

TEST(ClaimsFigureTest, EachPartsFirstTestOnThePapersScale) {
  const std::vector<std::string> claims = {"beats", "no gain", "less", "blur", "untested", "far"};
  SummaryEntry no_gain = Entry("no gain", "", "ablation_latent", Verdict::kInconclusive, 1.14, {}, 0);
  no_gain.result.test.kind = ClaimKind::kNoGain;
  no_gain.result.test.margin = 2;
  no_gain.result.comparison.ci90 = {-1.84, 4.11};
  SummaryEntry untested = Entry("untested", "", "sim_to_real", Verdict::kUntestable, 0, {}, 2.8);
  untested.result.comparison.tested = false;
  const std::vector<SummaryEntry> entries = {
      Entry("beats", "", "imitation_sim", Verdict::kReproduced, 6.5, {5.5, 7.5}, 5),
      Entry("beats", "", "imitation_sim", Verdict::kReproduced, 1, {0, 2}, 5),  // the claim's second test: not drawn
      no_gain,
      // A "less" claim: the paper's effect on our scale is negative.
      Entry("less", "", "ablation_rnn", Verdict::kInconclusive, -1, {-3, 1}, -2),
      Entry("blur", "MS-SSIM", "ablation_loss", Verdict::kInconclusive, 0.03, {-0.19, 0.24}, std::nan("")),
      untested,
      Entry("far", "", "rl_reward", Verdict::kInconclusive, 10, {-30, 50}, 20),
  };
  const ClaimsFigure f =
      MakeClaimsFigure(claims, entries, {{"untested", "params", "params/tables/params.md", "2.49x", "reproduced"}});
  ASSERT_EQ(f.plot.rows.size(), 4u);
  // 6.5 / 5 = 1.3, [1.1, 1.5].
  EXPECT_EQ(f.plot.rows[0].label, "1 imitation_sim");
  EXPECT_DOUBLE_EQ(f.plot.rows[0].estimate, 1.3);
  EXPECT_DOUBLE_EQ(f.plot.rows[0].low, 1.1);
  EXPECT_DOUBLE_EQ(f.plot.rows[0].high, 1.5);
  EXPECT_EQ(f.plot.groups[f.plot.rows[0].group], "reproduced");
  // By the margin, on the 90% interval: 1.14 / 2 = 0.57, [-0.92, 2.055].
  EXPECT_EQ(f.plot.rows[1].label, "2 ablation_latent");
  EXPECT_DOUBLE_EQ(f.plot.rows[1].estimate, 0.57);
  EXPECT_DOUBLE_EQ(f.plot.rows[1].low, -0.92);
  EXPECT_DOUBLE_EQ(f.plot.rows[1].high, 2.055);
  EXPECT_EQ(f.plot.groups[f.plot.rows[1].group], "inconclusive");
  // -1 / -2 = 0.5, [-3, 1] / -2 = [-0.5, 1.5] once ordered.
  EXPECT_DOUBLE_EQ(f.plot.rows[2].estimate, 0.5);
  EXPECT_DOUBLE_EQ(f.plot.rows[2].low, -0.5);
  EXPECT_DOUBLE_EQ(f.plot.rows[2].high, 1.5);
  // [-30, 50] / 20 = [-1.5, 2.5]: inside the frame [-3, 4], so the label is bare.
  EXPECT_EQ(f.plot.rows[3].label, "6 rl_reward");
  const ClaimsFigure wide = MakeClaimsFigure(
      {"far"}, {Entry("far", "", "rl_reward", Verdict::kInconclusive, 10, {-121.8, 624.9}, 20)});
  ASSERT_EQ(wide.plot.rows.size(), 1u);
  EXPECT_EQ(wide.plot.rows[0].label, "1 rl_reward [-6.1, 31.2]");  // beyond the frame: given in full
  ASSERT_EQ(f.unscaled.size(), 3u);
  EXPECT_EQ(f.unscaled[0], "4(1) ablation_loss: the paper gives no effect to scale by (inconclusive)");
  EXPECT_EQ(f.unscaled[1], "5 sim_to_real: not tested (cannot be tested here)");
  EXPECT_EQ(f.unscaled[2], "5 params: 2.49x, a count, not a test");

  const std::string md = ClaimsFigureMarkdown(f);
  EXPECT_THAT(md, HasSubstr("![Each claim's effect and interval on the paper's scale](figures/claims.png)"));
  EXPECT_THAT(md, HasSubstr("Not drawn: 4(1) ablation_loss: the paper gives no effect to scale by (inconclusive); "
                            "5 sim_to_real: not tested"));
  EXPECT_EQ(ClaimsFigureMarkdown(MakeClaimsFigure(claims, {})), "");
}

TEST(ClaimsFigureTest, TheRowsPlot) {
  const ClaimsFigure f = MakeClaimsFigure(
      {"c"}, {Entry("c", "", "imitation_sim", Verdict::kNotReproduced, 0.5, {-0.5, 1.5}, 4)});
  const std::string png = TestTempDir("claims_figure") + "/claims.png";
  EXPECT_TRUE(PlotIntervals(f.plot, png).ok()) << PlotIntervals(f.plot, png);
  EXPECT_EQ(f.plot.groups[f.plot.rows[0].group], "not reproduced");
}

}  // namespace
}  // namespace carnet::reports
