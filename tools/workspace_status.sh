#!/usr/bin/env bash
# Bazel's --workspace_status_command (see .bazelrc): the commit and dirty flag
# the stamped binaries carry (core/build_stamp.h). STABLE_ keys: a change
# relinks only binaries with stamp = 1; volatile keys would not relink them.
commit=$(git rev-parse HEAD 2>/dev/null || echo unknown)
if [[ "$commit" == unknown ]]; then
  dirty=unknown
elif [[ -n "$(git status --porcelain --untracked-files=no 2>/dev/null)" ]]; then
  dirty=true
else
  dirty=false
fi
echo "STABLE_CARNET_GIT_COMMIT $commit"
echo "STABLE_CARNET_GIT_DIRTY $dirty"
