#include "reports/table_writer.h"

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

struct ClaimOutcome {
  const ClaimTest* test;
  const RowStats* a;
  const RowStats* b;
  double diff = 0;
  Interval ci;
  bool tested = false;  // Welch needs n >= 2 per side
  WelchResult welch;
  bool holds = false;
  bool has_paper_diff = false;
  double paper_diff = 0;
};

std::string Fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  return absl::StrFormat("%.*f", decimals, v);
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

std::string KindName(ClaimTest::Kind kind) {
  switch (kind) {
    case ClaimTest::Kind::kGreater: return "greater";
    case ClaimTest::Kind::kLess: return "less";
    case ClaimTest::Kind::kNoGain: return "no_gain";
  }
  return "";
}

std::string Verdict(const ClaimOutcome& o) {
  if (!o.tested) return "cannot be tested here";
  return o.holds ? "holds here" : "does not hold here";
}

// "CARNet (latent size = 128) - World Models = +5.20 points [95% CI +4.60, +5.80], Welch t = ..."
std::string Evidence(const ClaimOutcome& o, const TableInput& in) {
  const int d = in.decimals;
  std::string s = absl::StrCat(o.a->variant->model, " - ", o.b->variant->model, " = ", Signed(o.diff, d), " ",
                               in.unit, " [95% CI ", Signed(o.ci.low, d), ", ", Signed(o.ci.high, d), "]");
  if (o.tested) {
    absl::StrAppend(&s, absl::StrFormat(", Welch t = %.2f, df = %.1f, ", o.welch.t, o.welch.df), PValue(o.welch.p));
  } else {
    absl::StrAppend(&s, absl::StrFormat(", n = %d and %d: the t-test needs at least 2 runs per model",
                                        o.a->summary.n, o.b->summary.n));
  }
  if (o.has_paper_diff) absl::StrAppend(&s, "; paper: ", Signed(o.paper_diff, d), " ", in.unit);
  return s;
}

absl::StatusOr<ClaimOutcome> EvaluateClaim(const ClaimTest& test, const std::map<std::string, const RowStats*>& rows,
                                           const TableInput& in) {
  ClaimOutcome o;
  o.test = &test;
  for (auto [id, slot] : {std::pair{&test.a, &o.a}, std::pair{&test.b, &o.b}}) {
    auto it = rows.find(*id);
    if (it == rows.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("table '", in.name, "': claim '", test.claim, "' names variant '", *id, "', not in the table"));
    }
    *slot = it->second;
  }
  o.diff = o.a->summary.mean - o.b->summary.mean;
  ASSIGN_OR_RETURN(o.ci, BootstrapMeanDiffCi(o.a->values, o.b->values, in.bootstrap_seed));
  o.tested = o.a->values.size() >= 2 && o.b->values.size() >= 2;
  if (o.tested) {
    ASSIGN_OR_RETURN(o.welch, WelchTTest(o.a->values, o.b->values));
    const bool significant = o.welch.p < in.alpha;
    switch (test.kind) {
      case ClaimTest::Kind::kGreater: o.holds = significant && o.diff > 0; break;
      case ClaimTest::Kind::kLess: o.holds = significant && o.diff < 0; break;
      case ClaimTest::Kind::kNoGain: o.holds = !(significant && o.diff > 0); break;
    }
  }
  if (o.a->paper != nullptr && o.b->paper != nullptr) {
    o.has_paper_diff = true;
    o.paper_diff = o.a->paper->mean - o.b->paper->mean;
  }
  return o;
}

std::string MeanStd(const Summary& s, int d, const std::string& pm) {
  return absl::StrCat(Fixed(s.mean, d), pm, Fixed(s.std, d));
}

std::string Markdown(const TableInput& in, const std::vector<RowStats>& rows, const std::vector<ClaimOutcome>& claims,
                     const PublishedTable* paper) {
  const int d = in.decimals;
  std::string md = absl::StrCat("## ", in.title, "\n\n");
  if (!in.context.empty()) absl::StrAppend(&md, in.context, "\n\n");
  absl::StrAppend(&md, "Metric: ", in.metric_label, " (", in.metric_note,
                  "). Ours: mean ± sample std over seeds, n runs, 95% bootstrap CI of the mean (percentile, ",
                  kBootstrapResamples, " resamples, seed ", in.bootstrap_seed, ").");
  if (paper != nullptr) {
    absl::StrAppend(&md, " Paper: \"", paper->caption, "\" (published.json `", in.published_table, "`).");
  }
  absl::StrAppend(&md, "\n\n| Model | Ours | n | 95% CI | Paper |\n|:--|--:|--:|:--|--:|\n");
  for (const RowStats& r : rows) {
    absl::StrAppend(&md, "| ", r.variant->model, " | ", MeanStd(r.summary, d, " ± "), " | ", r.summary.n, " | [",
                    Fixed(r.summary.ci.low, d), ", ", Fixed(r.summary.ci.high, d), "] | ",
                    r.paper ? absl::StrCat(Fixed(r.paper->mean, d), " ± ", Fixed(r.paper->std, d)) : "-", " |\n");
  }
  if (!claims.empty()) {
    absl::StrAppend(&md, "\n### Paper claims\n\n");
    for (const ClaimOutcome& o : claims) {
      const std::string what = o.test->part.empty()
                                   ? o.test->claim
                                   : absl::StrCat(o.test->part, " (part of the paper's claim \"", o.test->claim, "\")");
      absl::StrAppend(&md, "- **", Verdict(o), "**: ", what, ". ", Evidence(o, in), ".\n");
    }
  }
  absl::StrAppend(&md, "\n### Sources\n\n| Model | Seed | Value | Run directory |\n|:--|--:|--:|:--|\n");
  for (const RowStats& r : rows) {
    for (const RunValue& run : r.variant->runs) {
      absl::StrAppend(&md, "| ", r.variant->model, " | ", run.seed, " | ", Fixed(run.value, d + 2), " | `", run.run_dir,
                      "` |\n");
    }
  }
  return md;
}

std::string Latex(const TableInput& in, const std::vector<RowStats>& rows, bool has_paper) {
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
  absl::StrAppend(&tex, "    \\hline\n    \\end{tabular}%\n  \\label{tab:", in.name, "}%\n\\end{table}%\n");
  return tex;
}

std::string Csv(const std::vector<RowStats>& rows) {
  std::string csv = "variant,model,n,mean,std,ci95_low,ci95_high,paper_mean,paper_std,seeds,values,run_dirs\n";
  for (const RowStats& r : rows) {
    std::vector<std::string> seeds, values, dirs;
    for (const RunValue& run : r.variant->runs) {
      seeds.push_back(absl::StrCat(run.seed));
      values.push_back(Short(run.value));
      dirs.push_back(run.run_dir);
    }
    absl::StrAppend(&csv, CsvField(r.variant->variant), ",", CsvField(r.variant->model), ",", r.summary.n, ",",
                    Short(r.summary.mean), ",", Short(r.summary.std), ",", Short(r.summary.ci.low), ",",
                    Short(r.summary.ci.high), ",", r.paper ? Short(r.paper->mean) : "", ",",
                    r.paper ? Short(r.paper->std) : "", ",", absl::StrJoin(seeds, ";"), ",",
                    absl::StrJoin(values, ";"), ",", CsvField(absl::StrJoin(dirs, ";")), "\n");
  }
  return csv;
}

std::string ClaimsCsv(const std::vector<ClaimOutcome>& claims) {
  std::string csv =
      "claim,part,test,a,b,n_a,n_b,diff,ci95_low,ci95_high,welch_t,welch_df,welch_p,paper_diff,verdict\n";
  for (const ClaimOutcome& o : claims) {
    absl::StrAppend(&csv, CsvField(o.test->claim), ",", CsvField(o.test->part), ",", KindName(o.test->kind), ",", CsvField(o.test->a), ",",
                    CsvField(o.test->b), ",", o.a->summary.n, ",", o.b->summary.n, ",", Short(o.diff), ",",
                    Short(o.ci.low), ",", Short(o.ci.high), ",", o.tested ? Short(o.welch.t) : "", ",",
                    o.tested ? Short(o.welch.df) : "", ",", o.tested ? Short(o.welch.p) : "", ",",
                    o.has_paper_diff ? Short(o.paper_diff) : "", ",", Verdict(o), "\n");
  }
  return csv;
}

}  // namespace

absl::StatusOr<ClaimTest::Kind> ParseClaimKind(const std::string& name) {
  if (name == "greater") return ClaimTest::Kind::kGreater;
  if (name == "less") return ClaimTest::Kind::kLess;
  if (name == "no_gain") return ClaimTest::Kind::kNoGain;
  return absl::InvalidArgumentError(
      absl::StrCat("claim test '", name, "' is not one of: greater, less, no_gain"));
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
  std::map<std::string, const RowStats*> by_id;
  for (const RowStats& r : rows) by_id[r.variant->variant] = &r;
  std::vector<ClaimOutcome> claims;
  for (const ClaimTest& test : in.claims) {
    if (!published.HasClaim(test.claim)) {
      return absl::NotFoundError(
          absl::StrCat("table '", in.name, "': claim '", test.claim, "' is not a claim of published.json"));
    }
    ASSIGN_OR_RETURN(ClaimOutcome o, EvaluateClaim(test, by_id, in));
    claims.push_back(o);
  }
  RenderedTable out;
  out.markdown = Markdown(in, rows, claims, paper);
  out.latex = Latex(in, rows, paper != nullptr);
  out.csv = Csv(rows);
  out.claims_csv = ClaimsCsv(claims);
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
