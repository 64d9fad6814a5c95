// An autoencoder architecture is data: layer lists in the notation of SPEC 1.1,
//   C(in>out,k,s,p)       Conv2d
//   T(in>out,k,s,p,op)    ConvTranspose2d with output_padding
//   A(in>out,k,s,p)       local self-attention (SPEC 1.2)
//   BNn                   BatchNorm2d(n)
//   R                     ReLU
// grouped in sections `pre:` (optional, applied before the encoder), `enc:`
// and `dec:`, plus `name:` and `input:` (square input side in pixels).
// Lines that do not start a section continue the previous one and `#` starts
// a comment, so SPEC's listings can be pasted as they are. Parsing checks the
// channel chain and the spatial sizes: the encoder must end in a 1x1 map (the
// latent) and the decoder must bring it back to one channel at input size.
#ifndef CARNET_MODELS_ARCHITECTURE_H_
#define CARNET_MODELS_ARCHITECTURE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace carnet::models {

enum class LayerKind { kConv, kConvTranspose, kAttention, kBatchNorm, kReLU };

struct LayerSpec {
  LayerKind kind = LayerKind::kReLU;
  int in = 0;   // input channels (BN: its channel count)
  int out = 0;  // output channels (BN: its channel count)
  int kernel = 0, stride = 1, padding = 0, output_padding = 0;

  // Back in the notation above, e.g. "C(1>2,3,2,1)" or "BN2".
  std::string ToString() const;
};

struct Architecture {
  std::string name;
  int input_size = 0;  // H = W of the input image
  std::vector<LayerSpec> pre, encoder, decoder;

  int latent_dim() const;      // channels of the encoder's last layer
  int input_channels() const;  // channels the first layer takes (1: grayscale)
  // The three sections as text in the notation above (parses back to *this).
  std::string ToString() const;
};

// Parses one layer list, e.g. "C(1>2,3,2,1) BN2 R". Errors name the token and
// its position.
absl::StatusOr<std::vector<LayerSpec>> ParseLayers(absl::string_view text);

// Parses a whole architecture (sections as described above) and validates it.
// `origin` (a file name or registry name) prefixes every error message.
absl::StatusOr<Architecture> ParseArchitecture(absl::string_view text,
                                               absl::string_view origin = "architecture");

// Checks channel chains and spatial sizes; errors name the section and layer.
absl::Status ValidateArchitecture(const Architecture& arch);

// The architectures shipped with the harness (SPEC 1.1, 1.2 and the 64x64
// CPU profiles), by name, e.g. "ae_256_128", "attention_ae_256_128",
// "ae_64_128".
std::vector<std::string> BuiltinArchitectureNames();
absl::StatusOr<Architecture> BuiltinArchitecture(absl::string_view name);

// A built-in name, or else the path of a text file in the format above: users
// add architectures without touching C++.
absl::StatusOr<Architecture> LoadArchitecture(absl::string_view name_or_path);

}  // namespace carnet::models

#endif  // CARNET_MODELS_ARCHITECTURE_H_
