#!/usr/bin/env bash
# keepout montecarlo: threads = 1 and threads = 2 give byte-identical outputs,
# and `simulate --mc-run K --seed S` replays row K. Args: KEEPOUT_BIN SOURCE_DIR.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
sc="$src/scenarios/example1.toml"
common=(--runs 16 --seed 5 --set simulation.duration=30 --set montecarlo.inertia_percent=10)
"$bin" montecarlo "$sc" "${common[@]}" --threads 1 -o "$tmp/t1" > /dev/null 2>&1
"$bin" montecarlo "$sc" "${common[@]}" --threads 2 -o "$tmp/t2" > /dev/null 2>&1
desc="runs.csv identical for 1 and 2 threads"; check cmp -s "$tmp/t1/runs.csv" "$tmp/t2/runs.csv"
desc="summary.json identical for 1 and 2 threads"; check cmp -s "$tmp/t1/summary.json" "$tmp/t2/summary.json"
desc="16 rows"; check test "$(($(wc -l < "$tmp/t1/runs.csv") - 1))" -eq 16
"$bin" simulate "$sc" --set simulation.duration=30 --set montecarlo.inertia_percent=10 --mc-run 11 --seed 5 \
  -o "$tmp/replay" > /dev/null 2>&1
row=$(awk -F, 'NR > 1 && $1 == 11 { print $32 "," $33 }' "$tmp/t1/runs.csv")   # peak_torque_Nm, effort_Nms
rep=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(repr(j['peak_torque_Nm'])+','+repr(j['effort_Nms']))" "$tmp/replay/summary.json")
desc="replay of run 11 matches its row ($row vs $rep)"
check /usr/bin/python3 -c "import sys; a=[float(x) for x in sys.argv[1].split(',')]; b=[float(x) for x in sys.argv[2].split(',')]; sys.exit(a != b)" "$row" "$rep"
"$bin" montecarlo "$sc" --runs 0 -o "$tmp/bad" > /dev/null 2> "$tmp/err"; rc=$?
desc="--runs 0 is bad input (exit 2, nothing written)"; check test "$rc" -eq 2 -a ! -e "$tmp/bad"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
