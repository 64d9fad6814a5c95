#include "models/architecture.h"

#include <cctype>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "models/builtin_architectures.h"

namespace carnet::models {
namespace {

// Splits "C(1>2, 3,2,1) BN2 R" into tokens; whitespace inside parentheses is
// part of the token.
absl::StatusOr<std::vector<std::string>> Tokenize(absl::string_view text) {
  std::vector<std::string> tokens;
  std::string current;
  int depth = 0;
  for (char c : text) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (depth < 0) return absl::InvalidArgumentError(absl::StrCat("unbalanced ')' after '", current, "'"));
    if (std::isspace(static_cast<unsigned char>(c)) && depth == 0) {
      if (!current.empty()) tokens.push_back(std::move(current));
      current.clear();
    } else if (!std::isspace(static_cast<unsigned char>(c))) {
      current.push_back(c);
    }
  }
  if (depth != 0) return absl::InvalidArgumentError(absl::StrCat("unclosed '(' in '", current, "'"));
  if (!current.empty()) tokens.push_back(std::move(current));
  return tokens;
}

// "C(1>2,3,2,1)" -> {1, 2, 3, 2, 1}: the first two numbers are in>out.
absl::StatusOr<std::vector<int>> ParseArgs(absl::string_view token, size_t expected) {
  const size_t open = token.find('(');
  if (open == absl::string_view::npos || token.back() != ')') {
    return absl::InvalidArgumentError("expected '(...)'");
  }
  absl::string_view inside = token.substr(open + 1, token.size() - open - 2);
  std::vector<absl::string_view> parts = absl::StrSplit(inside, ',');
  if (parts.empty()) return absl::InvalidArgumentError("no arguments");
  std::vector<absl::string_view> in_out = absl::StrSplit(parts[0], '>');
  if (in_out.size() != 2) return absl::InvalidArgumentError("first argument must be in>out");
  std::vector<absl::string_view> fields = {in_out[0], in_out[1]};
  fields.insert(fields.end(), parts.begin() + 1, parts.end());
  if (fields.size() != expected) {
    return absl::InvalidArgumentError(
        absl::StrCat("expected ", expected - 1, " arguments (in>out counts as one), found ", fields.size() - 1));
  }
  std::vector<int> values;
  for (absl::string_view f : fields) {
    int v = 0;
    if (!absl::SimpleAtoi(f, &v) || v < 0) {
      return absl::InvalidArgumentError(absl::StrCat("'", std::string(f), "' is not a non-negative integer"));
    }
    values.push_back(v);
  }
  return values;
}

absl::StatusOr<LayerSpec> ParseToken(absl::string_view token) {
  LayerSpec layer;
  if (token == "R") {
    layer.kind = LayerKind::kReLU;
    return layer;
  }
  if (absl::StartsWith(token, "BN")) {
    int n = 0;
    if (!absl::SimpleAtoi(token.substr(2), &n) || n <= 0) {
      return absl::InvalidArgumentError("BN needs a positive channel count, e.g. BN16");
    }
    layer.kind = LayerKind::kBatchNorm;
    layer.in = layer.out = n;
    return layer;
  }
  if (token.size() > 1 && token[1] == '(' && (token[0] == 'C' || token[0] == 'A' || token[0] == 'T')) {
    const bool transposed = token[0] == 'T';
    ASSIGN_OR_RETURN(std::vector<int> v, ParseArgs(token, transposed ? 6 : 5));
    layer.kind = transposed ? LayerKind::kConvTranspose
                            : (token[0] == 'A' ? LayerKind::kAttention : LayerKind::kConv);
    layer.in = v[0];
    layer.out = v[1];
    layer.kernel = v[2];
    layer.stride = v[3];
    layer.padding = v[4];
    if (transposed) layer.output_padding = v[5];
    if (layer.in == 0 || layer.out == 0 || layer.kernel == 0 || layer.stride == 0) {
      return absl::InvalidArgumentError("channels, kernel and stride must be positive");
    }
    return layer;
  }
  return absl::InvalidArgumentError("unknown layer (expected C(..), T(..), A(..), BNn or R)");
}

std::string SectionToString(const std::vector<LayerSpec>& layers) {
  return absl::StrJoin(layers, " ", [](std::string* out, const LayerSpec& l) { out->append(l.ToString()); });
}

// Walks one section, tracking (channels, side); errors name the layer.
absl::Status WalkSection(const std::string& where, const std::vector<LayerSpec>& layers, int& channels,
                         int& side) {
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    auto fail = [&](const std::string& why) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " layer ", i, " '", l.ToString(), "': ", why));
    };
    if (l.kind == LayerKind::kReLU) continue;
    if (l.in != channels) {
      return fail(absl::StrCat("takes ", l.in, " channels but the previous layer gives ", channels));
    }
    switch (l.kind) {
      case LayerKind::kConv:
        side = (side + 2 * l.padding - l.kernel) / l.stride + 1;
        break;
      case LayerKind::kConvTranspose:
        if (l.output_padding >= l.stride) return fail("output_padding must be smaller than stride");
        side = (side - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding;
        break;
      case LayerKind::kAttention:
        // The reference reshapes the unfolded windows to the input's H x W.
        if (l.stride != 1 || 2 * l.padding != l.kernel - 1) {
          return fail("attention must keep the size: stride 1 and padding (kernel-1)/2");
        }
        if (l.out % 2 != 0) return fail("attention needs an even output channel count (rel_h/rel_w halves)");
        break;
      default:
        break;
    }
    if (side <= 0) return fail("the feature map shrinks to nothing");
    channels = l.out;
  }
  return absl::OkStatus();
}

}  // namespace

std::string LayerSpec::ToString() const {
  switch (kind) {
    case LayerKind::kReLU:
      return "R";
    case LayerKind::kBatchNorm:
      return absl::StrCat("BN", out);
    case LayerKind::kConvTranspose:
      return absl::StrCat("T(", in, ">", out, ",", kernel, ",", stride, ",", padding, ",", output_padding, ")");
    case LayerKind::kConv:
    case LayerKind::kAttention:
      return absl::StrCat(kind == LayerKind::kConv ? "C(" : "A(", in, ">", out, ",", kernel, ",", stride, ",",
                          padding, ")");
  }
  return "?";
}

int Architecture::latent_dim() const {
  for (auto it = encoder.rbegin(); it != encoder.rend(); ++it) {
    if (it->kind != LayerKind::kReLU) return it->out;
  }
  return 0;
}

int Architecture::input_channels() const {
  const std::vector<LayerSpec>& first = pre.empty() ? encoder : pre;
  for (const LayerSpec& l : first) {
    if (l.kind != LayerKind::kReLU) return l.in;
  }
  return 0;
}

std::string Architecture::ToString() const {
  std::string text = absl::StrCat("name: ", name, "\ninput: ", input_size, "\n");
  if (!pre.empty()) absl::StrAppend(&text, "pre: ", SectionToString(pre), "\n");
  absl::StrAppend(&text, "enc: ", SectionToString(encoder), "\ndec: ", SectionToString(decoder), "\n");
  return text;
}

absl::StatusOr<std::vector<LayerSpec>> ParseLayers(absl::string_view text) {
  ASSIGN_OR_RETURN(std::vector<std::string> tokens, Tokenize(text));
  std::vector<LayerSpec> layers;
  for (size_t i = 0; i < tokens.size(); ++i) {
    absl::StatusOr<LayerSpec> layer = ParseToken(tokens[i]);
    if (!layer.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("token ", i, " '", tokens[i], "': ", layer.status().message()));
    }
    layers.push_back(*layer);
  }
  return layers;
}

absl::Status ValidateArchitecture(const Architecture& arch) {
  const std::string& n = arch.name;
  if (arch.input_size <= 0) return absl::InvalidArgumentError(absl::StrCat(n, ": input must be positive"));
  if (arch.encoder.empty() || arch.decoder.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(n, ": needs both enc: and dec: sections"));
  }
  int channels = 1;
  int side = arch.input_size;
  RETURN_IF_ERROR(WalkSection(n + " pre:", arch.pre, channels, side));
  RETURN_IF_ERROR(WalkSection(n + " enc:", arch.encoder, channels, side));
  if (side != 1) {
    return absl::InvalidArgumentError(absl::StrCat(n, " enc: ends in a ", side, "x", side,
                                                   " map; the latent must be 1x1 for input ", arch.input_size));
  }
  RETURN_IF_ERROR(WalkSection(n + " dec:", arch.decoder, channels, side));
  if (channels != 1 || side != arch.input_size) {
    return absl::InvalidArgumentError(absl::StrCat(n, " dec: ends in ", channels, " channels at ", side, "x",
                                                   side, "; expected 1 channel at ", arch.input_size, "x",
                                                   arch.input_size));
  }
  return absl::OkStatus();
}

absl::StatusOr<Architecture> ParseArchitecture(absl::string_view text, absl::string_view origin) {
  const std::string where(origin);
  std::vector<std::pair<std::string, std::string>> sections;  // key, text
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    line = line.substr(0, line.find('#'));
    line = absl::StripAsciiWhitespace(line);
    if (line.empty()) continue;
    const size_t colon = line.find(':');
    const bool starts_section = colon != absl::string_view::npos && colon > 0 &&
                                line.substr(0, colon).find_first_of(" (") == absl::string_view::npos;
    if (starts_section) {
      sections.emplace_back(std::string(line.substr(0, colon)), std::string(line.substr(colon + 1)));
    } else if (sections.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ":", line_no, ": text before the first 'key:' ('", std::string(line), "')"));
    } else {
      absl::StrAppend(&sections.back().second, " ", std::string(line));
    }
  }
  Architecture arch;
  for (const auto& [key, value] : sections) {
    const std::string v(absl::StripAsciiWhitespace(value));
    if (key == "name") {
      arch.name = v;
    } else if (key == "input") {
      if (!absl::SimpleAtoi(v, &arch.input_size)) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": input: '", v, "' is not an integer"));
      }
    } else if (key == "pre" || key == "enc" || key == "dec") {
      absl::StatusOr<std::vector<LayerSpec>> layers = ParseLayers(v);
      if (!layers.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(where, " ", key, ": ", layers.status().message()));
      }
      (key == "pre" ? arch.pre : key == "enc" ? arch.encoder : arch.decoder) = *std::move(layers);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": unknown key '", key, "' (expected name, input, pre, enc, dec)"));
    }
  }
  if (arch.name.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": missing name:"));
  absl::Status valid = ValidateArchitecture(arch);
  if (!valid.ok()) return absl::InvalidArgumentError(absl::StrCat(where, ": ", valid.message()));
  return arch;
}

std::vector<std::string> BuiltinArchitectureNames() {
  std::vector<std::string> names;
  for (const char* text : BuiltinArchitectureTexts()) {
    absl::StatusOr<Architecture> arch = ParseArchitecture(text, "builtin");
    names.push_back(arch.ok() ? arch->name : std::string("<invalid: ") + std::string(arch.status().message()) + ">");
  }
  return names;
}

absl::StatusOr<Architecture> BuiltinArchitecture(absl::string_view name) {
  for (const char* text : BuiltinArchitectureTexts()) {
    ASSIGN_OR_RETURN(Architecture arch, ParseArchitecture(text, "builtin architecture"));
    if (arch.name == name) return arch;
  }
  return absl::NotFoundError(absl::StrCat("no built-in architecture '", std::string(name), "' (known: ",
                                          absl::StrJoin(BuiltinArchitectureNames(), ", "), ")"));
}

absl::StatusOr<Architecture> LoadArchitecture(absl::string_view name_or_path) {
  absl::StatusOr<Architecture> builtin = BuiltinArchitecture(name_or_path);
  if (builtin.ok() || !absl::IsNotFound(builtin.status())) return builtin;
  if (name_or_path.find('/') == absl::string_view::npos && !absl::EndsWith(name_or_path, ".arch")) {
    return builtin.status();
  }
  const std::string path(name_or_path);
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseArchitecture(text, path);
}

}  // namespace carnet::models
