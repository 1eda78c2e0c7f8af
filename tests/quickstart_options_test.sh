#!/usr/bin/env bash
# The two Quick start commands must not depend on each other's CMake cache
# (`./quickstart run` then `./quickstart test` once found no tests and
# passed). Checked on the script's text, without building:
# - every cmake configure line (`build DIR ...`) sets CMAKE_BUILD_TYPE and
#   CHAOSTRACK_BUILD_TESTS explicitly;
# - for a folder configured by both commands, each sets every variable the
#   other sets, so neither inherits the other's value;
# - the test command configures tests ON, and every ctest call has
#   --no-tests=error (a step that finds no tests fails).
# Usage: quickstart_options_test.sh path/to/quickstart
set -u
script=$1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# The body of one case branch ("run)" or "test)") up to its ";;".
branch() { awk -v b="$1)" '$1 == b {on = 1; next} on && $1 == ";;" {exit} on' "$script"; }
# A branch's lines, continuations joined and the `timed STAGE` prefix dropped.
commands() {
  branch "$1" | sed -e ':a' -e '/\\$/N; s/\\\n//; ta' | sed -E 's/^(\s*)timed ("[^"]*"|\S+) /\1/'
}
# "DIR VAR VAR ..." for each `build DIR -DVAR=...` line of a branch.
configures() {
  commands "$1" | grep -E '^\s*build ' |
    while read -r _ dir rest; do
      vars=$(grep -o -E -- '-D[A-Z_]+' <<<"$rest" | sed 's/^-D//' | sort -u | tr '\n' ' ')
      echo "$dir $vars"
    done
}

for b in run test; do
  [ -n "$(configures $b)" ] || fail "$b: no build line found"
  while read -r dir vars; do
    for need in CMAKE_BUILD_TYPE CHAOSTRACK_BUILD_TESTS; do
      grep -qw "$need" <<<"$vars" || fail "$b: $dir is configured without $need"
    done
  done < <(configures $b)
done
while read -r dir vars; do
  other=$(configures test | awk -v d="$dir" '$1 == d' | cut -d' ' -f2-)
  [ -n "$other" ] || continue
  for v in $vars; do
    grep -qw "$v" <<<"$other" || fail "test: $dir does not set $v, which run sets (its cache would carry over)"
  done
  for v in $other; do
    grep -qw "$v" <<<"$vars" || fail "run: $dir does not set $v, which test sets (its cache would carry over)"
  done
done < <(configures run)
commands test | grep -E '^\s*build build/release ' |
  grep -q -- '-DCHAOSTRACK_BUILD_TESTS=ON' || fail "test: build/release is not configured with tests ON"
while read -r line; do
  grep -q -- '--no-tests=error' <<<"$line" || fail "a ctest call without --no-tests=error: $line"
done < <(sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$script" | grep -E '(^|\s)ctest ')
[ "$failures" -eq 0 ] && echo "quickstart options: all checks passed"
[ "$failures" -eq 0 ]
