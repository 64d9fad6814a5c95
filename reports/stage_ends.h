// How each representation stage of a run ended (issue 17): on its patience,
// i.e. on a plateau of its validation loss, or at its epoch cap; and for a
// capped stage, how fast its best validation loss was still falling.
// Read from a finished run directory alone (result.json, metrics.csv,
// spec.json).
#ifndef CARNET_REPORTS_STAGE_ENDS_H_
#define CARNET_REPORTS_STAGE_ENDS_H_

#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/run_dir.h"

namespace carnet::reports {

// The stages that learn a representation (autoencoder, joint CARNet, VAE,
// MDN-RNN); not the imitation controllers or DQN trained on top of them.
bool IsRepresentationStage(const std::string& kind);

struct StageEnd {
  std::string stage;  // its name in the spec (ae, joint, vae, mdnrnn, ae_sim, ...)
  std::string kind;   // ae_pretrain, carnet_joint, wm_vae, wm_mdnrnn
  int epochs_run = 0;
  int epoch_cap = 0;  // spec.json's "epochs"; 0 when the spec does not say
  bool stopped_early = false;
  int best_epoch = 0;
  double best_val_loss = std::numeric_limits<double>::quiet_NaN();
  // The stop rule: `patience` epochs without an epoch better than the best
  // by more than the fraction `min_improvement` (spec.json's patience_es and
  // min_improvement; train/spec.h's defaults where it does not say).
  int patience = 0;
  double min_improvement = 0;
  // Relative fall of the best-so-far validation loss over the last
  // `patience` epochs (0.01: by 1%); NaN when it ran `patience` epochs or fewer.
  double recent_fall = std::numeric_limits<double>::quiet_NaN();
  double final_lr = std::numeric_limits<double>::quiet_NaN();
  // Epochs (with a validation loss) run after the first one whose validation
  // loss came within kNearBestFraction of the stage's final best: what the
  // stop rule spent on the last 0.2 % (the suite-cost issue's measure of
  // epochs a schedule wastes).
  int epochs_near_best = 0;

  // Its patience_es is at least its epochs, so early stopping cannot fire
  // (the GRU/LSTM ablation's joint stages turn it off on purpose): it runs
  // all its epochs, and reaching the last one is the plan, not a cap.
  bool FixedSchedule() const { return epoch_cap > 0 && patience >= epoch_cap; }
};

// 0.2 %: an epoch within this fraction of the final best validation loss has
// bought nearly all a stage will learn.
inline constexpr double kNearBestFraction = 0.002;

// The representation stages of `run`, in training order. A stage reused
// from the stage store carries its metrics rows like one trained here.
// Errors name the run directory and the missing field.
absl::StatusOr<std::vector<StageEnd>> RepresentationStageEnds(const RunRecord& run);

// One run's stages, labelled for a table.
struct LabelledStageEnds {
  std::string model;  // the variant's model name
  int repeat = 0;     // the run's index among its variant's (s0, s1, ...)
  std::vector<StageEnd> ends;
};

// The README section: every representation stage of every run (epochs and
// cap, how it stopped, best epoch and loss, a capped stage's recent fall, the
// final LR, the epochs after it came within 0.2 % of its best) and a summary
// line. "" when no run has such a stage.
std::string StageEndsMarkdown(const std::vector<LabelledStageEnds>& runs);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_STAGE_ENDS_H_
