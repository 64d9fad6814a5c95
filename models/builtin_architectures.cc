#include "models/builtin_architectures.h"

namespace carnet::models {

const std::vector<const char*>& BuiltinArchitectureTexts() {
  static const auto* texts = new std::vector<const char*>{
      // SPEC 1.1, latent 64 (120,915 parameters).
      R"(name: ae_256_64
input: 256
enc: C(1>2,3,2,1) BN2 R C(2>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R C(4>8,3,2,1) BN8 R
     C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R C(16>32,3,2,1) BN32 R
     C(32>32,3,1,1) BN32 R C(32>48,3,2,1) BN48 R C(48>64,3,2,0) BN64 R
dec: T(64>48,3,2,0,1) BN48 R T(48>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R T(32>16,3,2,1,1) BN16 R
     C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R T(8>4,3,2,1,1) BN4 R
     C(4>4,3,1,1) BN4 R T(4>2,3,2,1,1) BN2 R T(2>1,3,2,1,1) BN1 R
)",
      // SPEC 1.1, latent 128, the default (296,775 parameters).
      R"(name: ae_256_128
input: 256
enc: C(1>2,3,2,1) BN2 R C(2>2,3,1,1) BN2 R C(2>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R
     C(4>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R
     C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R
     C(64>128,3,2,0) BN128 R
dec: T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R
     T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R
     T(8>4,3,2,1,1) BN4 R C(4>4,3,1,1) BN4 R T(4>2,3,2,1,1) BN2 R C(2>2,3,1,1) BN2 R
     T(2>1,3,2,1,1) BN1 R
)",
      // SPEC 1.1, latent 256 (1,183,227 parameters), with the reference
      // code's two ordering quirks kept verbatim: `BN8 C(8>8) R BN8` in the
      // encoder and `BN64 BN64 C(64>64) R` in the decoder.
      R"(name: ae_256_256
input: 256
enc: C(1>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R C(4>8,3,2,1) BN8 C(8>8,3,1,1) R BN8 R
     C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R
     C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R C(64>128,3,2,1) BN128 R C(128>128,3,1,1) BN128 R
     C(128>256,3,2,0) BN256 R
dec: T(256>128,3,2,0,1) BN128 R C(128>128,3,1,1) BN128 R T(128>64,3,2,1,1) BN64 R BN64 C(64>64,3,1,1) R
     T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R
     T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R T(8>4,3,2,1,1) BN4 R C(4>4,3,1,1) BN4 R
     T(4>1,3,2,1,1) BN1 R
)",
      // SPEC 1.2: local self-attention + BN2 (no activation) before the
      // latent-128 encoder, whose first conv then takes 2 channels
      // (296,809 parameters).
      R"(name: attention_ae_256_128
input: 256
pre: A(1>2,3,1,1) BN2
enc: C(2>2,3,2,1) BN2 R C(2>2,3,1,1) BN2 R C(2>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R
     C(4>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R
     C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R
     C(64>128,3,2,0) BN128 R
dec: T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R
     T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R
     T(8>4,3,2,1,1) BN4 R C(4>4,3,1,1) BN4 R T(4>2,3,2,1,1) BN2 R C(2>2,3,1,1) BN2 R
     T(2>1,3,2,1,1) BN1 R
)",
      // 64x64 CPU profiles: the latent-256-input scheme with the two widest-
      // resolution stages dropped (5 stride-2 stages: 64,32,16,8,4 -> 1).
      R"(name: ae_64_128
input: 64
enc: C(1>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R
     C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R
     C(64>128,3,2,0) BN128 R
dec: T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R
     T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R
     T(8>1,3,2,1,1) BN1 R
)",
      // 64x64, latent 256: the same five stride-2 stages, twice as wide.
      R"(name: ae_64_256
input: 64
enc: C(1>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R
     C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R C(64>128,3,2,1) BN128 R C(128>128,3,1,1) BN128 R
     C(128>256,3,2,0) BN256 R
dec: T(256>128,3,2,0,1) BN128 R C(128>128,3,1,1) BN128 R T(128>64,3,2,1,1) BN64 R C(64>64,3,1,1) BN64 R
     T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R
     T(16>1,3,2,1,1) BN1 R
)",
      R"(name: ae_64_64
input: 64
enc: C(1>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R C(4>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R
     C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R
     C(32>64,3,2,0) BN64 R
dec: T(64>32,3,2,0,1) BN32 R C(32>32,3,1,1) BN32 R T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R
     T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R T(8>4,3,2,1,1) BN4 R C(4>4,3,1,1) BN4 R
     T(4>1,3,2,1,1) BN1 R
)",
      // 64x64 with the attention stem, for the attention ablation on CPU.
      R"(name: attention_ae_64_128
input: 64
pre: A(1>2,3,1,1) BN2
enc: C(2>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R
     C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R
     C(64>128,3,2,0) BN128 R
dec: T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R
     T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R
     T(8>1,3,2,1,1) BN1 R
)",
  };
  return *texts;
}

}  // namespace carnet::models
