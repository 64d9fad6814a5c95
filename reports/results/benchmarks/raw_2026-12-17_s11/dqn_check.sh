#!/usr/bin/env bash
# Issue 16, session 11: dqn_driving of a1fd05f (old) and the new build once
# more, with the 64x64 step as a marker of the machine's state; cpu suite
# paused. Run twice: at 23:03 UTC with /work/wt16 at e4df32f
# (dqn_check.jsonl) and at 23:09 with it at 34779d3 (dqn_check2.jsonl).
set -euo pipefail
OLD=/work/wt_old/bazel-bin/benchmarks NEW=/work/wt16/bazel-bin/benchmarks
bash /work/wt16/benchmarks/sitting.sh --out="${1:?output .jsonl}" --rounds=3 --settle=10 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log \
  "dqn_new=$NEW/dqn_driving --steps=2000 --learning_starts=100" \
  "dqn_old=$OLD/dqn_driving --steps=2000 --learning_starts=100" \
  "step64_new=$NEW/train_step --batch=32 --size=64 --threads=1 --steps=12 --inference_frames=0"
