#!/usr/bin/env bash
# Copies an experiment's output (reports/runs/<experiment>/<profile>) to
# reports/results/<experiment>/<profile>, the committed place, without what
# only a resume needs (checkpoints, locks): tables, figures, README.md,
# experiment.json and every run's spec, run record, metrics, result, splits
# and sample PNGs. The copy keeps the layout, so
#   bazel run //reports:render -- --out=reports/results/<experiment>/<profile>
# redraws its tables and figures from it alone.
#   bash reports/publish_results.sh imitation_sim cpu
set -euo pipefail
cd "$(dirname "$0")/.."
experiment="$1"; profile="$2"
src="reports/runs/$experiment/$profile"
dst="reports/results/$experiment/$profile"
[[ -f "$src/README.md" ]] || { echo "publish_results: $src/README.md not found (run the experiment first)" >&2; exit 1; }
tmp="$dst.tmp.$$"
rm -rf "$tmp"
mkdir -p "$tmp"
tar -C "$src" --exclude=checkpoints --exclude=lock --exclude='*.tmp.*' -cf - . | tar -C "$tmp" -xf -
rm -rf "$dst"
mv "$tmp" "$dst"
echo "published $src -> $dst ($(du -sh "$dst" | cut -f1))"
