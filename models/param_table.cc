#include "models/param_table.h"

#include <torch/types.h>

#include "absl/strings/str_cat.h"
#include "models/architecture.h"
#include "models/autoencoder.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

Architecture Arch(const std::string& name) {
  auto arch = BuiltinArchitecture(name);
  TORCH_CHECK(arch.ok(), std::string(arch.status().message()));
  return *arch;
}

ParamRow AeRow(const std::string& label, const std::string& arch, int64_t spec) {
  const std::string input = absl::StrCat(Arch(arch).input_size, "x", Arch(arch).input_size);
  return {label, input, spec, [arch] { return Autoencoder(Arch(arch)).ptr(); }};
}

ParamRow CarnetRow(const std::string& label, const std::string& arch, CarnetOptions options, int64_t spec) {
  const std::string input = absl::StrCat(Arch(arch).input_size, "x", Arch(arch).input_size);
  return {label, input, spec, [arch, options] { return Carnet(Arch(arch), options).ptr(); }};
}

ParamRow ControllerRow(const std::string& label, const std::string& arch, int64_t spec) {
  const std::string input = absl::StrCat(Arch(arch).input_size, "x", Arch(arch).input_size);
  return {label, input, spec,
          [arch] { return ImitationController(Carnet(Arch(arch))).ptr(); }};
}

// Thousands separators: 296775 -> "296,775".
std::string Grouped(int64_t n) {
  std::string digits = absl::StrCat(n < 0 ? -n : n);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(i, ",");
  return n < 0 ? "-" + digits : digits;
}

}  // namespace

std::vector<ParamRow> CarnetParamRows() {
  const CarnetOptions gru{RecurrentKind::kGru}, lstm{RecurrentKind::kLstm};
  CarnetOptions sensors = gru;
  sensors.num_sensors = 4;
  CarnetOptions actions = gru;
  actions.num_actions = 9;
  return {
      AeRow("AE, latent 64", "ae_256_64", 120915),
      AeRow("AE, latent 128", "ae_256_128", 296775),
      AeRow("AE, latent 256", "ae_256_256", 1183227),
      AeRow("Attention AE, latent 128", "attention_ae_256_128", 296809),
      CarnetRow("CARNet GRU, latent 64", "ae_256_64", gru, 0),
      CarnetRow("CARNet GRU, latent 128", "ae_256_128", gru, 395847),
      CarnetRow("CARNet LSTM, latent 128", "ae_256_128", lstm, 428871),
      CarnetRow("CARNet GRU, latent 256", "ae_256_256", gru, 0),
      CarnetRow("CARNet GRU + sensor fusion (132-d)", "ae_256_128", sensors, 0),
      CarnetRow("CARNet GRU + action conditioning (9)", "ae_256_128", actions, 0),
      ControllerRow("Imitation controller (trainable head)", "ae_256_128", 58249),
      AeRow("AE, latent 64", "ae_64_64", 0),
      AeRow("AE, latent 128", "ae_64_128", 0),
      AeRow("Attention AE, latent 128", "attention_ae_64_128", 0),
      CarnetRow("CARNet GRU, latent 64", "ae_64_64", gru, 0),
      CarnetRow("CARNet GRU, latent 128", "ae_64_128", gru, 0),
      CarnetRow("CARNet LSTM, latent 128", "ae_64_128", lstm, 0),
      CarnetRow("CARNet GRU + sensor fusion (132-d)", "ae_64_128", sensors, 0),
      ControllerRow("Imitation controller (trainable head)", "ae_64_128", 58249),
  };
}

std::vector<ParamCount> CountRows(const std::vector<ParamRow>& rows) {
  std::vector<ParamCount> counts;
  for (const ParamRow& row : rows) {
    counts.push_back({row.name, row.input, CountParameters(*row.make()), row.spec_count});
  }
  return counts;
}

std::string MarkdownParamTable(const std::vector<ParamCount>& counts) {
  std::string out = "| model | input | trainable parameters | SPEC |\n|---|---|---:|---:|\n";
  for (const ParamCount& c : counts) {
    std::string spec = "";
    if (c.spec_count > 0) {
      spec = c.trainable == c.spec_count ? "= " + Grouped(c.spec_count) : "**" + Grouped(c.spec_count) + "**";
    }
    absl::StrAppend(&out, "| ", c.name, " | ", c.input, " | ", Grouped(c.trainable), " | ", spec, " |\n");
  }
  return out;
}

}  // namespace carnet::models
