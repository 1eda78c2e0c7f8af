#!/usr/bin/env bash
# ctest's entry for one GoogleTest test, after the whole program ran in one
# process (main.cpp's --results=DIR): prints that test's result and exits
# with it. Without a result (the one-process run was not part of this ctest
# run, or stopped before this test) the test runs alone, in its own process.
# Usage: gtest_result.sh RESULTS_DIR EXECUTABLE GTEST_ARGS...
# (GoogleTest's gtest_discover_tests calls it as the executable's launcher:
# its listing, --gtest_list_tests, goes straight to the executable.)
#   gtest_result.sh --one-process RESULTS_DIR EXECUTABLE GTEST_ARGS...
# runs the whole program once, writing the results, and exits 0 whatever
# they are: each test's entry then passes or fails by its own name, and one
# that has no result (the program stopped first) runs alone.
set -u
if [ "$1" = --one-process ]; then
  results=$2
  shift 2
  "$@" --results="$results"
  status=$?
  [ "$status" -ne 0 ] && echo "the one-process run exited $status: each test's own entry says which failed"
  exit 0
fi
results=$1
shift
name=
for arg in "$@"; do
  case "$arg" in --gtest_filter=*) name=${arg#--gtest_filter=} ;; esac
done
file="$results/${name//\//%}"
# A result older than the executable is an earlier build's: not read.
if [ -n "$name" ] && [ -f "$file" ] && [ "$file" -nt "$1" ]; then
  status=$(head -n 1 "$file")
  tail -n +2 "$file"
  case "$status" in
  passed) echo "[       OK ] $name (in the one-process run)"; exit 0 ;;
  skipped) echo "[  SKIPPED ] $name (in the one-process run)"; exit 0 ;;
  *) echo "[  FAILED  ] $name (in the one-process run)"; exit 1 ;;
  esac
fi
[ -n "$name" ] && echo "no result of the one-process run for $name: running it alone"
exec "$@"
