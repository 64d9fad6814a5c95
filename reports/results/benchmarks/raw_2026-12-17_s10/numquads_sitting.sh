#!/usr/bin/env bash
# Old (a482a13, MuJoCo's default numquads 4) against new (numquads 1) in one
# sitting, the cpu suite paused. OLD and NEW are checkouts with
# `bazel build -c opt //benchmarks:dqn_driving //benchmarks:env_step` done.
set -euo pipefail
OLD=${OLD:?old checkout} NEW=${NEW:?new checkout}
bash "$NEW/benchmarks/sitting.sh" --out="${1:?output .jsonl}" --rounds=3 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log \
  "old_env=$OLD/bazel-bin/benchmarks/env_step --size=64 --steps=2000" \
  "new_env=$NEW/bazel-bin/benchmarks/env_step --size=64 --steps=2000" \
  "old_driving=$OLD/bazel-bin/benchmarks/dqn_driving --steps=2000 --learning_starts=100" \
  "new_driving=$NEW/bazel-bin/benchmarks/dqn_driving --steps=2000 --learning_starts=100"
