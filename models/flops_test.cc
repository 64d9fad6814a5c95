#include "models/flops.h"

#include "gtest/gtest.h"

namespace carnet::models {
namespace {

// By hand on a tiny autoencoder: 8x8 input.
//   enc C(1>2,3,2,1): 4x4 out, 2*1*2*9*16 = 576;  C(2>4,3,2,0): (4-3)/2+1 = 1x1, 2*2*4*9*1 = 144
//   dec T(4>2,3,2,0,1): 1x1 in -> 4x4, 2*4*2*9*1 = 144;  T(2>1,3,2,1,1): 4x4 in -> 8x8, 2*2*1*9*16 = 576
TEST(Flops, CountsATinyAutoencoderByHand) {
  auto arch = ParseArchitecture(R"(name: tiny
input: 8
enc: C(1>2,3,2,1) BN2 R C(2>4,3,2,0) BN4 R
dec: T(4>2,3,2,0,1) BN2 R T(2>1,3,2,1,1) BN1 R
)");
  ASSERT_TRUE(arch.ok()) << arch.status();
  const AutoencoderFlops f = ForwardFlops(*arch);
  EXPECT_EQ(f.encoder, 576 + 144);
  EXPECT_EQ(f.decoder, 144 + 576);
  // A window of 5 frames with a GRU over 4 steps, latent 4: forward =
  // 5 x 720 + 9 x 720 + 2 x 3 x (16 + 16) x 4 = 10,848; with backward 3x.
  EXPECT_EQ(JointStepFlopsPerWindow(*arch, 5, /*lstm=*/false), 3 * (5 * 720 + 9 * 720 + 2 * 3 * 32 * 4));
  EXPECT_EQ(JointStepFlopsPerWindow(*arch, 5, /*lstm=*/true), 3 * (5 * 720 + 9 * 720 + 2 * 4 * 32 * 4));
}

// The 64x64 cpu architecture, its decoder layer by layer (input side ->
// output side): T(128>64) 1->4: 2*128*64*9*1 = 147,456; C(64>64) at 4:
// 1,179,648; T(64>32) 4->8: 589,824; C(32>32) at 8: 1,179,648; T(32>16)
// 8->16: 589,824; C(16>16) at 16: 1,179,648; T(16>8) 16->32: 589,824;
// C(8>8) at 32: 1,179,648; T(8>1) 32->64: 147,456; in all 6,782,976. The
// joint step: about 57 MFLOP per input frame.
TEST(Flops, TheCpuArchitectureLayerByLayer) {
  const Architecture arch = *BuiltinArchitecture("ae_64_128");
  const AutoencoderFlops f = ForwardFlops(arch);
  EXPECT_EQ(f.decoder, 6782976);
  EXPECT_NEAR(f.encoder / 1e6, 6.8, 0.1);
  EXPECT_NEAR(JointStepFlopsPerWindow(arch, 5, false) / 5 / 1e6, 57.4, 0.1);
}

}  // namespace
}  // namespace carnet::models
