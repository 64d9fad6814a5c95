#include "reports/stage_ends.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"

namespace carnet::reports {

using nlohmann::json;

bool IsRepresentationStage(const std::string& kind) {
  return kind == "ae_pretrain" || kind == "carnet_joint" || kind == "wm_vae" || kind == "wm_mdnrnn";
}

absl::StatusOr<std::vector<StageEnd>> RepresentationStageEnds(const RunRecord& run, int window) {
  const json& stages = run.result["stages"];
  if (!stages.is_array()) return absl::DataLossError(absl::StrCat(run.dir, "/result.json: 'stages' is not a list"));
  // The caps are in the resolved spec; an older run directory may lack it.
  json spec_stages = json::array();
  if (auto spec = ReadJsonFile(run.dir + "/spec.json"); spec.ok() && (*spec)["stages"].is_array()) {
    spec_stages = (*spec)["stages"];
  }
  std::vector<StageEnd> ends;
  for (const json& s : stages) {
    if (!s.is_object() || !s["kind"].is_string() || !s["name"].is_string()) {
      return absl::DataLossError(absl::StrCat(run.dir, "/result.json: a stage without 'name' and 'kind'"));
    }
    StageEnd end;
    end.kind = s["kind"].get<std::string>();
    if (!IsRepresentationStage(end.kind)) continue;
    end.stage = s["name"].get<std::string>();
    const auto number = [&](const json& v, const char* field) -> absl::StatusOr<double> {
      if (!v.is_number()) {
        return absl::DataLossError(absl::StrCat(run.dir, "/result.json: stage '", end.stage, "': ", field,
                                                " is not a number"));
      }
      return v.get<double>();
    };
    ASSIGN_OR_RETURN(double epochs_run, number(s["epochs_run"], "epochs_run"));
    ASSIGN_OR_RETURN(double best_epoch, number(s["best_epoch"], "best_epoch"));
    end.epochs_run = static_cast<int>(epochs_run);
    end.best_epoch = static_cast<int>(best_epoch);
    end.stopped_early = s.value("stopped_early", false);
    for (const json& spec : spec_stages) {
      if (spec.is_object() && spec.value("name", "") == end.stage) end.epoch_cap = spec.value("epochs", 0);
    }
    const std::vector<EpochRow> rows = StageRows(run.metrics, end.stage);
    if (rows.empty()) {
      return absl::NotFoundError(absl::StrCat(run.dir, "/metrics.csv: no rows for stage '", end.stage, "'"));
    }
    std::vector<double> best_so_far;  // epochs without a validation loss (NaN) are left out
    for (const EpochRow& r : rows) {
      if (std::isnan(r.val_loss)) continue;
      best_so_far.push_back(best_so_far.empty() ? r.val_loss : std::min(best_so_far.back(), r.val_loss));
    }
    if (best_so_far.empty()) {
      return absl::DataLossError(absl::StrCat(run.dir, "/metrics.csv: stage '", end.stage, "' has no val_loss"));
    }
    end.best_val_loss = best_so_far.back();
    end.final_lr = rows.back().lr;
    const int n = static_cast<int>(best_so_far.size());
    if (window > 0 && n > window) {
      const double before = best_so_far[n - 1 - window];
      end.recent_gain = (before - end.best_val_loss) / before;
    }
    ends.push_back(std::move(end));
  }
  return ends;
}

std::string StageEndsMarkdown(const std::vector<LabelledStageEnds>& runs, int window) {
  std::string rows;
  int total = 0, patient = 0;
  double gain_low = 0, gain_high = 0;
  int capped_with_gain = 0;
  for (const LabelledStageEnds& run : runs) {
    for (const StageEnd& e : run.ends) {
      ++total;
      std::string recent = "-";
      if (e.stopped_early) {
        ++patient;
      } else if (!std::isnan(e.recent_gain)) {
        recent = absl::StrFormat("%.1f%%", 100 * e.recent_gain);
        gain_low = capped_with_gain == 0 ? e.recent_gain : std::min(gain_low, e.recent_gain);
        gain_high = capped_with_gain == 0 ? e.recent_gain : std::max(gain_high, e.recent_gain);
        ++capped_with_gain;
      }
      absl::StrAppend(&rows, "| ", run.model, " | s", run.repeat, " | ", e.stage, " | ", e.epochs_run, " / ",
                      e.epoch_cap > 0 ? absl::StrCat(e.epoch_cap) : "?", " | ",
                      e.stopped_early ? "patience" : "**cap**", " | ", e.best_epoch, " | ",
                      absl::StrFormat("%.4f", e.best_val_loss), " | ", recent, " | ",
                      absl::StrFormat("%.2g", e.final_lr), " |\n");
    }
  }
  if (total == 0) return "";
  std::string summary;
  if (patient == total) {
    summary = absl::StrCat("All ", total, " representation stages stopped on their patience.");
  } else {
    summary = absl::StrCat(patient, " of ", total, " representation stages stopped on their patience; ",
                           total - patient, " reached their epoch cap");
    if (capped_with_gain > 0) {
      absl::StrAppend(&summary, absl::StrFormat(", where their best validation loss had fallen by %.1f%% to %.1f%% "
                                                "over their last %d epochs",
                                                100 * gain_low, 100 * gain_high, window));
    }
    absl::StrAppend(&summary, ".");
  }
  return absl::StrCat(
      "## Representation stages: plateau or cap\n\n",
      "A stage stops on its patience when its validation loss has not improved by the spec's `min_improvement` for "
      "`patience_es` epochs: a plateau. Otherwise it runs to its epoch cap; for such a stage, \"last ",
      window, " epochs\" is how much its best validation loss still fell over its last ", window,
      " epochs. A stage two runs share (the stage store) appears under each.\n\n", summary, "\n\n",
      "| Model | Repeat | Stage | Epochs / cap | Stopped by | Best epoch | Best val loss | Last ", window,
      " epochs | LR at end |\n|:--|:--|:--|--:|:--|--:|--:|--:|--:|\n", rows, "\n");
}

}  // namespace carnet::reports
