#!/usr/bin/env bash
# keepout plot: its help names the command that was typed. Args: KEEPOUT_BIN SOURCE_DIR.
set -u
bin="$1"
pass=0; fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
out=$("$bin" plot --help 2>&1); rc=$?
desc="keepout plot --help says 'usage: keepout plot' (rc $rc: $(printf '%s' "$out" | head -1))"
check test "$rc" -eq 0 -a "${out#usage: keepout plot}" != "$out"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
