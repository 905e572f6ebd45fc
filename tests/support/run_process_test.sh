#!/bin/sh
# Runs one process test (tests/CMakeLists.txt, pvn3d_process_test): the command's output is passed
# through for ctest's regular expressions, and a line below it says when the exit status was not
# the expected one, which the test's FAIL_REGULAR_EXPRESSION catches (ctest ignores exit statuses
# of tests that have a PASS_REGULAR_EXPRESSION).
# Usage: run_process_test.sh <0|nonzero|N> <command> [args...]
expected=$1
shift
"$@" 2>&1
status=$?
case "$expected" in
  nonzero) [ "$status" -ne 0 ] && exit 0 ;;
  *) [ "$status" -eq "$expected" ] && exit 0 ;;
esac
echo "run_process_test: unexpected exit status $status (expected $expected)"
exit 1
