#!/usr/bin/env bash
# keepout montecarlo: threads = 1 and threads = 2 give byte-identical outputs,
# `simulate --mc-run K --seed S` replays row K, and runs with status error
# give exit code 5 (montecarlo and sweep). Args: KEEPOUT_BIN SOURCE_DIR.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
sc="$src/scenarios/example1.toml"
common=(--runs 16 --seed 5 --set simulation.duration=30 --set montecarlo.inertia_percent=10)
"$bin" montecarlo "$sc" "${common[@]}" --threads 1 -o "$tmp/t1" > "$tmp/t1.out" 2>&1
"$bin" montecarlo "$sc" "${common[@]}" --threads 2 -o "$tmp/t2" > /dev/null 2>&1
desc="runs.csv identical for 1 and 2 threads"; check cmp -s "$tmp/t1/runs.csv" "$tmp/t2/runs.csv"
desc="summary.json identical for 1 and 2 threads"; check cmp -s "$tmp/t1/summary.json" "$tmp/t2/summary.json"
desc="16 rows"; check test "$(($(wc -l < "$tmp/t1/runs.csv") - 1))" -eq 16
# The printed replay line, run as printed (K = 11), reproduces row 11: it
# carries the campaign's --set overrides and its scenario hash.
hint=$(sed -n 's/^replay run K *//p' "$tmp/t1.out")
desc="the replay hint carries the overrides and the hash ($hint)"
check test -n "$hint" -a "${hint#*--set simulation.duration=30 --set montecarlo.inertia_percent=10}" != "$hint" \
  -a "${hint#*--scenario-hash }" != "$hint"
replay_cmd=$(printf '%s' "${hint#keepout }" | sed 's/--mc-run K/--mc-run 11/')
eval "\"\$bin\" $replay_cmd -o \"\$tmp/replay\"" > /dev/null 2>&1
wrong_cmd=$(printf '%s' "$replay_cmd" | sed 's/inertia_percent=10/inertia_percent=11/')
eval "\"\$bin\" $wrong_cmd -o \"\$tmp/wrong\"" > /dev/null 2> "$tmp/wrong.err"; rc=$?
desc="a replay of a different scenario is refused (exit 2, nothing written: $(head -c 120 "$tmp/wrong.err"))"
check test "$rc" -eq 2 -a ! -e "$tmp/wrong"
row=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i }
               NR > 1 && $1 == 11 { print $col["peak_torque_Nm"] "," $col["effort_Nms"] }' "$tmp/t1/runs.csv")
rep=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(repr(j['peak_torque_Nm'])+','+repr(j['effort_Nms']))" "$tmp/replay/summary.json")
desc="replay of run 11 matches its row ($row vs $rep)"
check /usr/bin/python3 -c "import sys; a=[float(x) for x in sys.argv[1].split(',')]; b=[float(x) for x in sys.argv[2].split(',')]; sys.exit(a != b)" "$row" "$rep"
"$bin" montecarlo "$sc" --runs 0 -o "$tmp/bad" > /dev/null 2> "$tmp/err"; rc=$?
desc="--runs 0 is bad input (exit 2, nothing written)"; check test "$rc" -eq 2 -a ! -e "$tmp/bad"
# --fail-on-violation: exit 4 when a run enters a cone, outputs written; 0 when none does.
"$bin" montecarlo "$src/scenarios/example1_unconstrained.toml" --runs 1 --set simulation.duration=100 \
  --set montecarlo.initial_attitude=nominal --set montecarlo.omega_sigma=0 \
  --fail-on-violation -o "$tmp/viol" > /dev/null 2>&1; rc=$?
desc="--fail-on-violation exits 4 on a violated campaign, with its outputs written (rc $rc)"
check test "$rc" -eq 4 -a -s "$tmp/viol/runs.csv" -a -s "$tmp/viol/summary.json"
"$bin" montecarlo "$sc" --runs 2 --seed 5 --set simulation.duration=30 --fail-on-violation -o "$tmp/clean" \
  > /dev/null 2>&1; rc=$?
desc="--fail-on-violation exits 0 when no run is violated (rc $rc)"; check test "$rc" -eq 0
# Runs with status error: the others go on, the outputs are written, the
# reason is each row's detail and summary.json's errors, and the exit code is
# 5 (4 wins with --fail-on-violation and a violation).
"$bin" montecarlo "$sc" --runs 3 --threads 2 --set simulation.duration=5 --set montecarlo.min_initial_margin_deg=179 \
  -o "$tmp/errs" > "$tmp/errs.out" 2> "$tmp/errs.err"; rc=$?
desc="a campaign with error runs exits 5, outputs written, one line on stderr (rc $rc)"
check test "$rc" -eq 5 -a -s "$tmp/errs/runs.csv" -a -s "$tmp/errs/summary.json" \
  -a "$(grep -c 'keepout: montecarlo: 3 of 3 runs have status error' "$tmp/errs.err")" -eq 1
desc="each error row names the key to relax in detail"
check test "$(grep -c ',error,no admissible initial attitude found: .*min_initial_margin_deg' "$tmp/errs/runs.csv")" -eq 3
desc="summary.json lists the reason with its run count and first run"
check /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); e=j['errors']; \
sys.exit(not (len(e) == 1 and e[0]['runs'] == 3 and e[0]['first_run'] == 0 and 'min_initial_margin_deg' in e[0]['detail'] \
and j['errors_unlisted'] == 0 and j['status_counts']['error'] == 3))" "$tmp/errs/summary.json"
desc="the report prints the reason"; check grep -q '^error  *3 runs (the first: run 0): no admissible' "$tmp/errs.out"
"$bin" montecarlo "$sc" --runs 2 --seed 5 --set simulation.duration=30 -o "$tmp/noerr" > /dev/null 2>&1; rc=$?
desc="a campaign without error runs exits 0 (rc $rc)"; check test "$rc" -eq 0
help=$("$bin" montecarlo --help 2>&1)
desc="montecarlo --help documents exit code 5"; check test "${help#*5 some runs have status error}" != "$help"
# sweep shares the path: the point whose draws fail is named, the other is clean.
"$bin" sweep "$sc" --runs 2 --set simulation.duration=5 --set montecarlo.min_initial_margin_deg=1,179 -o "$tmp/sw" \
  > /dev/null 2> "$tmp/sw.err"; rc=$?
desc="a sweep with error runs exits 5 and names the first failing point ($(tail -n 1 "$tmp/sw.err"))"
check test "$rc" -eq 5 -a -s "$tmp/sw/sweep.csv" \
  -a "$(grep -c 'keepout: sweep: 2 of 4 runs have status error (the errors column); the first at montecarlo.min_initial_margin_deg=179: no admissible' "$tmp/sw.err")" -eq 1
help=$("$bin" sweep --help 2>&1)
desc="sweep --help documents exit code 5"; check test "${help#*5 some runs have status error}" != "$help"
# report: a campaign directory is reported (not a JSON type error), with the
# scenario's name; a directory without a summary is bad input naming the file.
out=$("$bin" report "$tmp/t1" "$tmp/replay" 2>&1); rc=$?
desc="report reads a campaign and a run, by scenario name (rc $rc)"
check test "$rc" -eq 0 -a "${out#*0 of 16 runs}" != "$out" -a "${out#*Paper Example 1}" != "$out"
out=$("$bin" report "$tmp/t1" "$tmp/nothing_here" 2>&1); rc=$?
desc="report on a directory without summary.json exits 2 naming it ($out)"
check test "$rc" -eq 2 -a "${out#*nothing_here/summary.json}" != "$out" -a "$(printf '%s\n' "$out" | wc -l)" -eq 1
ver=$("$bin" --version 2>&1); rc=$?
desc="--version prints 'keepout <version>' and exits 0 ($ver)"; check test "$rc" -eq 0 -a "${ver#keepout }" != "$ver"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
