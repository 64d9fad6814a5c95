#!/usr/bin/env bash
# `bazel run //experiments:params [-- --out=DIR]`: the parameter counts of
# every model variant and the paper's "about 2.5x fewer parameters than World
# Models" claim, as tables (tables/params.{md,csv}, params_claims.csv). It
# trains nothing, so the common flags --profile, --seeds, --jobs and
# --dataset are accepted and ignored; the default --out is
# reports/runs/params in the workspace.
set -euo pipefail
out="${BUILD_WORKSPACE_DIRECTORY:-.}/reports/runs/params"
for arg in "$@"; do
  case "$arg" in
    --out=*) out="${arg#--out=}" ;;
    --profile=*|--seeds=*|--jobs=*|--dataset=*|--experiment=*) ;;
    *) echo "params: unknown flag $arg" >&2; exit 2 ;;
  esac
done
if [[ -z "${RUNFILES_DIR:-}" ]]; then
  if [[ -d "$0.runfiles" ]]; then RUNFILES_DIR="$(cd "$0.runfiles" && pwd)"; else RUNFILES_DIR="$(cd .. && pwd)"; fi
fi
exec "$RUNFILES_DIR/carnet_bench/tools/param_count" --out="$out"
