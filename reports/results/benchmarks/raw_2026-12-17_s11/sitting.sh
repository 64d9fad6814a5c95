#!/usr/bin/env bash
# Issue 16, session 11: a1fd05f (old) against e4df32f (new: AVX-512 kernel
# variants, batch norm at inference without the autograd node) in one
# sitting, alternated per round; the cpu suite of issue 17 paused throughout.
# Both trees built with `bazel build //benchmarks:all` (opt).
set -euo pipefail
OLD=/work/wt_old/bazel-bin/benchmarks NEW=/work/wt16/bazel-bin/benchmarks
bash /work/wt16/benchmarks/sitting.sh --out="${1:?output .jsonl}" --rounds=3 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log \
  "step64_new_and_ref=$NEW/train_step_vs_reference --batch=32 --size=64 --threads=1 --steps=12 --rounds=1" \
  "step64_old=$OLD/train_step --batch=32 --size=64 --threads=1 --steps=12 --inference_frames=0" \
  "step256_new_and_ref=$NEW/train_step_vs_reference --batch=8 --size=256 --threads=2 --steps=2 --rounds=1" \
  "step256_old=$OLD/train_step --batch=8 --size=256 --threads=2 --steps=2 --inference_frames=0" \
  "inference_new=OMP_NUM_THREADS=1 $NEW/train_step --batch=2 --size=64 --threads=1 --steps=1 --inference_frames=2000" \
  "inference_old=OMP_NUM_THREADS=1 $OLD/train_step --batch=2 --size=64 --threads=1 --steps=1 --inference_frames=2000" \
  "dqn_new=$NEW/dqn_driving --steps=2000 --learning_starts=100" \
  "dqn_new_plain_layers=$NEW/dqn_driving --steps=2000 --learning_starts=100 --fast_layers=false" \
  "dqn_old=$OLD/dqn_driving --steps=2000 --learning_starts=100"
