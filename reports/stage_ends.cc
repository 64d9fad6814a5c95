#include "reports/stage_ends.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"
#include "train/spec.h"

namespace carnet::reports {

using nlohmann::json;

bool IsRepresentationStage(const std::string& kind) {
  return kind == "ae_pretrain" || kind == "carnet_joint" || kind == "wm_vae" || kind == "wm_mdnrnn";
}

absl::StatusOr<std::vector<StageEnd>> RepresentationStageEnds(const RunRecord& run) {
  // A DQN run's result has no stages: it trains none of its own.
  if (!run.result.contains("stages")) return std::vector<StageEnd>();
  const json& stages = run.result["stages"];
  if (!stages.is_array()) return absl::DataLossError(absl::StrCat(run.dir, "/result.json: 'stages' is not a list"));
  // The caps and stop rules are in the resolved spec; an older run directory may lack it.
  json spec_stages = json::array();
  if (auto spec = ReadJsonFile(run.dir + "/spec.json"); spec.ok() && spec->contains("stages") &&
                                                          (*spec)["stages"].is_array()) {
    spec_stages = (*spec)["stages"];
  }
  std::vector<StageEnd> ends;
  for (const json& s : stages) {
    // (operator[] of a const json must only see keys that exist)
    if (!s.is_object() || !s.contains("kind") || !s["kind"].is_string() || !s.contains("name") ||
        !s["name"].is_string()) {
      return absl::DataLossError(absl::StrCat(run.dir, "/result.json: a stage without 'name' and 'kind'"));
    }
    StageEnd end;
    end.patience = train::StageSpec{}.patience_es;
    end.min_improvement = train::StageSpec{}.min_improvement;
    end.kind = s["kind"].get<std::string>();
    if (!IsRepresentationStage(end.kind)) continue;
    end.stage = s["name"].get<std::string>();
    const auto number = [&](const char* field) -> absl::StatusOr<double> {
      if (!s.contains(field) || !s[field].is_number()) {
        return absl::DataLossError(absl::StrCat(run.dir, "/result.json: stage '", end.stage, "': ", field,
                                                " is not a number"));
      }
      return s[field].get<double>();
    };
    ASSIGN_OR_RETURN(double epochs_run, number("epochs_run"));
    ASSIGN_OR_RETURN(double best_epoch, number("best_epoch"));
    end.epochs_run = static_cast<int>(epochs_run);
    end.best_epoch = static_cast<int>(best_epoch);
    end.stopped_early = s.value("stopped_early", false);
    for (const json& spec : spec_stages) {
      if (!spec.is_object() || spec.value("name", "") != end.stage) continue;
      end.epoch_cap = spec.value("epochs", 0);
      end.patience = spec.value("patience_es", end.patience);
      end.min_improvement = spec.value("min_improvement", end.min_improvement);
    }
    const std::vector<EpochRow> rows = StageRows(run.metrics, end.stage);
    if (rows.empty()) {
      return absl::NotFoundError(absl::StrCat(run.dir, "/metrics.csv: no rows for stage '", end.stage, "'"));
    }
    std::vector<double> val_losses, best_so_far;  // epochs without a validation loss (NaN) are left out
    for (const EpochRow& r : rows) {
      if (std::isnan(r.val_loss)) continue;
      val_losses.push_back(r.val_loss);
      best_so_far.push_back(best_so_far.empty() ? r.val_loss : std::min(best_so_far.back(), r.val_loss));
    }
    if (best_so_far.empty()) {
      return absl::DataLossError(absl::StrCat(run.dir, "/metrics.csv: stage '", end.stage, "' has no val_loss"));
    }
    end.best_val_loss = best_so_far.back();
    const auto near = std::find_if(val_losses.begin(), val_losses.end(), [&](double v) {
      return v - end.best_val_loss <= kNearBestFraction * std::abs(end.best_val_loss);
    });
    end.epochs_near_best = static_cast<int>(val_losses.end() - near) - 1;
    end.final_lr = rows.back().lr;
    const int n = static_cast<int>(best_so_far.size());
    if (end.patience > 0 && n > end.patience) {
      const double before = best_so_far[n - 1 - end.patience];
      end.recent_fall = (before - end.best_val_loss) / before;
    }
    ends.push_back(std::move(end));
  }
  return ends;
}

std::string StageEndsMarkdown(const std::vector<LabelledStageEnds>& runs) {
  std::string rows;
  int total = 0, patient = 0, fixed = 0, capped_with_fall = 0, epochs = 0, near_best = 0;
  double fall_low = 0, fall_high = 0;
  for (const LabelledStageEnds& run : runs) {
    for (const StageEnd& e : run.ends) {
      ++total;
      epochs += e.epochs_run;
      near_best += e.epochs_near_best;
      std::string fall = "-";
      if (e.stopped_early) {
        ++patient;
      } else if (e.FixedSchedule()) {
        ++fixed;
      } else if (!std::isnan(e.recent_fall)) {
        fall = absl::StrFormat("%.2f%% in %d", 100 * e.recent_fall, e.patience);
        fall_low = capped_with_fall == 0 ? e.recent_fall : std::min(fall_low, e.recent_fall);
        fall_high = capped_with_fall == 0 ? e.recent_fall : std::max(fall_high, e.recent_fall);
        ++capped_with_fall;
      }
      absl::StrAppend(&rows, "| ", run.model, " | s", run.repeat, " | ", e.stage, " | ", e.epochs_run, " / ",
                      e.epoch_cap > 0 ? absl::StrCat(e.epoch_cap) : "?", " | ",
                      e.stopped_early ? "patience" : e.FixedSchedule() ? "all epochs" : "**cap**", " | ",
                      e.best_epoch, " | ",
                      absl::StrFormat("%.4f", e.best_val_loss), " | ", fall, " | ",
                      absl::StrFormat("%.2g", e.final_lr), " | ", e.epochs_near_best, " |\n");
    }
  }
  if (total == 0) return "";
  const int capped = total - patient - fixed;
  std::string summary = patient == total
                            ? absl::StrCat("All ", total, " representation stages stopped on their patience.")
                            : absl::StrCat(patient, " of ", total, " representation stages stopped on their patience");
  if (fixed > 0) {
    absl::StrAppend(&summary, "; ", fixed, " ran all their epochs, their patience_es at least as many (early "
                              "stopping could not fire)");
  }
  if (capped > 0) absl::StrAppend(&summary, "; ", capped, " reached their epoch cap");
  if (capped > 0 && capped_with_fall > 0) {
    absl::StrAppend(&summary, absl::StrFormat(", their best validation loss still falling by %.2f%% to %.2f%% over "
                                              "their last patience_es epochs",
                                              100 * fall_low, 100 * fall_high));
  }
  if (patient < total) absl::StrAppend(&summary, ".");
  absl::StrAppend(&summary, absl::StrFormat(" Of their %d epochs, %d (%.1f%%) came after the stage's validation loss "
                                            "was within 0.2%% of its final best.",
                                            epochs, near_best, epochs > 0 ? 100.0 * near_best / epochs : 0.0));
  return absl::StrCat(
      "## Representation stages: plateau or cap\n\n",
      "A stage stops on its patience when for `patience_es` epochs no epoch has beaten its best validation loss "
      "by more than the fraction `min_improvement` (its spec): a plateau; a stage whose `patience_es` is at least "
      "its epochs runs them all (\"all epochs\", a fixed schedule: early stopping cannot fire). Otherwise it "
      "runs to its epoch cap; \"Fall\" is then how much its best validation loss fell over its last "
      "`patience_es` epochs. A stage two runs share (the stage store) appears under each. \"After 0.2%\" counts the epochs run after the first "
      "epoch whose validation loss was within 0.2% of the stage's final best: the schedule's cost of its last "
      "gains.\n\n",
      summary, "\n\n",
      "| Model | Repeat | Stage | Epochs / cap | Stopped by | Best epoch | Best val loss | Fall (epochs) | LR at end | After 0.2% |\n"
      "|:--|:--|:--|--:|:--|--:|--:|--:|--:|--:|\n",
      rows, "\n");
}

}  // namespace carnet::reports
