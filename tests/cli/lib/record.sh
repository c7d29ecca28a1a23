# Sourced by the CLI test scripts: PASS/FAIL lines and the closing count.
#   record NAME ok|fail DETAIL   counts one case and prints its line
#   finish                       prints the count; its status is the script's
passed=0
failed=0

record() {
  if [ "$2" = ok ]; then
    passed=$((passed + 1))
    echo "PASS $1"
  else
    failed=$((failed + 1))
    echo "FAIL $1: $3"
  fi
}

finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
