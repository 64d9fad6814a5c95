#include "reports/claims_index.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet::reports {
namespace {

// The fields of one CSV line ("" quotes, no newlines inside fields).
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::string Cell(std::string s) {
  for (char& c : s) {
    if (c == '|' || c == '\n') c = ' ';
  }
  return s;
}

// "+1.18 points, 95% CI [-2.10, +4.46]" (the 90% interval for no_gain: TOST's).
std::string Effect(const ClaimResult& r) {
  const Comparison& c = r.comparison;
  const int d = r.decimals;
  std::string out = absl::StrFormat("%+.*f", d, c.test.diff);
  if (!r.unit.empty()) absl::StrAppend(&out, " ", r.unit);
  if (!c.tested || !std::isfinite(c.test.diff)) return absl::StrCat(out, " (no interval: too few runs)");
  const bool no_gain = r.test.kind == ClaimKind::kNoGain;
  const Interval& ci = no_gain ? c.ci90 : c.ci95;
  return absl::StrFormat("%s, %s CI [%+.*f, %+.*f]", out, no_gain ? "90%" : "95%", d, ci.low, d, ci.high);
}

// The paper's effect on our scale: its difference, or for a relative claim
// its relative difference times our mean of B (the paper's own in brackets).
std::string PaperEffect(const ClaimResult& r) {
  const int d = r.decimals;
  // "No noticeable gain": the paper's effect is none; the verdict rests on the equivalence margin.
  if (r.test.kind == ClaimKind::kNoGain) {
    return absl::StrFormat("none (margin +-%.*f%s%s)", d, r.test.margin, r.unit.empty() ? "" : " ", r.unit);
  }
  if (!r.has_paper_diff || std::isnan(r.power.effect)) return "-";
  std::string out = absl::StrFormat("%+.*f", d, r.power.effect);
  if (!r.unit.empty()) absl::StrAppend(&out, " ", r.unit);
  if (r.test.relative) {
    absl::StrAppend(&out, absl::StrFormat(" (paper %+.*f, %+.1f%% of B)", d, r.paper_diff,
                                          r.paper_b != 0 ? 100 * r.paper_diff / r.paper_b : std::nan("")));
  }
  return out;
}

// What this comparison's runs could see of the paper's effect: the power of
// its test there, and the seeds 80 % power would need.
std::string PowerCell(const ClaimResult& r) {
  // No paper effect (a claim without a number): the smallest effect this test had 80 % power to see.
  if (std::isnan(r.power.power)) {
    if (r.test.kind == ClaimKind::kNoGain || !std::isfinite(r.comparison.mde80)) return "-";  // untested
    return absl::StrFormat("80%% at +-%.*f", r.decimals, r.comparison.mde80);
  }
  std::string out = absl::StrFormat("%.2f", r.power.power);
  if (r.power.seeds_for_80 > 0) {
    absl::StrAppend(&out, " (80%: ", r.power.seeds_for_80 > 1000 ? std::string("> 1000") : absl::StrCat(r.power.seeds_for_80),
                    " seeds)");
  }
  return out;
}

// The runs of each side that failed a health check (train/health.h), "none" when none did.
std::string FlagsCell(const ClaimResult& r) {
  std::vector<std::string> sides;
  if (r.a_flagged > 0) sides.push_back(absl::StrCat(r.a_model, ": ", r.a_flagged, " of ", r.comparison.a.size(), " †"));
  if (r.b_flagged > 0) sides.push_back(absl::StrCat(r.b_model, ": ", r.b_flagged, " of ", r.comparison.b.size(), " †"));
  return sides.empty() ? "none" : absl::StrJoin(sides, ", ");
}

}  // namespace

namespace {

// One claim's cells: for each of its parts (its first test), or each outside
// answer, one entry; the "(1) " prefixes number a claim's parts.
struct ClaimCells {
  std::vector<std::string> where, effect, short_effect, paper, power, flags, verdict;
  std::vector<std::pair<std::string, std::string>> pages;  // where it was tested: name, page relative to the tree
  int more = 0;  // further tests of its parts, in the summary
};

ClaimCells CellsOf(const std::string& claim, const std::vector<SummaryEntry>& entries,
                   const std::vector<OutsideClaim>& outside) {
  ClaimCells c;
  std::map<std::string, int> parts;  // part -> tests seen
  for (const SummaryEntry& e : entries) {
    const ClaimResult& r = e.result;
    if (r.test.claim != claim) continue;
    if (parts[r.test.part]++ > 0) {
      ++c.more;
      continue;
    }
    const std::string prefix = r.test.part.empty() ? "" : absl::StrCat("(", parts.size(), ") ");
    c.where.push_back(absl::StrCat(prefix, r.test.part, r.test.part.empty() ? "" : ": ", "[", e.experiment, " / ",
                                   r.table, "](", e.experiment, "/tables/", r.table, ".md)"));
    c.effect.push_back(absl::StrCat(prefix, r.a_model, " - ", r.b_model, " = ", Effect(r)));
    c.short_effect.push_back(absl::StrCat(prefix, Effect(r)));
    c.paper.push_back(absl::StrCat(prefix, PaperEffect(r)));
    c.power.push_back(absl::StrCat(prefix, PowerCell(r)));
    c.flags.push_back(absl::StrCat(prefix, FlagsCell(r)));
    c.verdict.push_back(absl::StrCat(prefix, r.label));
    std::pair<std::string, std::string> page{e.experiment, e.experiment + "/README.md"};
    if (std::find(c.pages.begin(), c.pages.end(), page) == c.pages.end()) c.pages.push_back(std::move(page));
  }
  for (const OutsideClaim& o : outside) {
    if (o.claim != claim) continue;
    c.where.push_back(absl::StrCat("[", o.where, "](", o.link, ")"));
    c.effect.push_back(o.effect);
    c.short_effect.push_back(o.effect);
    c.verdict.push_back(o.verdict);
    c.pages.push_back({o.where, o.link});
  }
  if (c.where.empty()) c.where.push_back("not tested by these experiments");
  if (c.verdict.empty()) c.verdict.push_back("untested");
  return c;
}

std::string Joined(const std::vector<std::string>& cells) { return Cell(absl::StrJoin(cells, "; ")); }

}  // namespace

std::string ClaimsIndexMarkdown(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                                const std::vector<OutsideClaim>& outside) {
  std::string md = absl::StrCat(
      "## The paper's claims\n\n", "One line per claim of `published.json`. A claim tested by several tables shows "
      "the first test of each of its parts; the summary below has every test. Effects are A - B of the claim; the "
      "interval is the one the verdict rests on (95% t, or TOST's 90% for \"no noticeable gain\"). The paper's "
      "effect is on our scale (a relative claim: the paper's relative difference times our mean of B); the power is "
      "that of our test at the paper's effect, with the seeds 80% power there would need (where the paper gives no "
      "number: the smallest effect our test had 80% power to see; for \"no noticeable gain\", whose paper effect is "
      "none: the power of the equivalence test to show it were there no difference); flagged runs failed a "
      "health check (†, see the experiment's Health section) and are in the test, not dropped.\n\n",
      "| # | Claim | Tested in | Our effect | Paper's effect | Power at it | Flagged runs | Verdict |\n"
      "|--:|:--|:--|:--|:--|:--|:--|:--|\n");
  for (size_t i = 0; i < claims.size(); ++i) {
    ClaimCells c = CellsOf(claims[i], entries, outside);
    if (c.more > 0) c.where.back() += absl::StrCat(" (and ", c.more, " more test", c.more > 1 ? "s" : "", " below)");
    absl::StrAppend(&md, "| ", i + 1, " | ", Cell(claims[i]), " | ", Joined(c.where), " | ", Joined(c.effect), " | ",
                    Joined(c.paper), " | ", Joined(c.power), " | ", Joined(c.flags), " | ", Joined(c.verdict), " |\n");
  }
  return md + "\n";
}

std::string ShortClaimsMarkdown(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                                const std::vector<OutsideClaim>& outside, const std::string& link_prefix) {
  std::string md =
      "| # | Claim | Our effect, CI | Paper's effect | Power at it | Flagged runs | Verdict |\n"
      "|--:|:--|:--|:--|:--|:--|:--|\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const ClaimCells c = CellsOf(claims[i], entries, outside);
    std::vector<std::string> links;
    for (const auto& [name, page] : c.pages) links.push_back(absl::StrCat("[", name, "](", link_prefix, page, ")"));
    absl::StrAppend(&md, "| ", i + 1, " | ", Cell(claims[i]), " | ", Joined(c.short_effect), " | ", Joined(c.paper),
                    " | ", Joined(c.power), " | ", Joined(c.flags), " | ", Joined(c.verdict),
                    links.empty() ? "" : absl::StrCat(" (", absl::StrJoin(links, ", "), ")"), " |\n");
  }
  return md;
}

absl::StatusOr<std::vector<OutsideClaim>> ReadParamClaims(const std::string& dir, const std::string& where) {
  const std::string path = dir + "/tables/params_claims.csv";
  std::vector<OutsideClaim> out;
  if (!std::filesystem::exists(path)) return out;
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  std::vector<std::string> lines = absl::StrSplit(text, '\n', absl::SkipEmpty());
  if (lines.empty() || lines[0] != "claim,verdict,ours,paper,detail") {
    return absl::DataLossError(absl::StrCat(path, ": expected the header claim,verdict,ours,paper,detail"));
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = CsvFields(lines[i]);
    if (f.size() != 5) return absl::DataLossError(absl::StrCat(path, ": line ", i + 1, " has ", f.size(), " fields, not 5"));
    out.push_back({f[0], where, absl::StrCat(where, "/tables/params.md"),
                   absl::StrCat("World Models / CARNet parameters = ", f[2], "x (paper about ", f[3], "x; exact counts)"),
                   f[1]});
  }
  return out;
}

}  // namespace carnet::reports
