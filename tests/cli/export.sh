#!/usr/bin/env bash
# keepout export: the files it writes, reproducible bytes, and bad input
# (exit 2, nothing written). Args: KEEPOUT_BIN SOURCE_DIR.
set -u
bin="$1"; src="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
"$bin" simulate "$src/scenarios/example1.toml" --set simulation.duration=2 -o "$tmp/run" > /dev/null 2>&1
"$bin" export "$tmp/run" --format aem -o "$tmp/a.aem" --epoch 2026-12-14T10:00:00 > /dev/null; rc=$?
desc="aem: exit 0, a CCSDS AEM with 201 data lines"
check test "$rc" -eq 0 -a "$(head -c 22 "$tmp/a.aem")" = "CCSDS_AEM_VERS  = 1.0" \
  -a "$(sed -n '/DATA_START/,/DATA_STOP/p' "$tmp/a.aem" | wc -l)" -eq 203
"$bin" export "$tmp/run" --format aem -o "$tmp/b.aem" --epoch 2026-12-14T10:00:00 > /dev/null
desc="the same run exports the same bytes"; check cmp -s "$tmp/a.aem" "$tmp/b.aem"
"$bin" export "$tmp/run" --format csv-mrp > /dev/null; rc=$?
desc="csv-mrp: default path RUN_DIR/attitude_mrp.csv"; check test "$rc" -eq 0 -a -s "$tmp/run/attitude_mrp.csv"
"$bin" export "$tmp/run" --format xml -o "$tmp/bad1" > /dev/null 2> "$tmp/err"; rc=$?
desc="an unknown format exits 2, one line, nothing written"
check test "$rc" -eq 2 -a ! -e "$tmp/bad1" -a "$(wc -l < "$tmp/err")" -eq 1
"$bin" export "$tmp/run" --format aem --epoch 2026-02-30T00:00:00 -o "$tmp/bad2" > /dev/null 2> "$tmp/err"; rc=$?
desc="a bad epoch exits 2, nothing written"; check test "$rc" -eq 2 -a ! -e "$tmp/bad2"
"$bin" export "$tmp/nothing" --format aem -o "$tmp/bad3" > /dev/null 2> "$tmp/err"; rc=$?
desc="a missing run directory exits 2 naming the file ($(cat "$tmp/err"))"
check test "$rc" -eq 2 -a ! -e "$tmp/bad3" && grep -q "nothing/summary.json" "$tmp/err"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
