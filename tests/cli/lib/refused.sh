# Sourced by the CLI test scripts after lib/record.sh, with $bin (the
# keepout binary) and $tmp (a scratch directory) set.
# refused NAME KEY OUT CMD...: runs `keepout CMD...` (a 10 s guard against
# a hang) and checks the contract; OUT is the path that must not appear.
# The guard only tells a hang (the run these inputs used to start) from a
# refusal; it is not a speed claim (speed is measured in bench/). A refusal
# takes milliseconds in the Release build and 1.3 s at most in the
# sanitizers' build on a loaded machine (reading 16 MiB of /dev/zero).
refused() {
  local name=$1 key=$2 out=$3
  shift 3
  local err="$tmp/stderr" rc lines
  timeout 10 "$bin" "$@" >/dev/null 2>"$err"
  rc=$?
  lines=$(awk 'END { print NR }' "$err")
  if [ "$rc" -ne 2 ]; then
    record "$name" fail "exit code $rc, expected 2 (124 is the 10 s guard: a hang); stderr: $(head -c 300 "$err")"
  elif [ "$lines" -ne 1 ]; then
    record "$name" fail "stderr has $lines lines, expected 1: $(head -c 300 "$err")"
  elif ! grep -qF -- "$key" "$err"; then
    record "$name" fail "stderr does not name '$key': $(cat "$err")"
  elif [ -n "$out" ] && [ -e "$out" ]; then
    record "$name" fail "$out was written"
  else
    record "$name" ok ""
  fi
}

