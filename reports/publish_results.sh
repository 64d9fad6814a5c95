#!/usr/bin/env bash
# Copies an experiment's output (reports/runs/<experiment>/<profile>) to
# reports/results/<experiment>/<profile>, the committed place, without what
# only a resume needs (checkpoints, locks): tables, figures, README.md,
# experiment.json and every run's spec, run record, metrics, result, splits
# and sample PNGs. The copy keeps the layout, so
#   bazel run //reports:render -- --out=reports/results/<experiment>/<profile>
# redraws its tables and figures from it alone.
#
# It refuses runs that do not all come from one clean stamped build (the
# binaries' git commit and dirty flag in each run.json, //reports:provenance)
# unless given --allow-mixed-builds; either way the README.md it publishes
# lists the builds (its Provenance section), and reports/results/CLAIMS.md is
# rendered again across the committed experiments.
#   bash reports/publish_results.sh [--allow-mixed-builds] imitation_sim cpu
set -euo pipefail
cd "$(dirname "$0")/.."
allow=()
if [[ "${1:-}" == --allow-mixed-builds ]]; then allow=(--allow_mixed_builds); shift; fi
[[ $# -eq 2 ]] || { echo "usage: publish_results.sh [--allow-mixed-builds] EXPERIMENT PROFILE" >&2; exit 2; }
experiment="$1"; profile="$2"
src="reports/runs/$experiment/$profile"
dst="reports/results/$experiment/$profile"
[[ -f "$src/README.md" ]] || { echo "publish_results: $src/README.md not found (run the experiment first)" >&2; exit 1; }
bazel run //reports:provenance -- --out="$src" "${allow[@]}" ||
  { echo "publish_results: not publishing $src (bash reports/publish_results.sh --allow-mixed-builds $experiment $profile publishes it with these builds listed in its README.md)" >&2; exit 1; }
bazel run //reports:render -- --out="$src"  # README.md with the current claim lines and Provenance
tmp="$dst.tmp.$$"
rm -rf "$tmp"
mkdir -p "$tmp"
tar -C "$src" --exclude=checkpoints --exclude=lock --exclude='*.tmp.*' -cf - . | tar -C "$tmp" -xf -
rm -rf "$dst"
mv "$tmp" "$dst"
bazel run //reports:render -- --tree=reports/results
echo "published $src -> $dst ($(du -sh "$dst" | cut -f1))"
