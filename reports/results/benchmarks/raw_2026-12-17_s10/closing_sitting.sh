#!/usr/bin/env bash
# Issue 16's figures at one commit in one sitting (session 10): the training
# step beside the PyTorch reference at both sizes, batch-1 inference, and DQN
# in the simulator; the cpu suite of issue 17 paused throughout.
# Run from a checkout after `bazel build -c opt //benchmarks:all`.
set -euo pipefail
B=bazel-bin/benchmarks
bash benchmarks/sitting.sh --out="${1:?output .jsonl}" --rounds=3 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log \
  "step64=$B/train_step_vs_reference --batch=32 --size=64 --threads=1 --steps=12 --rounds=1" \
  "step256=$B/train_step_vs_reference --batch=8 --size=256 --threads=2 --steps=2 --rounds=1" \
  "inference64=OMP_NUM_THREADS=1 $B/train_step --batch=32 --size=64 --threads=1 --steps=1 --inference_frames=1000" \
  "dqn_driving=$B/dqn_driving --steps=2000 --learning_starts=100"
