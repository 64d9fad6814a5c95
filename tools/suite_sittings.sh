#!/usr/bin/env bash
# A long //experiments:suite run kept in a folder outside the work tree, run
# as a list of sittings that a later session resumes with the same binaries.
#
#   tools/suite_sittings.sh DIR build [COMMIT]  fresh clone of COMMIT (default HEAD) into DIR/src,
#                                               its suite, render and suite_time copied to DIR/bin;
#                                               refuses a dirty or unstamped build
#   tools/suite_sittings.sh DIR start           works through DIR/plan in the background
#   tools/suite_sittings.sh DIR pause WHY       SIGSTOP to the sitting (for a build, test or benchmark)
#   tools/suite_sittings.sh DIR cont            SIGCONT
#   tools/suite_sittings.sh DIR status          the plan's steps, done or not, and the last progress line
#
# DIR/plan has one step per line, done in order ('#' starts a comment):
#   sitting SEEDS EXPERIMENT[,EXPERIMENT...]   --suite --profile=cpu --jobs=2 on those experiments
#   pilot NAME                                 snapshot of DIR/out without checkpoints in DIR/NAME,
#                                              and its power table (render --plan_power) in DIR/NAME.md
# A step is done when DIR/steps.log says so; a sitting that ends with an error
# stops the list (see DIR/progress.log). Every step, pause and resume is
# logged with its UTC time in DIR/steps.log, so the wall time can leave the
# pauses out. The data root is DIR/data (datasets and the stage store), the
# output tree DIR/out.
set -euo pipefail
usage="usage: suite_sittings.sh DIR build [COMMIT] | start | pause WHY | cont | status"
[[ $# -ge 2 ]] || { echo "$usage" >&2; exit 2; }
dir="$(mkdir -p "$1" && cd "$1" && pwd)"
command="$2"
shift 2
log="$dir/steps.log"
now() { date -u +%FT%TZ; }
note() { echo "$(now) $*" >> "$log"; }

build() {
  local repo commit
  repo="$(cd "$(dirname "$0")/.." && pwd)"
  commit="$(git -C "$repo" rev-parse "${1:-HEAD}")"
  [[ ! -e "$dir/bin" ]] || { echo "suite_sittings: $dir/bin exists (one build per suite)" >&2; exit 1; }
  rm -rf "$dir/src"
  git clone -q "$repo" "$dir/src"
  git -C "$dir/src" checkout -q "$commit"
  (cd "$dir/src" && bazel build //experiments:suite //reports:render //reports:suite_time)
  local status="$dir/src/bazel-out/stable-status.txt"
  grep -q "^STABLE_CARNET_GIT_COMMIT $commit\$" "$status" && grep -q "^STABLE_CARNET_GIT_DIRTY false\$" "$status" ||
    { echo "suite_sittings: the build is not stamped clean $commit ($status)" >&2; exit 1; }
  mkdir -p "$dir/bin.tmp"
  for target in experiments/suite reports/render reports/suite_time; do
    cp -rL "$dir/src/bazel-bin/$target" "$dir/src/bazel-bin/$target.runfiles" "$dir/bin.tmp/"
  done
  mv "$dir/bin.tmp" "$dir/bin"
  (cd "$dir/src" && bazel shutdown)
  note "build $commit"
}

step_done() { grep -q " done $1\$" "$log" 2> /dev/null; }  # names: [a-z_,0-9 ]

# The plan's steps, one per line, comments and blank lines left out.
plan_steps() {
  local line words
  while read -r line; do
    read -r -a words <<< "${line%%#*}"
    [[ ${#words[@]} -eq 0 ]] || echo "${words[*]}"
  done < "$dir/plan"
}

# Runs the plan's steps that are not done yet, in order.
work() {
  local step kind
  while read -r step; do
    read -r -a kind <<< "$step"
    step_done "$step" && continue
    note "begin ${kind[*]}"
    case "${kind[0]}" in
      sitting)
        if "$dir/bin/suite" --suite --profile=cpu --jobs=2 --seeds="${kind[1]}" --suite_experiments="${kind[2]}" \
            --out="$dir/out" --data_root="$dir/data" < /dev/null >> "$dir/progress.log" 2>&1; then  # stdin: the plan
          note "done ${kind[*]}"
        else
          note "failed ${kind[*]} rc=$?"
          return 1
        fi
        ;;
      pilot)
        rm -rf "$dir/${kind[1]}"
        mkdir -p "$dir/${kind[1]}"
        tar -C "$dir/out" --exclude=checkpoints --exclude=lock --exclude='*.tmp.*' -cf - . | tar -C "$dir/${kind[1]}" -xf -
        # Outside `bazel run` the renderer needs the paper's numbers named: its build's own copy.
        "$dir/bin/render" --tree="$dir/${kind[1]}" --plan_power \
          --published="$dir/bin/render.runfiles/carnet_bench/reports/published/published.json" > "$dir/${kind[1]}.md"
        note "done ${kind[*]}"
        ;;
      *) note "failed ${kind[*]}: unknown step"; return 1 ;;
    esac
  done < <(plan_steps)
}

# The process group of the running `start` (setsid makes its pid the group).
group() { [[ -f "$dir/start.pid" ]] && kill -0 "$(cat "$dir/start.pid")" 2> /dev/null && cat "$dir/start.pid"; }

case "$command" in
  build) build "$@" ;;
  start)
    [[ -x "$dir/bin/suite" && -f "$dir/plan" ]] || { echo "suite_sittings: $dir needs bin/ (build) and plan" >&2; exit 1; }
    [[ -z "$(group)" ]] || { echo "suite_sittings: already running (pid $(group))" >&2; exit 1; }
    setsid nohup "$0" "$dir" work > /dev/null 2>&1 < /dev/null &
    echo "suite_sittings: started (pid $!), see $dir/steps.log and $dir/progress.log"
    ;;
  work) echo $$ > "$dir/start.pid"; note "start"; work || true; note "stop" ;;
  pause) pid="$(group)" || { echo "suite_sittings: not running" >&2; exit 1; }
    kill -STOP -- "-$pid"; note "paused: ${*:-no reason given}" ;;
  cont) pid="$(group)" || { echo "suite_sittings: not running" >&2; exit 1; }
    kill -CONT -- "-$pid"; note "resumed" ;;
  status)
    while read -r step; do
      if step_done "$step"; then echo "done     $step"; else echo "to do    $step"; fi
    done < <(plan_steps)
    if pid="$(group)"; then echo "running (pid $pid)"; else echo "not running"; fi
    [[ ! -f "$dir/progress.log" ]] || tail -c 400 "$dir/progress.log" | tr '\r' '\n' | grep -v '^$' | tail -1 || true
    ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
