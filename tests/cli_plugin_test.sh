#!/usr/bin/env bash
# chaostrack with a run-time plugin: the example's scenario run with --plugin,
# its type listed and documented, a sweep of it, and the exit codes of a run
# without the plugin and with a plugin that does not exist.
# Usage: cli_plugin_test.sh path/to/chaostrack path/to/line_fit.so path/to/line-fit.yaml
set -u
bin=$(realpath "$1")
plugin=$(realpath "$2")
scenario=$(realpath "$3")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$bin" run "$scenario" --plugin "$plugin" --out "$work/run" --no-plots >"$work/log" 2>&1 ||
  fail "the example's scenario with --plugin: exit $? ($(tail -2 "$work/log"))"
grep -q '"type": *"line-fit"' "$work/run/metrics.json" || fail "metrics.json has no line-fit"
"$bin" run --list-predictors --plugin "$plugin" | grep -q '^line-fit ' ||
  fail "--list-predictors does not list the plugin's type"
"$bin" predictors line-fit --plugin "$plugin" | grep -q '| `samples`' ||
  fail "predictors line-fit does not document its parameter"

"$bin" run "$scenario" --out "$work/none" >"$work/out" 2>"$work/err"
status=$?
[ "$status" = 2 ] || fail "without the plugin: exit $status, expected 2"
grep -q "unknown predictor type 'line-fit'" "$work/err" || fail "without the plugin: $(cat "$work/err")"

"$bin" run "$scenario" --plugin "$work/missing.so" >"$work/out" 2>"$work/err"
status=$?
[ "$status" = 2 ] || fail "a missing plugin: exit $status, expected 2"
[ "$(cat "$work/err")" = "chaostrack run: plugin $work/missing.so: no such file" ] ||
  fail "a missing plugin: '$(cat "$work/err")'"
[ ! -e "$work/none" ] || fail "a refused run wrote output"

cat >"$work/sweep.yaml" <<YAML
experiment: sweep
name: line-fit-noise
scenarios: ["$scenario"]
predictors: [{type: line-fit, samples: 8}]
grid: {sigma: [0, 2]}
seeds: [1, 2]
YAML
"$bin" sweep "$work/sweep.yaml" --plugin "$plugin" --out "$work/sweep" --no-plots >"$work/log" 2>&1 ||
  fail "a sweep with --plugin: exit $? ($(tail -2 "$work/log"))"
[ "$(grep -c '"status":"ok"' "$work/sweep/results.jsonl" 2>/dev/null)" = 4 ] ||
  fail "the sweep did not run its 4 cases"

if [ "$failures" -eq 0 ]; then echo "cli plugin: all checks passed"; fi
exit "$failures"
