// The one table writer of every experiment: per variant the per-seed values of
// one metric become mean +- sample std, n and a 95% bootstrap CI beside the
// paper's value; each paper claim the table can test gets a plain-words
// verdict (difference with CI, Welch p-value). Written as Markdown, LaTeX
// (laid out like the paper's tables: model | metric) and CSV, and every
// number lists the run directories it came from.
#ifndef CARNET_REPORTS_TABLE_WRITER_H_
#define CARNET_REPORTS_TABLE_WRITER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/published.h"
#include "reports/stats.h"

namespace carnet::reports {

// One finished run's value, and where it came from.
struct RunValue {
  uint64_t seed = 0;
  double value = 0;
  std::string run_dir;  // as it should be printed (relative to the experiment output)
};

struct VariantResult {
  std::string variant;      // short id, e.g. "carnet128"
  std::string model;        // printed name, e.g. "CARNet (latent size = 128)"
  std::string paper_model;  // row of the published table ("" = the paper has none)
  std::vector<RunValue> runs;
};

// A paper claim tested as a comparison of two variants' means.
struct ClaimTest {
  enum class Kind {
    kGreater,  // holds when mean(a) > mean(b) with Welch p < alpha
    kLess,     // holds when mean(a) < mean(b) with Welch p < alpha
    kNoGain,   // holds unless mean(a) > mean(b) with Welch p < alpha
  };
  std::string claim;  // the claim's text, exactly as in published.json
  std::string part;   // the part tested when the claim says two things ("" = all of it)
  Kind kind = Kind::kGreater;
  std::string a, b;   // variant ids
};

absl::StatusOr<ClaimTest::Kind> ParseClaimKind(const std::string& name);  // "greater" | "less" | "no_gain"

struct TableInput {
  std::string name;          // file stem and LaTeX label, e.g. "imitation_sim"
  std::string title;         // e.g. "Imitation learning, simulated data (paper Table VI)"
  std::string metric_label;  // column header, e.g. "Classification Accuracy %"
  std::string metric_note;   // what the number is, e.g. "best validation accuracy of each run"
  std::string unit;          // for differences, e.g. "points"
  std::string published_table;  // key in published.json ("" = none)
  std::string context;       // a line about the data/profile the numbers come from
  std::vector<VariantResult> rows;
  std::vector<ClaimTest> claims;
  int decimals = 2;
  double alpha = 0.05;
  uint64_t bootstrap_seed = kBootstrapSeed;
};

struct RenderedTable {
  std::string markdown;
  std::string latex;
  std::string csv;         // one row per variant, with seeds, values and run dirs
  std::string claims_csv;  // one row per claim
};

// Errors: a claim not in published.json, a claim naming an unknown variant, a
// paper_model missing from the published table, a variant without runs.
absl::StatusOr<RenderedTable> RenderTable(const TableInput& input, const Published& published);

// Writes <dir>/<name>.md, .tex, .csv and <name>_claims.csv atomically.
absl::Status WriteTable(const std::string& dir, const std::string& name, const RenderedTable& table);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_TABLE_WRITER_H_
