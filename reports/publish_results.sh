#!/usr/bin/env bash
# Copies experiment output to the committed place, reports/results, without
# what only a resume needs (checkpoints, locks): tables, figures, README.md,
# experiment.json and every run's spec, run record, metrics, result, splits
# and sample PNGs. The copy keeps the layout, so //reports:render redraws its
# tables and figures from it alone.
#   bash reports/publish_results.sh [--allow-mixed-builds] EXPERIMENT PROFILE
#     reports/runs/<experiment>/<profile> -> reports/results/<experiment>/<profile>
#   bash reports/publish_results.sh [--allow-mixed-builds] --suite OUT PROFILE
#     a whole //experiments:suite output tree (one folder per experiment and
#     CLAIMS.md at the top) -> reports/results/<profile>
#   bash reports/publish_results.sh [--allow-mixed-builds] --suite OUT PROFILE EXPERIMENT...
#     only the named (finished) experiments of OUT, and its params/ if it has
#     one; the other experiments already in reports/results/<profile> stay. For
#     a suite run in batches of experiments, e.g. one per sitting on machines
#     that may not come back: each published experiment lists its own build.
#
# It refuses runs that do not all come from one clean stamped build (the
# binaries' git commit and dirty flag in each run.json, //reports:provenance)
# unless given --allow-mixed-builds; either way the README.md it publishes
# lists the builds (its Provenance section), and CLAIMS.md is rendered again
# across the published experiments.
set -euo pipefail
cd "$(dirname "$0")/.."
allow=()
if [[ "${1:-}" == --allow-mixed-builds ]]; then allow=(--allow_mixed_builds); shift; fi
usage="usage: publish_results.sh [--allow-mixed-builds] EXPERIMENT PROFILE | --suite OUT PROFILE [EXPERIMENT...]"

# Checks one experiment output directory's provenance and renders it.
check_and_render() {
  local dir="$1"
  [[ -f "$dir/README.md" ]] || { echo "publish_results: $dir/README.md not found (run the experiment first)" >&2; exit 1; }
  bazel run //reports:provenance -- --out="$dir" "${allow[@]}" ||
    { echo "publish_results: not publishing $dir (--allow-mixed-builds publishes it with these builds listed in its README.md)" >&2; exit 1; }
  bazel run //reports:render -- --out="$dir"  # README.md with the current claim lines and Provenance
}

# src -> dst without checkpoints, locks and temporaries; dst replaced whole,
# except the READING.md files people wrote in it (render links them), which
# are kept where src has none.
copy_tree() {
  local src="$1" dst="$2" tmp="$2.tmp.$$"
  rm -rf "$tmp"
  mkdir -p "$tmp"
  tar -C "$src" --exclude=checkpoints --exclude=lock --exclude='*.tmp.*' -cf - . | tar -C "$tmp" -xf -
  if [[ -d "$dst" ]]; then
    (cd "$dst" && find . -name READING.md) | while read -r reading; do
      [[ -e "$tmp/$reading" ]] || {
        mkdir -p "$tmp/$(dirname "$reading")"
        cp "$dst/$reading" "$tmp/$reading"
        echo "publish_results: kept $dst/${reading#./}, written for the results it replaces: check it against the new ones" >&2
      }
    done
  fi
  rm -rf "$dst"
  mv "$tmp" "$dst"
}

# The tree to publish when only some experiments of a suite output are named:
# those experiments (and params/, if the suite wrote it) from src without
# checkpoints, locks and temporaries, and every other experiment (and params/)
# of the published tree dst as it is.
stage_tree() {
  local src="$1" dst="$2" stage="$3" name
  shift 3
  rm -rf "$stage"
  mkdir -p "$stage"
  for name in "$@"; do
    [[ -f "$src/$name/experiment.json" ]] || { echo "publish_results: no experiment $name under $src" >&2; return 1; }
    tar -C "$src" --exclude=checkpoints --exclude=lock --exclude='*.tmp.*' -cf - "$name" | tar -C "$stage" -xf -
  done
  if [[ -d "$src/params" ]]; then
    cp -r "$src/params" "$stage/"
    [[ ! -f "$src/params.log" ]] || cp "$src/params.log" "$stage/"
  fi
  if [[ -d "$dst" ]]; then
    for name in "$dst"/*/; do
      name="$(basename "$name")"
      [[ -d "$dst/$name" && ! -e "$stage/$name" ]] || continue
      cp -r "$dst/$name" "$stage/"
      [[ "$name" != params || ! -f "$dst/params.log" ]] || cp "$dst/params.log" "$stage/"
    done
  fi
}

if [[ "${1:-}" == --suite ]]; then
  [[ $# -ge 3 ]] || { echo "$usage" >&2; exit 2; }
  src="$(cd "$2" && pwd)"; dst="reports/results/$3"; from="$src"
  shift 3
  if [[ $# -gt 0 ]]; then
    stage="$(pwd)/$dst.stage.$$"
    trap 'rm -rf "$stage"' EXIT
    stage_tree "$src" "$dst" "$stage" "$@"
    src="$stage"
  fi
  shopt -s nullglob
  records=("$src"/*/experiment.json)
  [[ ${#records[@]} -gt 0 ]] || { echo "publish_results: no experiment under $src" >&2; exit 1; }
  for record in "${records[@]}"; do check_and_render "$(dirname "$record")"; done
  copy_tree "$src" "$dst"
  bazel run //reports:render -- --tree="$dst"
  echo "published $from -> $dst (${#records[@]} experiments, $(du -sh "$dst" | cut -f1))"
  exit 0
fi

[[ $# -eq 2 ]] || { echo "$usage" >&2; exit 2; }
experiment="$1"; profile="$2"
src="reports/runs/$experiment/$profile"
dst="reports/results/$experiment/$profile"
check_and_render "$src"
mkdir -p "$(dirname "$dst")"
copy_tree "$src" "$dst"
bazel run //reports:render -- --tree=reports/results
echo "published $src -> $dst ($(du -sh "$dst" | cut -f1))"
