// The one table writer of every experiment: per variant the per-seed values of
// one metric become mean +- sample std, n and a 95% bootstrap CI beside the
// paper's value; each paper claim the table can test gets a verdict in the
// words of reports/verdict.h, with the statistics it rests on (paired by seed
// where the variants share seeds, else Welch). Written as Markdown, LaTeX
// (laid out like the paper's tables: model | metric) and CSV, and every
// number lists the run directories it came from.
#ifndef CARNET_REPORTS_TABLE_WRITER_H_
#define CARNET_REPORTS_TABLE_WRITER_H_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/published.h"
#include "reports/stats.h"
#include "reports/verdict.h"

namespace carnet::reports {

// One finished run's value, and where it came from.
struct RunValue {
  uint64_t seed = 0;
  double value = 0;
  std::string run_dir;  // as it should be printed (relative to the experiment output)
  // The health checks the run failed (train/health.h; "" = none), e.g.
  // "vae kl_per_dim 0.0001 < 0.05": the tables mark such a run and the claim
  // lines count them, so a degenerate run is never averaged in silently.
  std::string flag;
};

struct VariantResult {
  std::string variant;      // short id, e.g. "carnet128"
  std::string model;        // printed name, e.g. "CARNet (latent size = 128)"
  std::string paper_model;  // row of the published table ("" = the paper has none)
  std::vector<RunValue> runs;
};

// A driver that is not a variant (e.g. the autopilot in the DQN's
// evaluation episodes): a row beside the variants' that no claim tests.
// Its values come from reference-rows files (CONTRACTS.md), one per
// distinct seed of the driver; an unseeded driver has one value.
struct ReferenceResult {
  std::string id;     // e.g. "autopilot"
  std::string model;  // printed name
  bool seeded = false;
  std::vector<RunValue> runs;  // run_dir: the file the value came from
};

// A paper claim tested as a comparison of two variants' means.
struct ClaimTest {
  using Kind = ClaimKind;
  std::string claim;  // the claim's text, exactly as in published.json
  std::string part;   // the part tested when the claim says two things ("" = all of it)
  Kind kind = Kind::kGreater;
  std::string a, b;   // variant ids
  double margin = 0;       // no_gain only: the equivalence margin, in the table's unit (> 0)
  std::string margin_why;  // no_gain only: one line on why that margin
  // For claims the paper states in percent on a scale ours does not share
  // (the DQN reward): the difference is also stated relative to b's mean,
  // and the paper's effect on our scale is its relative difference times
  // our b's mean (not its absolute difference).
  bool relative = false;
};

// What one table found about one claim test.
struct ClaimResult {
  ClaimTest test;
  std::string table;             // TableInput::name
  std::string a_model, b_model;  // printed names
  std::string unit;
  int decimals = 2;
  Comparison comparison;
  Verdict verdict = Verdict::kUntestable;
  std::string label;             // VerdictLabel of verdict
  double p = 0;                  // ClaimP: the p-value the verdict rests on (NaN untested)
  bool has_paper_diff = false;
  double paper_diff = 0;             // the published table's mean(a) - mean(b)
  double paper_b = 0;                // the paper's mean of b, when has_paper_diff
  int a_flagged = 0, b_flagged = 0;  // runs of each side that failed a health check
  // The paper's effect x on our scale (paper_diff, or with `relative`
  // paper_diff / paper_b x our mean(b)) and what this comparison could
  // decide about it.
  PowerAt power;
};

// Sets r.verdict, r.label and r.p from r.test and r.comparison; with a
// non-empty `not_assessed` reason the verdict is kNotAssessed.
void AssessClaim(ClaimResult& r, const std::string& not_assessed);

// The statistics of a claim result as one sentence (without the verdict):
// the difference, how it was tested, intervals, the p-value, the detectable
// effect or the margin where the verdict needs them, the paper's difference.
std::string ClaimEvidence(const ClaimResult& r);

struct TableInput {
  std::string name;          // file stem and LaTeX label, e.g. "imitation_sim"
  std::string title;         // e.g. "Imitation learning, simulated data (paper Table VI)"
  std::string metric_label;  // column header, e.g. "Classification Accuracy %"
  std::string metric_note;   // what the number is, e.g. "best validation accuracy of each run"
  std::string unit;          // for differences, e.g. "points"
  std::string published_table;  // key in published.json ("" = none)
  std::string context;       // a line about the data/profile the numbers come from
  std::string note;          // a paragraph under the metric line ("" = none)
  std::vector<VariantResult> rows;
  std::vector<ReferenceResult> references;  // listed after the rows, tested by no claim
  std::vector<ClaimTest> claims;
  int decimals = 2;
  double alpha = 0.05;
  uint64_t bootstrap_seed = kBootstrapSeed;
  // Non-empty: claims are not assessed, for this reason (e.g. "smoke
  // profile"); their lines keep the difference but no test or verdict.
  std::string not_assessed;
};

struct RenderedTable {
  std::string markdown;
  std::string section;  // the markdown without the context line, for a page that states it once above its tables
  std::string latex;
  std::string csv;         // one row per variant, with seeds, values and run dirs
  std::string claims_csv;  // one row per claim
  std::vector<ClaimResult> claims;
};

// Errors: a claim not in published.json, a claim naming an unknown variant, a
// no_gain claim without a margin > 0, a paper_model missing from the published
// table, a variant without runs.
absl::StatusOr<RenderedTable> RenderTable(const TableInput& input, const Published& published);

// Writes <dir>/<name>.md, .tex, .csv and <name>_claims.csv atomically.
absl::Status WriteTable(const std::string& dir, const std::string& name, const RenderedTable& table);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_TABLE_WRITER_H_
