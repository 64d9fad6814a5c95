// Checking a directory of reference fixtures (the format of testdata/golden,
// see its README) against our models and losses. Everything needed is read
// from the files: weights (`param.*`), inputs, expected outputs and counts;
// the architecture is found from the input size and the state dict's shapes.
#ifndef CARNET_TOOLS_PARITY_H_
#define CARNET_TOOLS_PARITY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::tools {

// One compared output (or parameter count) of one fixture file.
struct ParityCheck {
  std::string file;    // base name, e.g. "ae_256_128.pt"
  std::string output;  // e.g. "latent", "recon_train", "num_params", "grad_b_of_loss"
  double max_abs_error = 0;
  double tolerance = 0;  // absolute (relative ones scaled by the expected's max |value|)
  bool pass = false;
  std::string note;  // e.g. why a check could not run
  std::string why;   // which tolerance, and why (core/golden_tolerance.h)
};

// The fixture kind of a file name ("ae", "attention_ae", "carnet_gru",
// "carnet_lstm", "imitation_controller", "ms_ssim"), or "" for unknown files.
std::string FixtureKind(const std::string& file_name);

// All checks of one fixture file. A file that cannot be run (unreadable,
// missing key, no matching architecture) gives one failed check naming why.
std::vector<ParityCheck> CheckFixtureFile(const std::string& path);

// Every known fixture in `dir` (sorted by name); NotFound if `dir` has none.
absl::StatusOr<std::vector<ParityCheck>> CheckFixtureDir(const std::string& dir);

// "ae_256_128.pt latent: max_abs_err 3.1e-08 (tol 1e-05: eval-mode value: ...) PASS".
std::string FormatCheck(const ParityCheck& check);

}  // namespace carnet::tools

#endif  // CARNET_TOOLS_PARITY_H_
