#!/usr/bin/env bash
# The figures of reports/results/benchmarks/README.md, measured in one
# sitting (benchmarks/sitting.sh: whatever matches --pause is stopped for it):
#
#   bash ci/setup --with-reference && bazel build -c opt //benchmarks/...
#   bash benchmarks/figures_sitting.sh --out=reports/results/benchmarks/sitting.jsonl [--pause=PATTERN]
#
# One core's FP32 peak (FMA chains at the widest vector width); the training
# step beside the PyTorch reference at both shapes the profiles
# train (64x64: batch 32, 1 thread, as the cpu profile; 256x256: batch 8,
# 2 threads), the reference at each oneDNN dispatch; the DQN driving loop
# (one core, fast layers on as //rl:train_dqn runs it); the simulator step;
# one CARNet-128 pipeline at cpu shapes for 5 epochs per stage.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=bazel-bin/benchmarks
for b in peak_flops train_step_vs_reference train_step dqn_driving env_step pipeline; do
  [ -x "$bin/$b" ] || { echo "figures_sitting: $bin/$b is not built (bazel build -c opt //benchmarks/...)" >&2; exit 2; }
done
exec bash benchmarks/sitting.sh --rounds=1 --settle=10 "$@" \
  "peak_flops=$bin/peak_flops --seconds=3" \
  "train_step_64=$bin/train_step_vs_reference --batch=32 --size=64 --threads=1 --rounds=3" \
  "train_step_256=$bin/train_step_vs_reference --batch=8 --size=256 --threads=2 --rounds=2" \
  "dqn_driving=$bin/dqn_driving --steps=3000 --learning_starts=500 --threads=1" \
  "env_step=$bin/env_step --cameras=front --size=64 --steps=2000" \
  "pipeline=$bin/pipeline --epochs=5"
