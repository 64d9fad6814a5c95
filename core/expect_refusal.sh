#!/usr/bin/env bash
# Sourced by the flag tests (tools/binary_flags_test.sh,
# benchmarks/flags_test.sh): expect_refusal "<message part>" binary args...
# passes when the binary exits 2 and its stderr holds the message part;
# $failures counts the ones that did not.
failures=0
expect_refusal() {
  local want="$1"; shift
  local out rc
  out=$("$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 2 ] || ! grep -qF -- "$want" <<<"$out"; then
    echo "FAIL: $* -> exit $rc, stderr: $out (wanted exit 2 and \"$want\")"
    failures=$((failures + 1))
  else
    echo "ok: $* -> $want"
  fi
}
