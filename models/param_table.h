// The trainable-parameter table of every model variant: a list of rows, each
// a name and a factory, so a new family adds its rows by appending entries
// (e.g. the World Models baseline next to CARNet).
#ifndef CARNET_MODELS_PARAM_TABLE_H_
#define CARNET_MODELS_PARAM_TABLE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/nn/module.h>

namespace carnet::models {

struct ParamRow {
  std::string name;      // e.g. "CARNet GRU, latent 128"
  std::string input;     // e.g. "256x256"
  int64_t spec_count;    // the count SPEC states, 0 where it states none
  std::function<std::shared_ptr<torch::nn::Module>()> make;
};

// AEs (latent 64/128/256), attention AE, CARNet GRU/LSTM, sensor fusion,
// action conditioning, imitation controller, and the 64x64 profiles.
std::vector<ParamRow> CarnetParamRows();

struct ParamCount {
  std::string name, input;
  int64_t trainable = 0;
  int64_t spec_count = 0;
};

// Builds every row's model and counts its trainable parameters.
std::vector<ParamCount> CountRows(const std::vector<ParamRow>& rows);

// | model | input | trainable parameters | SPEC |, counts with thousands
// separators; the SPEC column shows "=" where ours equals SPEC's value.
std::string MarkdownParamTable(const std::vector<ParamCount>& counts);

}  // namespace carnet::models

#endif  // CARNET_MODELS_PARAM_TABLE_H_
