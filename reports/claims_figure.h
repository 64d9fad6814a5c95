// CLAIMS.md's figure: the claims on one scale, the paper's. Each claim's
// part is drawn by its first test (the rows of the claims index), its effect
// and the interval its verdict rests on divided by the paper's effect on our
// scale, so 0 is no difference and 1 the paper's effect whatever the unit
// (points, reward, a loss); a "no noticeable gain" claim is divided by its
// equivalence margin instead, so "equivalent" is an interval inside +-1.
// A test without either (the paper gives no number) is listed, not drawn.
#ifndef CARNET_REPORTS_CLAIMS_FIGURE_H_
#define CARNET_REPORTS_CLAIMS_FIGURE_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "reports/claims_index.h"
#include "reports/claims_summary.h"
#include "reports/figures.h"

namespace carnet::reports {

// The figure's path below a tree, as CLAIMS.md links it.
inline constexpr char kClaimsFigure[] = "figures/claims.png";

struct ClaimsFigure {
  IntervalPlot plot;                // rows labelled "<claim number>[(part)] <experiment>"
  std::vector<std::string> unscaled;  // "9(1) ablation_loss: no paper effect", likewise untested ones
};

// `claims` in published.json's order (their numbers are 1-based positions);
// the `outside` answers (a count, not a test) are listed as not drawn.
ClaimsFigure MakeClaimsFigure(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                              const std::vector<OutsideClaim>& outside = {});

// The Markdown below the index: the image, what its axis means, and what was
// not drawn ("" when nothing could be).
std::string ClaimsFigureMarkdown(const ClaimsFigure& figure);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_CLAIMS_FIGURE_H_
