#!/usr/bin/env bash
# `bazel run //experiments:<name>`: the one runner with --experiment=<name>
# (set by the target's args), finding it through the runfiles tree.
set -euo pipefail
if [[ -z "${RUNFILES_DIR:-}" ]]; then
  if [[ -d "$0.runfiles" ]]; then
    RUNFILES_DIR="$(cd "$0.runfiles" && pwd)"
  else
    RUNFILES_DIR="$(cd .. && pwd)"  # bazel run starts in <runfiles>/carnet_bench
  fi
  export RUNFILES_DIR
fi
exec "$RUNFILES_DIR/carnet_bench/experiments/runner" "$@"
