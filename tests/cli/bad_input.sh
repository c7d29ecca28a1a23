#!/usr/bin/env bash
# Bad scenario input must be rejected cleanly by both `simulate` and `check`:
# exit code 2, exactly one line on stderr naming the file (or --set) and the
# key, and no output directory created.
#   usage: bash tests/cli/bad_input.sh <keepout binary> <source dir>
set -u

bin=$1
src=$2  # the source dir: every case is generated here, one from a shipped scenario
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=lib/record.sh
. "$(dirname "$0")/lib/record.sh"

# A valid scenario (the paper's Example 1); each case edits one line of it.
base() {
  cat <<'EOF'
name = "bad input base"
[spacecraft]
inertia = [[250.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]
boresight = [1.0, 0.0, 0.0]
[[keep_out]]
axis = [0.9276, 0.3736, 0.0]
half_angle_deg = 12.0
[initial]
attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }
omega = [0.01, 0.01, 0.01]
[disturbance]
model = "paper"
bound = 0.9
[controller]
alpha = 20.0
p = 0.6
q1 = 1.4
lambda = "auto"
psi_max = 10.0
[simulation]
duration = 1.0
control_period = 0.01
substeps = 1
EOF
}

# edited FROM TO: the base with the whole line FROM replaced by TO.
edited() {
  base | FROM=$1 TO=$2 awk '$0 == ENVIRON["FROM"] { print ENVIRON["TO"]; found = 1; next } { print }
                           END { if (!found) exit 1 }'
}


# check_run NAME WHO KEY FILE CMD [--set ...]: runs `keepout CMD` and checks
# the contract; WHO is what the line must start its message with (the file
# path, or --set for an override).
check_run() {
  local name=$1 who=$2 key=$3 file=$4 cmd=$5
  shift 5
  local out="$tmp/out" err="$tmp/stderr" rc lines
  rm -rf "$out"
  if [ "$cmd" = simulate ]; then
    "$bin" simulate "$file" -o "$out" "$@" >/dev/null 2>"$err"
  else
    "$bin" check "$file" "$@" >/dev/null 2>"$err"
  fi
  rc=$?
  lines=$(awk 'END { print NR }' "$err")
  if [ "$rc" -ne 2 ]; then
    record "$name ($cmd)" fail "exit code $rc, expected 2; stderr: $(head -c 300 "$err")"
  elif [ "$lines" -ne 1 ]; then
    record "$name ($cmd)" fail "stderr has $lines lines, expected 1: $(head -c 300 "$err")"
  elif ! grep -qF -- "error: $who" "$err"; then
    record "$name ($cmd)" fail "stderr does not name '$who': $(cat "$err")"
  elif ! grep -qF -- "$key" "$err"; then
    record "$name ($cmd)" fail "stderr does not contain '$key': $(cat "$err")"
  elif [ -e "$out" ]; then
    record "$name ($cmd)" fail "the output directory was created"
  else
    record "$name ($cmd)" ok ""
  fi
}

# bad NAME KEY COMMAND...: writes COMMAND's output as the scenario file and
# runs both simulate and check on it.
bad() {
  local name=$1 key=$2
  shift 2
  local f="$tmp/$name.toml"
  if ! "$@" >"$f"; then
    record "$name" fail "test setup: the edited line is not in the base file"
    return
  fi
  check_run "$name" "$f" "$key" "$f" simulate
  check_run "$name" "$f" "$key" "$f" check
}

# The base itself must be valid, or every case below proves nothing.
base >"$tmp/valid.toml"
if "$bin" check "$tmp/valid.toml" >/dev/null 2>"$tmp/stderr"; then
  record "valid base (check)" ok ""
else
  record "valid base (check)" fail "$(cat "$tmp/stderr")"
fi

ROT='attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }'
INERTIA='inertia = [[250.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]'

# Missing file and TOML syntax.
missing="$tmp/no_such_file.toml"
check_run missing_file "$missing" "cannot open file" "$missing" simulate
check_run missing_file "$missing" "cannot open file" "$missing" check
bad syntax_error "line 15" edited 'alpha = 20.0' 'alpha = '
# Unknown keys, wrong types.
bad unknown_key "controller.alpah" edited 'alpha = 20.0' 'alpah = 20.0'
bad unknown_attitude_key "initial.attitude.rotvecc" edited "$ROT" 'attitude = { rotvecc = [0, 0, 1] }'
bad unknown_keep_out_key "keep_out.0.half_angle" edited 'half_angle_deg = 12.0' 'half_angle = 12.0'
bad string_for_number "controller.alpha" edited 'alpha = 20.0' 'alpha = "high"'
bad short_array "spacecraft.boresight" edited 'boresight = [1.0, 0.0, 0.0]' 'boresight = [1.0, 0.0]'
# Spacecraft.
bad inertia_not_3x3 "spacecraft.inertia" edited "$INERTIA" 'inertia = [[250, 0], [0, 400]]'
bad inertia_asymmetric "spacecraft.inertia" edited "$INERTIA" 'inertia = [[250, 5, 0], [0, 400, 0], [0, 0, 300]]'
bad inertia_indefinite "spacecraft.inertia" edited "$INERTIA" 'inertia = [[250, 0, 0], [0, -400, 0], [0, 0, 300]]'
bad inertia_triangle "spacecraft.inertia" edited "$INERTIA" 'inertia = [[100, 0, 0], [0, 100, 0], [0, 0, 300]]'
bad boresight_zero "spacecraft.boresight" edited 'boresight = [1.0, 0.0, 0.0]' 'boresight = [0, 0, 0]'
bad axis_nan "keep_out.0.axis" edited 'axis = [0.9276, 0.3736, 0.0]' 'axis = [nan, 0, 0]'
# Cones.
bad half_angle_zero "keep_out.0.half_angle_deg" edited 'half_angle_deg = 12.0' 'half_angle_deg = 0'
bad half_angle_180 "keep_out.0.half_angle_deg" edited 'half_angle_deg = 12.0' 'half_angle_deg = 180'
many_cones() {
  base
  for _ in $(seq 16); do printf '[[keep_out]]\naxis = [0, 0, 1]\nhalf_angle_deg = 1.0\n'; done
}
bad too_many_cones "keep_out" many_cones
# Attitudes.
bad initial_in_cone "initial.attitude" edited "$ROT" 'attitude = { rotvec = [0, 0, 0.38] }'
bad desired_in_cone "desired.attitude" edited '[disturbance]' $'[desired]\nattitude = { rotvec = [0, 0, 0.38] }\n[disturbance]'
bad antipodal "initial.attitude" edited "$ROT" 'attitude = { rotvec = [0, 0, 3.141592653589793] }'
bad matrix_not_rotation "initial.attitude.matrix" edited "$ROT" 'attitude = { matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1.1]] }'
bad two_attitude_forms "initial.attitude" edited "$ROT" 'attitude = { rotvec = [0, 0, 1], quaternion = [1, 0, 0, 0] }'
# Gains and settings.
bad p_out_of_range "controller.p" edited 'p = 0.6' 'p = 1.0'
bad q1_not_above_one "controller.q1" edited 'q1 = 1.4' 'q1 = 1.0'
bad alpha_zero "controller.alpha" edited 'alpha = 20.0' 'alpha = 0'
bad lambda_word "controller.lambda" edited 'lambda = "auto"' 'lambda = "big"'
bad lambda_negative "controller.lambda" edited 'lambda = "auto"' 'lambda = -1'
bad psi_max_below_start "controller.psi_max" edited 'psi_max = 10.0' 'psi_max = 0.2'
bad boundary_layer_negative "controller.boundary_layer" edited '[simulation]' $'boundary_layer = -1\n[simulation]'
bad law_unknown "controller.law" edited 'alpha = 20.0' $'alpha = 20.0\nlaw = "pid"'
bad substeps_zero "simulation.substeps" edited 'substeps = 1' 'substeps = 0'
bad substeps_float "simulation.substeps" edited 'substeps = 1' 'substeps = 1.5'
bad duration_not_multiple "simulation.duration" edited 'duration = 1.0' 'duration = 1.005'
bad control_period_zero "simulation.control_period" edited 'control_period = 0.01' 'control_period = 0'
bad settle_tol_zero "simulation.settle_tol_deg" edited 'substeps = 1' $'substeps = 1\nsettle_tol_deg = 0'
bad bound_negative "disturbance.bound" edited 'bound = 0.9' 'bound = -0.1'
bad model_unknown "disturbance.model" edited 'model = "paper"' 'model = "wind"'
bad max_torque_zero "actuator.max_torque" edited 'substeps = 1' $'substeps = 1\n[actuator]\nmax_torque = [10, 0, 10]'
bad strict_overlap "constraints.strict_assumption3" edited 'substeps = 1' \
  $'substeps = 1\n[constraints]\nstrict_assumption3 = true\n[[keep_out]]\naxis = [0.9, 0.43, 0]\nhalf_angle_deg = 5'
# What the flight computer sees (docs/sensing.md): rates the loop cannot run,
# a Sun the tracker cannot find, a delay past the ring.
bad tracker_rate "sensors.star_tracker.rate_hz" edited 'substeps = 1' \
  $'substeps = 1\n[estimator]\ntype = "mekf"\n[sensors.star_tracker]\nrate_hz = 3'
bad gyro_rate "sensors.gyro.rate_hz" edited 'substeps = 1' \
  $'substeps = 1\n[estimator]\ntype = "mekf"\n[sensors.gyro]\nrate_hz = 200'
bad tracker_no_sun "sensors.star_tracker.sun_direction" edited 'substeps = 1' \
  $'substeps = 1\n[estimator]\ntype = "mekf"\n[sensors.star_tracker]\nsun_exclusion_deg = 30'
bad delay_too_long "timing.delay_steps" edited 'substeps = 1' $'substeps = 1\n[timing]\ndelay_steps = 65'
# Reference profiles ([desired] model = "table"): the CSV's own errors name
# the CSV, its line and its column.
profile_case() {  # profile_case NAME KEY CSV-TEXT
  local name=$1 key=$2 f="$tmp/$1.toml"
  printf '%s' "$3" >"$tmp/$name.csv"
  edited '[disturbance]' $'[desired]\nmodel = "table"\nfile = "'"$name"$'.csv"\n[disturbance]' >"$f"
  check_run "$name" "$tmp/$name.csv" "$key" "$f" simulate
  check_run "$name" "$tmp/$name.csv" "$key" "$f" check
}
profile_case profile_missing_column "line 1: missing column 'q_z'" $'t, q_w, q_x, q_y\n0, 1, 0, 0\n'
profile_case profile_time_backwards "line 3: column t = 0: times must increase" $'t, q_w, q_x, q_y, q_z\n0, 1, 0, 0, 0\n0, 1, 0, 0, 0\n'
profile_case profile_not_unit "line 3: columns q_w, q_x, q_y, q_z" $'t, q_w, q_x, q_y, q_z\n0, 1, 0, 0, 0\n1, 2, 0, 0, 0\n'
profile_case profile_not_a_number "line 2: column q_x = 'abc'" $'t, q_w, q_x, q_y, q_z\n0, 1, abc, 0, 0\n'
edited '[disturbance]' $'[desired]\nmodel = "table"\nfile = "no_such.csv"\n[disturbance]' >"$tmp/profile_no_file.toml"
check_run profile_no_file "$tmp/no_such.csv" "cannot open file" "$tmp/profile_no_file.toml" simulate
check_run profile_no_file "$tmp/no_such.csv" "cannot open file" "$tmp/profile_no_file.toml" check
# The sky (docs/sky.md): [epoch], [orbit], body constraints.
EPOCH=$'[epoch]\nutc = "2027-06-01T00:00:00Z"'
AXIS='axis = [0.9276, 0.3736, 0.0]'
bad epoch_malformed "epoch.utc" edited '[initial]' $'[epoch]\nutc = "2027-06-01 00:00:00"\n[initial]'
bad epoch_before_1900 "epoch.utc" edited '[initial]' $'[epoch]\nutc = "1899-12-31T00:00:00Z"\n[initial]'
bad orbit_e_one "orbit.e" edited '[initial]' "$EPOCH"$'\n[orbit]\na_km = 7000.0\ne = 1.0\n[initial]'
bad orbit_perigee_below_surface "orbit.a_km" edited '[initial]' "$EPOCH"$'\n[orbit]\na_km = 7000.0\ne = 0.1\n[initial]'
bad body_with_axis "keep_out.0.body" edited "$AXIS" $'body = "sun"\n'"$AXIS"
bad body_without_epoch "keep_out.0.body" edited "$AXIS" 'body = "sun"'
earth_without_orbit() { edited '[initial]' "$EPOCH"$'\n[initial]' | sed 's/^axis = .*/body = "earth"/'; }
bad earth_without_orbit "keep_out.0.body" earth_without_orbit
bad gravity_keys_with_orbit "disturbance.gravity_gradient.mean_motion" edited 'bound = 0.9' \
  $'bound = 0.9\n[disturbance.gravity_gradient]\nmean_motion = 0.0011\nnadir = [0, 0, -1]\norbit_normal = [0, 1, 0]\n'"$EPOCH"$'\n[orbit]\naltitude_km = 500.0'
# A campaign's dispersed epoch (docs/montecarlo.md): a bad spread, the key
# without [epoch], and a spread that carries a run past the sky's range.
SPREAD=$'[montecarlo]\nepoch_spread_s'
bad epoch_spread_negative "montecarlo.epoch_spread_s" edited '[simulation]' "$EPOCH"$'\n'"$SPREAD"$' = -1.0\n[simulation]'
bad epoch_spread_nan "montecarlo.epoch_spread_s" edited '[simulation]' "$EPOCH"$'\n'"$SPREAD"$' = nan\n[simulation]'
bad epoch_spread_without_epoch "montecarlo.epoch_spread_s" edited '[simulation]' "$SPREAD"$' = 86400.0\n[simulation]'
bad epoch_spread_past_the_sky "montecarlo.epoch_spread_s" edited '[simulation]' \
  $'[epoch]\nutc = "2099-06-01T00:00:00Z"\n'"$SPREAD"$' = 1.0e8\n[simulation]'
# The backup filter on moving cones (docs/safety.md, S10): over a whole orbit
# the Earth's cone (16.5 deg above a 68 deg limb) sweeps every direction but
# a band around +-n, which it clears by 5.4 deg at most: less than the 5 deg
# terminal set and its margins need (5.66 deg).
no_harbour() {
  sed -e 's/^half_angle_deg = 15.0 .*/half_angle_deg = 16.5/' -e 's/^duration = 1200.0 .*/duration = 6000.0/' \
    "$src/scenarios/leo_star_tracker.toml"
  printf '[safety]\nfilter = "cbf"\nbackup_terminal_deg = 5.0\n'
}
bad backup_no_harbour 'safety.filter = "cbf": no safe harbour: the best direction' no_harbour
# Overrides: a bad value (reported against the file) and an unknown key.
valid="$tmp/valid.toml"
check_run set_bad_value "$valid" "controller.p" "$valid" simulate --set controller.p=2
check_run set_bad_value "$valid" "controller.p" "$valid" check --set controller.p=2
check_run set_unknown_key "--set" "controller.alpah" "$valid" simulate --set controller.alpah=5
check_run set_unknown_key "--set" "controller.alpah" "$valid" check --set controller.alpah=5

finish
