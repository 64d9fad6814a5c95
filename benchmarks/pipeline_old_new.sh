#!/usr/bin/env bash
# The pipeline benchmark of two builds in one sitting (benchmarks/sitting.sh,
# alternated round by round): an old commit's train/run against this
# checkout's, on the same recording and spec. Build the old one in its own
# checkout first (git worktree add DIR COMMIT; in DIR: bazel build //train:run).
#
#   bazel build //benchmarks:pipeline
#   bash benchmarks/pipeline_old_new.sh --old=DIR/bazel-bin/train/run --out=FILE \
#       [--rounds=2] [--epochs=5] [--pause=PATTERN] [--log=FILE]
set -euo pipefail
cd "$(dirname "$0")/.."
old="" out="" rounds=2 epochs=5 pass=()
for a in "$@"; do
  case "$a" in
    --old=*) old=${a#*=} ;;
    --out=*) out=${a#*=} ;;
    --rounds=*) rounds=${a#*=} ;;
    --epochs=*) epochs=${a#*=} ;;
    --pause=* | --log=*) pass+=("$a") ;;
    *) echo "pipeline_old_new: unknown flag $a" >&2; exit 2 ;;
  esac
done
[ -x "$old" ] || { echo "pipeline_old_new: --old=$old is not an executable train/run" >&2; exit 2; }
[ -n "$out" ] || { echo "pipeline_old_new: --out=FILE is required" >&2; exit 2; }
bin=bazel-bin/benchmarks/pipeline
[ -x "$bin" ] || { echo "pipeline_old_new: $bin is not built (bazel build //benchmarks:pipeline)" >&2; exit 2; }
# Each line's "build" names the commit its binary was stamped with.
exec bash benchmarks/sitting.sh --out="$out" --rounds="$rounds" --settle=10 "${pass[@]}" \
  "old=$bin --epochs=$epochs --train=$old" "new=$bin --epochs=$epochs"
