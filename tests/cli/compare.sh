#!/usr/bin/env bash
# keepout compare: every law on every scenario, the table files and one run
# directory per (scenario, law); bad input writes nothing. Args: KEEPOUT_BIN SOURCE_DIR.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
"$bin" compare "$src/scenarios/example1.toml" "$src/scenarios/kulumani_lee_multi_adaptive.toml" \
  --laws ftsmc,kulumani-lee,geometric-pd --set simulation.duration=0.5 --no-figures -o "$tmp/c" > "$tmp/out" 2> "$tmp/err"
rc=$?
desc="exit 0"; check test "$rc" -eq 0
desc="comparison.csv has a header and 6 rows"; check test "$(wc -l < "$tmp/c/comparison.csv")" -eq 7
desc="comparison.csv header"
check grep -qx "scenario,law,status,detail,min_margin_deg,violated,settle_time_s,final_err_angle_deg,peak_torque_Nm,effort_Nms,chattering_Nm_per_s,eval_ns,run_dir" "$tmp/c/comparison.csv"
desc="comparison.md has 6 rows"; check test "$(grep -c '^| \(example1\|kulumani_lee_multi_adaptive\) |' "$tmp/c/comparison.md")" -eq 6
desc="the table is printed, with what happened (0.5 s: not settled)"
check grep -q '| kulumani_lee_multi_adaptive | kulumani-lee | not_settled |' "$tmp/out"
for d in example1/ftsmc example1/kulumani-lee example1/geometric-pd kulumani_lee_multi_adaptive/kulumani-lee; do
  desc="run directory $d"; check test -s "$tmp/c/$d/trajectory.csv" -a -s "$tmp/c/$d/summary.json"
done
desc="each run has its law"
check /usr/bin/python3 -c "import json,sys; sys.exit(json.load(open(sys.argv[1]))['law'] != 'geometric-pd')" \
  "$tmp/c/example1/geometric-pd/summary.json"
desc="the law's estimate is in the trajectory"
check /usr/bin/python3 -c "
import csv,sys
rows=list(csv.DictReader(open(sys.argv[1])))
sys.exit(not (float(rows[-1]['dhat_x']) > 0 and all(float(r['dhat_x']) == 0 for r in csv.DictReader(open(sys.argv[2])))))" \
  "$tmp/c/kulumani_lee_multi_adaptive/kulumani-lee/trajectory.csv" "$tmp/c/example1/ftsmc/trajectory.csv"
"$bin" compare "$src/scenarios/example1.toml" --laws ftsmc,pid -o "$tmp/bad" > /dev/null 2> "$tmp/err"; rc=$?
desc="an unknown law is bad input (exit 2, one line, nothing written)"
check test "$rc" -eq 2 -a ! -e "$tmp/bad" -a "$(wc -l < "$tmp/err")" -eq 1
desc="the message names the law"; check grep -q "unknown law 'pid'" "$tmp/err"
"$bin" compare "$src/scenarios/example1.toml" --set controller.kulumani-lee.kp=-1 -o "$tmp/bad" > /dev/null 2> "$tmp/err"; rc=$?
desc="a bad gain is bad input before any run (exit 2, nothing written)"; check test "$rc" -eq 2 -a ! -e "$tmp/bad"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
