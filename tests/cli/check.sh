#!/usr/bin/env bash
# keepout check: the torque-limit estimate and the viable start.
# Args: KEEPOUT_BIN SOURCE_DIR.
set -u
bin="$1"; src="$2"
pass=0; fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
sc="$src/scenarios/example1.toml"
out=$("$bin" check "$sc" --set 'actuator.max_torque=[1,1,1]' 2>/dev/null); rc=$?
desc="a 1 N m box on Example 1 binds: check warns and points to the safety filter (rc $rc)"
check test "$rc" -eq 0 -a "${out#*WARNING: the limit binds}" != "$out" -a "${out#*filter = \"cbf\"}" != "$out"
out=$("$bin" check "$sc" --set 'actuator.max_torque=[20,20,20]' 2>/dev/null)
desc="a 20 N m box does not bind along the nominal run"
check test "${out#*does not bind}" != "$out" -a "${out#*WARNING}" = "$out"
out=$("$bin" check "$sc" 2>/dev/null)
desc="without a box there is no torque-limit line, and the start is viable"
check test "${out#*torque limit}" = "$out" -a "${out#*viable start: yes}" != "$out"
out=$("$bin" check "$sc" --set 'actuator.max_torque=[1,1,1]' --set 'initial.omega=[0.2,0.2,0.2]' 2>/dev/null)
desc="a fast start (0.35 rad/s) with a 1 N m box is not viable: its stopping angle exceeds its margin"
check test "${out#*viable start: NO}" != "$out"
out=$("$bin" check "$sc" --set simulation.control_period=0.001 --set simulation.duration=400 2>/dev/null)
desc="check estimates the trajectory's size before any run (400 s at 1 kHz: about 295 MB)"
check test "${out#*trajectory.csv of about 295 MB (400000 control steps}" != "$out"
out=$("$bin" check "$src/scenarios/profile_scan.toml" 2>/dev/null)
desc="an imported profile: check gives its rows and span, and that it stays outside every cone"
check test "${out#*reference: table (601 rows, t = 0 to 300 s)}" != "$out" -a "${out#*outside every cone over the 300 s run}" != "$out"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
