#!/usr/bin/env bash
# Our training step and the PyTorch reference (benchmarks/reference/
# train_step.py) compute the same loss on the same weights and frames: the
# reference is the step that //benchmarks:train_step_vs_reference times ours
# against, so it must be the same computation. Both sizes the benchmark
# times, batch 2, train-mode batch norm. Skips (passes, saying so) when
# /usr/bin/python3 has no torch.
set -euo pipefail
py=/usr/bin/python3
if ! "$py" -c "import torch" 2>/dev/null; then
  echo "SKIP: /usr/bin/python3 has no torch (apt-get install python3-torch, or bash ci/setup --with-reference)"
  exit 0
fi
ours="$TEST_SRCDIR/carnet_bench/benchmarks/train_step"
ref="$TEST_SRCDIR/carnet_bench/benchmarks/reference/train_step.py"
dir="${TEST_TMPDIR:-$(mktemp -d)}"
# Tolerance: the two compute the function with different float32 kernels.
# Train-mode outputs of one function differ across kernels by up to 1.7e-4
# on latents and 6.9e-4 on images (testdata/golden/README.md); the loss
# averages such errors. At initialisation the loss is about 30 (the latent
# term dominates; each image term is near 1), so 1e-3 absolute is 3e-5 of it
# and 1e-3 of each image term: it holds kernel rounding (one machine measured
# 0 and 8e-6), while a different function (a missing /2, another MS-SSIM
# level count, h0 not the first latent) moves the loss by 1e-2 or more.
for size in 64 256; do
  "$ours" --size=$size --batch=2 --steps=1 --warmup=0 --threads=1 --inference_frames=0 \
    --dump_first_step="$dir/step_$size.pt" > "$dir/ours_$size.json"
  "$py" "$ref" --check="$dir/step_$size.pt" --threads=1 --tolerance=1e-3 | tee "$dir/check_$size.json"
done
echo "PASS: the reference's loss equals ours at 64x64 and 256x256"
