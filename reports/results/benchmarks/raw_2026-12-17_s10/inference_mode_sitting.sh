#!/usr/bin/env bash
# dqn_driving at three commits in one sitting, the cpu suite paused:
# a482a13 (before numquads 1), c57cfbc (numquads 1), a2b50d1 (the frozen
# backbone under InferenceMode). Each argument after the output file is a
# checkout with `bazel build -c opt //benchmarks:dqn_driving` done, in that order.
set -euo pipefail
out=${1:?output .jsonl}; shift
cmds=()
for dir in "$@"; do
  cmds+=("$(git -C "$dir" rev-parse --short HEAD)=$dir/bazel-bin/benchmarks/dqn_driving --steps=2000 --learning_starts=100")
done
bash benchmarks/sitting.sh --out="$out" --rounds=4 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log "${cmds[@]}"
