#include "reports/claims_index.h"

#include <cmath>
#include <filesystem>
#include <map>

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

}  // namespace

std::string ClaimsIndexMarkdown(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                                const std::vector<OutsideClaim>& outside) {
  std::string md = absl::StrCat(
      "## The paper's claims\n\n", "One line per claim of `published.json`. A claim tested by several tables shows "
      "the first test of each of its parts; the summary below has every test. Effects are A - B of the claim; the "
      "interval is the one the verdict rests on (95% t, or TOST's 90% for \"no noticeable gain\").\n\n",
      "| # | Claim | Tested in | Our effect | Verdict |\n|--:|:--|:--|:--|:--|\n");
  for (size_t i = 0; i < claims.size(); ++i) {
    const std::string& claim = claims[i];
    std::vector<std::string> where, effect, verdict;
    std::map<std::string, int> parts;  // part -> tests seen
    int more = 0;
    for (const SummaryEntry& e : entries) {
      const ClaimResult& r = e.result;
      if (r.test.claim != claim) continue;
      if (parts[r.test.part]++ > 0) {
        ++more;
        continue;
      }
      const std::string prefix = r.test.part.empty() ? "" : absl::StrCat(r.test.part, ": ");
      where.push_back(absl::StrCat(prefix, "[", e.experiment, " / ", r.table, "](", e.experiment, "/tables/",
                                   r.table, ".md)"));
      effect.push_back(absl::StrCat(prefix, r.a_model, " - ", r.b_model, " = ", Effect(r)));
      verdict.push_back(absl::StrCat(prefix, r.label));
    }
    for (const OutsideClaim& o : outside) {
      if (o.claim != claim) continue;
      where.push_back(absl::StrCat("[", o.where, "](", o.link, ")"));
      effect.push_back(o.effect);
      verdict.push_back(o.verdict);
    }
    if (where.empty()) {
      where.push_back("not tested by these experiments");
      effect.push_back("");
      verdict.push_back("untested");
    }
    if (more > 0) where.back() += absl::StrCat(" (and ", more, " more test", more > 1 ? "s" : "", " below)");
    absl::StrAppend(&md, "| ", i + 1, " | ", Cell(claim), " | ", Cell(absl::StrJoin(where, "; ")), " | ",
                    Cell(absl::StrJoin(effect, "; ")), " | ", Cell(absl::StrJoin(verdict, "; ")), " |\n");
  }
  return md + "\n";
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
