// Prints the trainable parameters of every model variant as a Markdown table:
//   bazel run //tools:param_count
// Rows come from lists of (name, factory) entries (tools/param_table.h);
// another model family appends its own list here.
#include <cstdio>

#include "absl/flags/parse.h"
#include "baselines/world_models/param_rows.h"
#include "tools/param_table.h"

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  std::vector<carnet::tools::ParamRow> rows = carnet::tools::CarnetParamRows();
  for (auto& row : carnet::world_models::WorldModelsParamTableRows()) rows.push_back(std::move(row));
  std::printf("%s", carnet::tools::MarkdownParamTable(carnet::tools::CountRows(rows)).c_str());
  std::printf("\n%s", carnet::world_models::CarnetWorldModelsRatio().c_str());
  return 0;
}
