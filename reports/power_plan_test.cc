#include "reports/power_plan.h"

#include <cmath>

#include "gtest/gtest.h"
#include "reports/stats.h"

namespace carnet::reports {
namespace {

// a - b = {2, -3, 4, -1, 1}: R 4.2.2 (reports/testdata/independent_power.R)
// gives sd 2.70185, power 0.354732 at 2.5 with 5 seeds, MDE 4.544506 at 5
// seeds and 12 seeds for 80% power at 2.5.
const std::vector<double> kNoisyA = {77.0, 74.0, 79.0, 75.0, 76.5};
const std::vector<double> kNoisyB = {75.0, 77.0, 75.0, 76.0, 75.5};

SummaryEntry Entry(const std::string& experiment, ClaimKind kind, double paper_diff) {
  SummaryEntry e;
  e.experiment = experiment;
  e.profile = "cpu";
  e.metric = "metrics.test_accuracy";
  ClaimResult& r = e.result;
  r.test.claim = "CARNet-128 beats World Models on simulated imitation accuracy (about +6 points)";
  r.test.kind = kind;
  r.test.a = "x";
  r.test.b = "y";
  if (kind == ClaimKind::kNoGain) {
    r.test.claim = "latent 256 gives no noticeable gain over 128 on simulated data";
    r.test.margin = 2;
    r.test.margin_why = "why";
  }
  r.table = experiment;
  r.unit = "points";
  r.has_paper_diff = !std::isnan(paper_diff);
  r.paper_diff = paper_diff;
  r.comparison = *ComparePaired(kNoisyA, kNoisyB, kBootstrapSeed);
  AssessClaim(r, "");
  return e;
}

TEST(PowerPlan, MatchesAnIndependentComputationAndCountsSharedRunsOnce) {
  const std::vector<SummaryEntry> entries = {Entry("pilot_a", ClaimKind::kGreater, 2.5),
                                             Entry("pilot_b", ClaimKind::kGreater, 2.5),  // the same runs
                                             Entry("pilot_a", ClaimKind::kNoGain, std::nan(""))};
  const std::vector<PowerPlanRow> rows = PowerPlan(entries);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].n, 5);
  EXPECT_NEAR(rows[0].sd, 2.70185121722126, 1e-9);
  EXPECT_NEAR(rows[0].effect, 2.5, 1e-12);
  EXPECT_NEAR(rows[0].power_now, 0.354732093560531, 1e-7);
  EXPECT_NEAR(rows[0].mde_planned, 4.54450554982414, 1e-7);
  EXPECT_EQ(rows[0].seeds_for_80, 12);
  EXPECT_DOUBLE_EQ(rows[1].effect, 2.0);  // the margin
  // TOST's power to show +-2 with no true difference, and its seeds: R (reports/testdata/independent_tost_power.R).
  EXPECT_NEAR(rows[1].power_now, 0.104036444454106, 1e-7);
  EXPECT_EQ(rows[1].seeds_for_80, 18);
  EXPECT_NEAR(rows[1].mde_planned, 4.32419843874337, 1e-6);  // the narrowest margin 5 such seeds show

  const std::string md = PowerPlanMarkdown(entries);
  EXPECT_NE(md.find("| CARNet-128 beats World Models on simulated imitation accuracy (about +6 points) | pilot_a / "
                    "pilot_a | 5 | 2.70 | +2.50 | 0.35 | 4.54 | 12 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| latent 256 gives no noticeable gain over 128 on simulated data | pilot_a / pilot_a | 5 | 2.70 | "
                    "±2.00 | 0.10 | 4.32 | 18 |"),
            std::string::npos)
      << md;
  // Without a paper effect there is nothing to plan for but the detectable difference.
  const std::string no_effect = PowerPlanMarkdown({Entry("pilot_a", ClaimKind::kGreater, std::nan(""))});
  EXPECT_NE(no_effect.find("| 5 | 2.70 | not given | - | 4.54 | - |"), std::string::npos) << no_effect;
  EXPECT_EQ(PowerPlanMarkdown({}), "");
}

}  // namespace
}  // namespace carnet::reports
