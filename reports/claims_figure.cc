#include "reports/claims_figure.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace carnet::reports {
namespace {

// The verdict groups, in the key's order, and their colours (Okabe-Ito).
enum Group { kReproduced, kInconclusive, kNotReproduced, kContradicted };

Group GroupOf(Verdict v) {
  switch (v) {
    case Verdict::kReproduced:
    case Verdict::kEquivalent: return kReproduced;
    case Verdict::kNotReproduced: return kNotReproduced;
    case Verdict::kContradicted:
    case Verdict::kNotEquivalent: return kContradicted;
    default: return kInconclusive;
  }
}

// Wide enough for the paper's effect and the margins with room on both
// sides; farther values are drawn at the edge and their label says so.
constexpr double kXMin = -3, kXMax = 4;

}  // namespace

ClaimsFigure MakeClaimsFigure(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                              const std::vector<OutsideClaim>& outside) {
  ClaimsFigure f;
  IntervalPlot& plot = f.plot;
  plot.title = "The paper's claims on its own scale";
  plot.x_label = "our effect / the paper's effect (no-gain claims: / the equivalence margin)";
  plot.groups = {"reproduced", "inconclusive", "not reproduced", "contradicted"};
  plot.colors = {"#009E73", "#808080", "#E69F00", "#D55E00"};
  plot.lines = {{"none", 0}, {"paper / margin", 1}, {"-margin", -1}};
  plot.x_min = kXMin;
  plot.x_max = kXMax;
  for (size_t i = 0; i < claims.size(); ++i) {
    std::map<std::string, int> parts;  // part -> tests seen, as the index counts them
    for (const SummaryEntry& e : entries) {
      const ClaimResult& r = e.result;
      if (r.test.claim != claims[i] || parts[r.test.part]++ > 0) continue;
      const std::string name = absl::StrCat(i + 1, r.test.part.empty() ? "" : absl::StrCat("(", parts.size(), ")"),
                                            " ", e.experiment);
      const Comparison& c = r.comparison;
      const bool no_gain = r.test.kind == ClaimKind::kNoGain;
      const double scale = no_gain ? r.test.margin : r.power.effect;
      if (!c.tested || r.verdict == Verdict::kNotAssessed) {
        f.unscaled.push_back(absl::StrCat(name, ": not tested (", r.label, ")"));
        continue;
      }
      if (!std::isfinite(scale) || scale == 0) {
        f.unscaled.push_back(absl::StrCat(name, ": the paper gives no effect to scale by (", r.label, ")"));
        continue;
      }
      const Interval& ci = no_gain ? c.ci90 : c.ci95;
      IntervalRow row{name, c.test.diff / scale, ci.low / scale, ci.high / scale, GroupOf(r.verdict)};
      if (row.low > row.high) std::swap(row.low, row.high);  // a "less" claim: its paper effect is negative
      if (row.low < kXMin || row.high > kXMax) {
        absl::StrAppend(&row.label, absl::StrFormat(" [%.1f, %.1f]", row.low, row.high));
      }
      plot.rows.push_back(std::move(row));
    }
    for (const OutsideClaim& o : outside) {
      if (o.claim == claims[i]) f.unscaled.push_back(absl::StrCat(i + 1, " ", o.where, ": ", o.effect, ", a count, not a test"));
    }
  }
  return f;
}

std::string ClaimsFigureMarkdown(const ClaimsFigure& figure) {
  if (figure.plot.rows.empty()) return "";
  std::string md = absl::StrCat(
      "![Each claim's effect and interval on the paper's scale](", kClaimsFigure, ")\n\n",
      "Each part of a claim by its first test (the rows above), on the paper's scale: our effect and the interval "
      "its verdict rests on (95% t; TOST's 90% for \"no noticeable gain\"), divided by the paper's effect on our "
      "scale, so 0 is no difference and 1 the paper's effect; a \"no noticeable gain\" claim is divided by its "
      "margin, so it is shown equivalent when its interval lies inside +-1. The colour is the verdict. An interval "
      "beyond the frame is drawn to its edge and its label gives it in full.");
  if (!figure.unscaled.empty()) {
    absl::StrAppend(&md, " Not drawn: ", absl::StrJoin(figure.unscaled, "; "), ".");
  }
  return absl::StrCat(md, "\n\n");
}

}  // namespace carnet::reports
