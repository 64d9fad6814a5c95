// Prints the trainable parameters of every model variant as a Markdown table
// and, with --out, writes it as the `params` experiment's tables
// (//experiments:params): <out>/tables/params.md, params.csv and
// params_claims.csv, the paper's claim "CARNet has about 2.5x fewer
// parameters than World Models" checked against our counts.
//   bazel run //tools:param_count [-- --out=DIR]
// Rows come from lists of (name, factory) entries (models/param_table.h);
// another model family appends its own list here.
#include <cmath>
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "baselines/world_models/param_rows.h"
#include "core/atomic_file.h"
#include "models/param_table.h"

ABSL_FLAG(std::string, out, "", "if set, write tables/params.{md,csv} and tables/params_claims.csv under this directory");

namespace {

constexpr double kPaperRatio = 2.5;  // "about 2.5x fewer" (paper Sec. V)
constexpr double kAbout = 0.2;       // "about": within 20 %

absl::Status WriteTables(const std::string& out, const std::vector<carnet::models::ParamCount>& counts,
                         const std::string& markdown) {
  using carnet::WriteFileAtomically;
  const auto c = carnet::world_models::CountCarnetAndWorldModels();
  // Counts are exact (no seeds, no sampling error), so the claim is either
  // reproduced or contradicted, in the words of reports/verdict.h.
  const bool holds = std::abs(c.full_ratio() - kPaperRatio) <= kAbout * kPaperRatio;
  const std::string verdict = absl::StrFormat(
      "%s: World Models has %d parameters, CARNet %d (with controllers, latent 128, 256x256), a ratio of %.2fx "
      "against the paper's about %.1fx (without controllers: %.2fx).",
      holds ? "reproduced" : "contradicted", c.wm_full, c.carnet_full, c.full_ratio(), kPaperRatio, c.world_ratio());
  std::string csv = "model,input,trainable_parameters,spec_parameters\n";
  for (const auto& row : counts) {
    absl::StrAppend(&csv, "\"", row.name, "\",", row.input, ",", row.trainable, ",", row.spec_count, "\n");
  }
  const std::string claims = absl::StrFormat(
      "claim,verdict,ours,paper,detail\n\"CARNet has about 2.5x fewer parameters than World Models\",%s,%.4f,%.1f,\"%s\"\n",
      holds ? "reproduced" : "contradicted", c.full_ratio(), kPaperRatio, verdict);
  const std::string md = absl::StrCat(
      "# Parameter counts (trainable parameters per model; SPEC = the reference code's count)\n\n", markdown,
      "\n## Claim\n\n- CARNet has about 2.5x fewer parameters than World Models: ", verdict, "\n");
  if (auto s = carnet::MakeDirs(out + "/tables"); !s.ok()) return s;
  if (auto s = WriteFileAtomically(out + "/tables/params.csv", csv); !s.ok()) return s;
  if (auto s = WriteFileAtomically(out + "/tables/params_claims.csv", claims); !s.ok()) return s;
  return WriteFileAtomically(out + "/tables/params.md", md);
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  std::vector<carnet::models::ParamRow> rows = carnet::models::CarnetParamRows();
  for (auto& row : carnet::world_models::WorldModelsParamTableRows()) rows.push_back(std::move(row));
  const std::vector<carnet::models::ParamCount> counts = carnet::models::CountRows(rows);
  const std::string markdown = carnet::models::MarkdownParamTable(counts);
  std::printf("%s", markdown.c_str());
  std::printf("\n%s", carnet::world_models::CarnetWorldModelsRatio().c_str());
  const std::string out = absl::GetFlag(FLAGS_out);
  if (!out.empty()) {
    if (const absl::Status s = WriteTables(out, counts, markdown); !s.ok()) {
      std::fprintf(stderr, "param_count: %s\n", s.ToString().c_str());
      return 1;
    }
    std::printf("\nwrote %s/tables/params.md, params.csv, params_claims.csv\n", out.c_str());
  }
  return 0;
}
