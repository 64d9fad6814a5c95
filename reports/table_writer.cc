#include "reports/table_writer.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet::reports {
namespace {

struct RowStats {
  const VariantResult* variant;
  std::vector<double> values;
  Summary summary;
  const PublishedRow* paper = nullptr;
};

struct ReferenceStats {
  const ReferenceResult* reference;
  Summary summary;
};

std::string Fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  return absl::StrFormat("%.*f", decimals, v);
}

// One value is printed alone (an unseeded driver has no spread over seeds).
std::string ReferenceValue(const Summary& s, int d, const std::string& pm) {
  return s.n == 1 ? Fixed(s.mean, d) : absl::StrCat(Fixed(s.mean, d), pm, Fixed(s.std, d));
}

std::string Signed(double v, int decimals) { return absl::StrFormat("%+.*f", decimals, v); }

std::string Short(double v) { return std::isnan(v) ? "" : absl::StrFormat("%.6g", v); }

std::string PValue(double p) { return p < 1e-4 ? "p < 0.0001" : absl::StrFormat("p = %.4f", p); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  return absl::StrCat("\"", absl::StrReplaceAll(s, {{"\"", "\"\""}}), "\"");
}

std::string LatexEscape(const std::string& s) {
  return absl::StrReplaceAll(s, {{"\\", "\\textbackslash{}"},
                                 {"%", "\\%"},
                                 {"&", "\\&"},
                                 {"_", "\\_"},
                                 {"#", "\\#"},
                                 {"$", "\\$"},
                                 {"{", "\\{"},
                                 {"}", "\\}"}});
}

std::string Bracket(const Interval& i, int d) { return absl::StrCat("[", Signed(i.low, d), ", ", Signed(i.high, d), "]"); }

// "bootstrap 95% CI [..]", or why there is none.
std::string Bootstrap(const Comparison& c, int d) {
  if (!c.has_bootstrap) return absl::StrCat("no bootstrap interval (fewer than ", kMinBootstrapRuns, " runs per side)");
  return absl::StrCat("bootstrap 95% CI ", Bracket(c.bootstrap95, d), c.paired ? " (resampling seeds)" : "");
}

std::string WithUnit(const std::string& number, const std::string& unit) {
  return unit.empty() ? number : absl::StrCat(number, " ", unit);
}

absl::StatusOr<ClaimResult> EvaluateClaim(const ClaimTest& test, const std::map<std::string, const RowStats*>& rows,
                                          const TableInput& in) {
  const RowStats* sides[2] = {nullptr, nullptr};
  for (int i = 0; i < 2; ++i) {
    const std::string& id = i == 0 ? test.a : test.b;
    auto it = rows.find(id);
    if (it == rows.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("table '", in.name, "': claim '", test.claim, "' names variant '", id, "', not in the table"));
    }
    sides[i] = it->second;
  }
  if (test.kind == ClaimKind::kNoGain && !(test.margin > 0)) {
    return absl::InvalidArgumentError(absl::StrCat("table '", in.name, "': no_gain claim '", test.claim,
                                                   "' needs an equivalence margin > 0, got ", test.margin));
  }
  ClaimResult r;
  r.test = test;
  r.table = in.name;
  r.a_model = sides[0]->variant->model;
  r.b_model = sides[1]->variant->model;
  r.unit = in.unit;
  r.decimals = in.decimals;
  std::vector<SeededValue> a, b;
  for (const RunValue& run : sides[0]->variant->runs) {
    a.push_back({run.seed, run.value});
    r.a_flagged += run.flag.empty() ? 0 : 1;
  }
  for (const RunValue& run : sides[1]->variant->runs) {
    b.push_back({run.seed, run.value});
    r.b_flagged += run.flag.empty() ? 0 : 1;
  }
  ASSIGN_OR_RETURN(r.comparison, CompareBySeed(a, b, in.bootstrap_seed, in.alpha));
  if (sides[0]->paper != nullptr && sides[1]->paper != nullptr) {
    r.has_paper_diff = true;
    r.paper_diff = sides[0]->paper->mean - sides[1]->paper->mean;
    r.paper_b = sides[1]->paper->mean;
  }
  AssessClaim(r, in.not_assessed);
  return r;
}

std::string MeanStd(const Summary& s, int d, const std::string& pm) {
  return absl::StrCat(Fixed(s.mean, d), pm, Fixed(s.std, d));
}

std::string Markdown(const TableInput& in, const std::vector<RowStats>& rows,
                     const std::vector<ReferenceStats>& references, const std::vector<ClaimResult>& claims,
                     const PublishedTable* paper) {
  const int d = in.decimals;
  std::string md = absl::StrCat("## ", in.title, "\n\n");
  if (!in.context.empty()) absl::StrAppend(&md, in.context, "\n\n");
  absl::StrAppend(&md, "Metric: ", in.metric_label, " (", in.metric_note,
                  "). Ours: mean ± sample std over seeds, n runs, 95% bootstrap CI of the mean (percentile, ",
                  kBootstrapResamples, " resamples, seed ", in.bootstrap_seed, "; only from ", kMinBootstrapRuns,
                  " runs on: the bootstrap of fewer values is little more than their range).");
  if (paper != nullptr) {
    absl::StrAppend(&md, " Paper", paper->paper_table.empty() ? "" : absl::StrCat(" Table ", paper->paper_table), ": \"",
                    paper->caption, "\" (published.json `", in.published_table, "`).");
  }
  if (!references.empty()) {
    absl::StrAppend(&md, " Reference rows (in italics): drivers that are not variants, read from the runs' "
                         "reference-rows files (n = the driver's distinct seeds); no claim tests them.");
  }
  if (!in.note.empty()) absl::StrAppend(&md, "\n\n", in.note);
  absl::StrAppend(&md, "\n\n| Model | Ours | n | 95% CI | Paper |\n|:--|--:|--:|:--|--:|\n");
  std::vector<std::string> flagged;  // footnote lines
  for (const RowStats& r : rows) {
    int k = 0;
    for (const RunValue& run : r.variant->runs) {
      if (run.flag.empty()) continue;
      ++k;
      flagged.push_back(absl::StrCat(r.variant->model, ", seed ", run.seed, ": ", run.flag));
    }
    const std::string n = k == 0 ? absl::StrCat(r.summary.n) : absl::StrCat(r.summary.n, " (", k, " †)");
    const std::string ci = r.summary.n >= kMinBootstrapRuns
                               ? absl::StrCat("[", Fixed(r.summary.ci.low, d), ", ", Fixed(r.summary.ci.high, d), "]")
                               : absl::StrCat("- (n < ", kMinBootstrapRuns, ")");
    absl::StrAppend(&md, "| ", r.variant->model, " | ", MeanStd(r.summary, d, " ± "), " | ", n, " | ", ci, " | ",
                    r.paper ? absl::StrCat(Fixed(r.paper->mean, d), " ± ", Fixed(r.paper->std, d)) : "-", " |\n");
  }
  for (const ReferenceStats& r : references) {
    absl::StrAppend(&md, "| *", r.reference->model, "* | ", ReferenceValue(r.summary, d, " ± "), " | ", r.summary.n,
                    " | ",
                    r.summary.n < kMinBootstrapRuns
                        ? absl::StrCat("- (n < ", kMinBootstrapRuns, ")")
                        : absl::StrCat("[", Fixed(r.summary.ci.low, d), ", ", Fixed(r.summary.ci.high, d), "]"),
                    " | - |\n");
  }
  if (!flagged.empty()) {
    absl::StrAppend(&md, "\n† ", flagged.size(), flagged.size() == 1 ? " run fails" : " runs fail",
                    " a health check (a degenerate model; counted in the statistics, and named here): ",
                    absl::StrJoin(flagged, "; "), ".\n");
  }
  if (!claims.empty()) {
    absl::StrAppend(&md, "\n### Paper claims\n\n");
    if (!in.not_assessed.empty()) {
      absl::StrAppend(&md, "Claims are not assessed at the ", in.not_assessed,
                      ": its runs only check that the pipeline works end to end.\n\n");
    }
    for (const ClaimResult& r : claims) {
      const std::string what = r.test.part.empty()
                                   ? r.test.claim
                                   : absl::StrCat(r.test.part, " (part of the paper's claim \"", r.test.claim, "\")");
      absl::StrAppend(&md, "- **", r.label, "**: ", what, ". ", ClaimEvidence(r), ".\n");
    }
  }
  absl::StrAppend(&md, "\n### Sources\n\n| Model | Seed | Value | Run directory |\n|:--|--:|--:|:--|\n");
  for (const RowStats& r : rows) {
    for (const RunValue& run : r.variant->runs) {
      absl::StrAppend(&md, "| ", r.variant->model, " | ", run.seed, " | ", Fixed(run.value, d + 2),
                      run.flag.empty() ? "" : " †", " | `", run.run_dir, "` |\n");
    }
  }
  for (const ReferenceStats& r : references) {
    for (const RunValue& run : r.reference->runs) {
      absl::StrAppend(&md, "| *", r.reference->model, "* | ", r.reference->seeded ? absl::StrCat(run.seed) : "-",
                      " | ", Fixed(run.value, d + 2), " | `", run.run_dir, "` |\n");
    }
  }
  return md;
}

std::string Latex(const TableInput& in, const std::vector<RowStats>& rows,
                  const std::vector<ReferenceStats>& references, bool has_paper) {
  const int d = in.decimals;
  std::string tex = absl::StrCat(
      "% Generated by //reports:render; the runs behind every number are listed in ", in.name, ".csv.\n",
      "\\begin{table}[htbp]\n\\renewcommand{\\arraystretch}{1.5}\n  \\centering\n  \\caption{", LatexEscape(in.title),
      ". Mean $\\pm$ std over seeds.}\n    \\begin{tabular}{p{40mm}c", has_paper ? "c" : "", "}\n    \\hline\n",
      "    \\textbf{Model} & \\textbf{", LatexEscape(in.metric_label), " (ours)}",
      has_paper ? " & \\textbf{Paper}" : "", " \\\\\n    \\hline\n");
  for (const RowStats& r : rows) {
    absl::StrAppend(&tex, "    ", LatexEscape(r.variant->model), " & ", MeanStd(r.summary, d, " $\\pm$ "));
    if (has_paper) {
      absl::StrAppend(&tex, " & ",
                      r.paper ? absl::StrCat(Fixed(r.paper->mean, d), " $\\pm$ ", Fixed(r.paper->std, d)) : "--");
    }
    absl::StrAppend(&tex, " \\\\\n");
  }
  if (!references.empty()) absl::StrAppend(&tex, "    \\hline\n");
  for (const ReferenceStats& r : references) {
    absl::StrAppend(&tex, "    \\textit{", LatexEscape(r.reference->model), "} & ",
                    ReferenceValue(r.summary, d, " $\\pm$ "), has_paper ? " & --" : "", " \\\\\n");
  }
  absl::StrAppend(&tex, "    \\hline\n    \\end{tabular}%\n  \\label{tab:", in.name, "}%\n\\end{table}%\n");
  return tex;
}

std::string Csv(const std::vector<RowStats>& rows, const std::vector<ReferenceStats>& references) {
  std::string csv = "variant,model,n,mean,std,ci95_low,ci95_high,paper_mean,paper_std,seeds,values,run_dirs,flags\n";
  for (const RowStats& r : rows) {
    std::vector<std::string> seeds, values, dirs, flags;
    for (const RunValue& run : r.variant->runs) {
      seeds.push_back(absl::StrCat(run.seed));
      values.push_back(Short(run.value));
      dirs.push_back(run.run_dir);
      flags.push_back(run.flag);
    }
    absl::StrAppend(&csv, CsvField(r.variant->variant), ",", CsvField(r.variant->model), ",", r.summary.n, ",",
                    Short(r.summary.mean), ",", Short(r.summary.std), ",", Short(r.summary.ci.low), ",",
                    Short(r.summary.ci.high), ",", r.paper ? Short(r.paper->mean) : "", ",",
                    r.paper ? Short(r.paper->std) : "", ",", absl::StrJoin(seeds, ";"), ",",
                    absl::StrJoin(values, ";"), ",", CsvField(absl::StrJoin(dirs, ";")), ",",
                    // One entry per run where any run is flagged, else empty.
                    std::all_of(flags.begin(), flags.end(), [](const std::string& f) { return f.empty(); })
                        ? ""
                        : CsvField(absl::StrJoin(flags, ";")),
                    "\n");
  }
  // Reference rows: variant "reference:<id>", no paper value; seeds only for seeded drivers.
  for (const ReferenceStats& r : references) {
    std::vector<std::string> seeds, values, dirs;
    for (const RunValue& run : r.reference->runs) {
      if (r.reference->seeded) seeds.push_back(absl::StrCat(run.seed));
      values.push_back(Short(run.value));
      dirs.push_back(run.run_dir);
    }
    absl::StrAppend(&csv, CsvField(absl::StrCat("reference:", r.reference->id)), ",", CsvField(r.reference->model),
                    ",", r.summary.n, ",", Short(r.summary.mean), ",", Short(r.summary.std), ",",
                    Short(r.summary.ci.low), ",", Short(r.summary.ci.high), ",,,", absl::StrJoin(seeds, ";"), ",",
                    absl::StrJoin(values, ";"), ",", CsvField(absl::StrJoin(dirs, ";")), ",\n");
  }
  return csv;
}

std::string ClaimsCsv(const std::vector<ClaimResult>& claims) {
  std::string csv =
      "claim,part,test,a,b,paired,n_a,n_b,diff,se,df,t,p,ci95_low,ci95_high,ci90_low,ci90_high,bootstrap95_low,"
      "bootstrap95_high,mde80,margin,tost_p,beyond_margin_p,paper_diff,paper_effect,power_at_paper_effect,"
      "seeds_for_80_power,verdict\n";
  for (const ClaimResult& r : claims) {
    const Comparison& c = r.comparison;
    const bool t = c.tested && r.verdict != Verdict::kNotAssessed;
    const bool eq = r.test.kind == ClaimKind::kNoGain;
    absl::StrAppend(&csv, CsvField(r.test.claim), ",", CsvField(r.test.part), ",", ClaimKindName(r.test.kind), ",",
                    CsvField(r.test.a), ",", CsvField(r.test.b), ",", c.paired ? "yes" : "no", ",", c.a.size(), ",",
                    c.b.size(), ",", Short(c.test.diff), ",");
    absl::StrAppend(&csv, t ? Short(c.test.se) : "", ",", t ? Short(c.test.df) : "", ",", t ? Short(c.test.t) : "",
                    ",", t ? Short(c.test.p) : "", ",", t ? Short(c.ci95.low) : "", ",", t ? Short(c.ci95.high) : "",
                    ",", t ? Short(c.ci90.low) : "", ",", t ? Short(c.ci90.high) : "", ",",
                    c.has_bootstrap ? Short(c.bootstrap95.low) : "", ",", c.has_bootstrap ? Short(c.bootstrap95.high) : "",
                    ",", t ? Short(c.mde80) : "", ",", eq ? Short(r.test.margin) : "",
                    ",", t && eq ? Short(TostP(c, r.test.margin)) : "", ",",
                    t && eq ? Short(BeyondMarginP(c, r.test.margin)) : "", ",", r.has_paper_diff ? Short(r.paper_diff) : "", ",",
                    Short(r.power.effect), ",", Short(r.power.power), ",",
                    r.power.seeds_for_80 > 0 ? absl::StrCat(r.power.seeds_for_80) : "", ",", CsvField(r.label), "\n");
  }
  return csv;
}

// (mean a - mean b) / mean b, ours and the paper's: a claim stated in percent
// compares on a scale that does not depend on the reward's units. Undefined
// (and said so) when a mean of b is not positive.
std::string RelativeDifference(const ClaimResult& r) {
  auto percent = [](double diff, double base) {
    return base > 0 ? absl::StrFormat("%+.1f %%", 100 * diff / base) : std::string("undefined (its mean is not positive)");
  };
  const double b = Mean(r.comparison.b);
  std::string s = absl::StrCat("relative to the mean of ", r.b_model, ": ", percent(Mean(r.comparison.a) - b, b));
  if (r.has_paper_diff) absl::StrAppend(&s, " (paper: ", percent(r.paper_diff, r.paper_b), ")");
  return s;
}

}  // namespace

void AssessClaim(ClaimResult& r, const std::string& not_assessed) {
  double effect = std::numeric_limits<double>::quiet_NaN();
  if (r.test.kind != ClaimKind::kNoGain && r.has_paper_diff) {
    // On another scale than the paper's, its effect is its relative one.
    // (Undefined where either mean of b is not positive, as the relative
    // difference is.)
    const double our_b = r.comparison.b.empty() ? 0 : Mean(r.comparison.b);
    effect = !r.test.relative ? r.paper_diff
             : r.paper_b > 0 && our_b > 0 ? r.paper_diff / r.paper_b * our_b
                                          : std::numeric_limits<double>::quiet_NaN();
  }
  r.power = r.test.kind == ClaimKind::kNoGain ? PowerToShowEquivalence(r.comparison, r.test.margin)
                                              : PowerAtEffect(r.comparison, effect);
  r.verdict =
      not_assessed.empty() ? Decide(r.test.kind, r.test.margin, r.comparison, effect) : Verdict::kNotAssessed;
  r.label = VerdictLabel(r.verdict, WithUnit(Fixed(r.test.margin, r.decimals), r.unit), not_assessed);
  r.p = ClaimP(r.test.kind, r.test.margin, r.comparison);
}

std::string ClaimEvidence(const ClaimResult& r) {
  const Comparison& c = r.comparison;
  const int d = r.decimals;
  auto num = [&](double v) { return WithUnit(Signed(v, d), r.unit); };
  std::string s = absl::StrCat(r.a_model, " - ", r.b_model, " = ", num(c.test.diff));
  if (c.paired) {
    absl::StrAppend(&s, ", paired by seed (", c.a.size(), " seeds, both sides run with each)");
  } else {
    absl::StrAppend(&s, ", unpaired (n = ", c.a.size(), " and ", c.b.size(), ", not the same seeds)");
  }
  const std::string relative = r.test.relative ? absl::StrCat("; ", RelativeDifference(r)) : "";
  if (r.verdict == Verdict::kNotAssessed) return s + relative;
  if (!c.tested) {
    return absl::StrCat(s, "; a t-test needs at least 2 runs per model",
                        r.has_paper_diff ? absl::StrCat("; paper: ", num(r.paper_diff)) : "", relative);
  }
  const std::string test = c.paired ? "paired" : "Welch";
  if (r.test.kind == ClaimKind::kNoGain) {
    const std::string margin = WithUnit(Fixed(r.test.margin, d), r.unit);
    absl::StrAppend(&s, ", 90% CI ", Bracket(c.ci90, d), " (the equivalence test's interval), ", Bootstrap(c, d),
                    "; margin ±", margin, " (", r.test.margin_why, "); ", test,
                    absl::StrFormat(" TOST: df = %.*f, ", c.paired ? 0 : 1, c.test.df), PValue(TostP(c, r.test.margin)));
    if (std::fabs(c.test.diff) > r.test.margin) {
      absl::StrAppend(&s, "; test of a difference beyond ±", margin, ": ", PValue(BeyondMarginP(c, r.test.margin)));
    }
    if (r.verdict == Verdict::kInconclusive && !std::isnan(r.power.power)) {
      absl::StrAppend(&s, absl::StrFormat("; were there no difference, this test would show it with power %.2f",
                                          r.power.power),
                      ", 80% power needs ",
                      r.power.seeds_for_80 > 1000 ? std::string("more than 1000") : absl::StrCat(r.power.seeds_for_80),
                      " seeds");
    }
  } else {
    absl::StrAppend(&s, ", 95% CI ", Bracket(c.ci95, d), ", ", Bootstrap(c, d), "; ", test,
                    absl::StrFormat(" t = %.2f, df = %.*f, ", c.test.t, c.paired ? 0 : 1, c.test.df), PValue(c.test.p));
    if (r.verdict == Verdict::kNotReproduced) {
      absl::StrAppend(&s, "; the interval excludes the paper's effect");
    }
    if (r.verdict == Verdict::kNotReproduced || r.verdict == Verdict::kInconclusive) {
      absl::StrAppend(&s, "; with this n and spread a difference of ", WithUnit(Fixed(c.mde80, d), r.unit),
                      " or more is detected with 80% power");
      if (!std::isnan(r.power.power)) {
        absl::StrAppend(&s, absl::StrFormat("; power at the paper's effect: %.2f", r.power.power), ", 80% power there needs ",
                        r.power.seeds_for_80 > 1000 ? std::string("more than 1000") : absl::StrCat(r.power.seeds_for_80),
                        " seeds");
      } else {
        absl::StrAppend(&s, "; the paper gives no effect size to test against");
      }
    }
  }
  if (r.has_paper_diff) absl::StrAppend(&s, "; paper: ", num(r.paper_diff));
  if (r.test.relative && !std::isnan(r.power.effect)) {
    absl::StrAppend(&s, "; the paper's effect on this scale: its relative difference times our ", r.b_model,
                    " mean = ", num(r.power.effect));
  }
  if (r.a_flagged + r.b_flagged > 0) {
    absl::StrAppend(&s, "; runs failing a health check (†): ", r.a_model, " ", r.a_flagged, " of ", c.a.size(), ", ",
                    r.b_model, " ", r.b_flagged, " of ", c.b.size());
  }
  return s + relative;
}

absl::StatusOr<RenderedTable> RenderTable(const TableInput& in, const Published& published) {
  const PublishedTable* paper = nullptr;
  if (!in.published_table.empty()) {
    ASSIGN_OR_RETURN(paper, published.Table(in.published_table));
  }
  std::vector<RowStats> rows;
  rows.reserve(in.rows.size());
  for (const VariantResult& v : in.rows) {
    RowStats r;
    r.variant = &v;
    if (v.runs.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("table '", in.name, "': variant '", v.variant, "' has no finished runs"));
    }
    for (const RunValue& run : v.runs) r.values.push_back(run.value);
    ASSIGN_OR_RETURN(r.summary, Summarize(r.values, in.bootstrap_seed));
    if (!v.paper_model.empty()) {
      if (paper == nullptr) {
        return absl::InvalidArgumentError(absl::StrCat("table '", in.name, "': variant '", v.variant,
                                                       "' has paper_model but the table has no published_table"));
      }
      r.paper = paper->Find(v.paper_model);
      if (r.paper == nullptr) {
        return absl::NotFoundError(absl::StrCat("table '", in.name, "': paper_model '", v.paper_model,
                                                "' is not a row of published table '", in.published_table, "'"));
      }
    }
    rows.push_back(std::move(r));
  }
  std::vector<ReferenceStats> references;
  for (const ReferenceResult& ref : in.references) {
    if (ref.runs.empty()) continue;
    std::vector<double> values;
    for (const RunValue& run : ref.runs) values.push_back(run.value);
    ASSIGN_OR_RETURN(Summary summary, Summarize(values, in.bootstrap_seed));
    references.push_back({&ref, summary});
  }
  std::map<std::string, const RowStats*> by_id;
  for (const RowStats& r : rows) by_id[r.variant->variant] = &r;
  std::vector<ClaimResult> claims;
  for (const ClaimTest& test : in.claims) {
    if (!published.HasClaim(test.claim)) {
      return absl::NotFoundError(
          absl::StrCat("table '", in.name, "': claim '", test.claim, "' is not a claim of published.json"));
    }
    ASSIGN_OR_RETURN(ClaimResult r, EvaluateClaim(test, by_id, in));
    claims.push_back(std::move(r));
  }
  RenderedTable out;
  out.markdown = Markdown(in, rows, references, claims, paper);
  TableInput bare = in;
  bare.context.clear();
  out.section = Markdown(bare, rows, references, claims, paper);
  out.latex = Latex(in, rows, references, paper != nullptr);
  out.csv = Csv(rows, references);
  out.claims_csv = ClaimsCsv(claims);
  out.claims = std::move(claims);
  return out;
}

absl::Status WriteTable(const std::string& dir, const std::string& name, const RenderedTable& table) {
  RETURN_IF_ERROR(MakeDirs(dir));
  RETURN_IF_ERROR(WriteFileAtomically(absl::StrCat(dir, "/", name, ".md"), table.markdown));
  RETURN_IF_ERROR(WriteFileAtomically(absl::StrCat(dir, "/", name, ".tex"), table.latex));
  RETURN_IF_ERROR(WriteFileAtomically(absl::StrCat(dir, "/", name, ".csv"), table.csv));
  return WriteFileAtomically(absl::StrCat(dir, "/", name, "_claims.csv"), table.claims_csv);
}

}  // namespace carnet::reports
