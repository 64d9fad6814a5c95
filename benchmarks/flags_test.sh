#!/usr/bin/env bash
# The benchmarks refuse a flag out of range with exit status 2 and a message
# naming the flag and the value (as every binary does: tools/binary_flags_test.sh).
set -uo pipefail
source core/expect_refusal.sh
expect_refusal "--steps=0: must be at least 1" benchmarks/dqn --steps=0
expect_refusal "--storage=\"int4\": must be one of uint8, float16, float32" benchmarks/dqn --storage=int4
expect_refusal "--threads=0: must be in [1, 256]" benchmarks/dqn_driving --threads=0
expect_refusal "--backbone=\"vae\": must be one of carnet, world_models" benchmarks/dqn_driving --backbone=vae
expect_refusal "--size=8: must be in [16, 4096]" benchmarks/env_step --size=8
expect_refusal "--batch_size=0: must be at least 1" benchmarks/loader --batch_size=0
expect_refusal "--n=0: must be at least 1" benchmarks/ms_ssim --n=0
expect_refusal "--levels=9: must be in [0, 5]" benchmarks/ms_ssim --levels=9
expect_refusal "--seconds=0: must be in [1, 600]" benchmarks/peak_flops --seconds=0
expect_refusal "--size=\"100\": must be one of 256, 64" benchmarks/train_step --size=100
expect_refusal "--steps=-2: must be at least 1" benchmarks/train_step --steps=-2
echo "$failures failure(s)"
[ "$failures" -eq 0 ]
