#!/usr/bin/env bash
# End-to-end checks of `chaostrack sweep`: outputs, kill -9 and resume, a
# foreign results file, shards and merge, a failing case, MPI when built in.
# Usage: cli_sweep_test.sh path/to/chaostrack
set -u
bin=$(realpath "$1")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# A results file without its timing fields, sorted: what must not depend on how it ran.
identity() { sed -E 's/"seconds":[^,]*,//; s/,"step_us":[^,}]*//' "$1" | sort; }

cat >"$work/turn.yaml" <<'YAML'
name: turn
source:
  type: uav3dof
  maneuvers:
    - {maneuver: level, duration: 4}
    - {maneuver: turn, duration: 8, bank: 30}
sampling: {interval: 0.2}
metrics: {warmup: 20}
YAML
cat >"$work/broken.yaml" <<'YAML'
name: broken
source:
  type: uav3dof
  maneuvers: [{maneuver: level, duration: 10}]
  integrator: {method: rk4, step: 0.07}
sampling: {interval: 0.2}
YAML
sweep() { # NAME SCENARIOS PREDICTORS
  printf 'experiment: sweep\nname: %s\nscenarios: %s\ngrid: {sigma: [0, 1], dropout: [0, 0.1]}\nseeds: {from: 1, count: 4}\npredictors:\n%s\n' \
    "$1" "$2" "$3" >"$work/$1.yaml"
}
sweep quick '[turn.yaml]' '  - {type: cv-kalman, measurement_noise: sigma}
  - {type: imm, measurement_noise: sigma}
  - {type: persistence}'
sweep slow '[turn.yaml]' '  - {type: lstm, tau: 3, m: 2}
  - {type: cv-kalman, measurement_noise: sigma}'
sweep failing '[turn.yaml, broken.yaml]' '  - {type: cv-kalman, measurement_noise: sigma}'

# A whole sweep: results, summary and plots.
"$bin" sweep "$work/quick.yaml" --out "$work/ref" --threads 2 >"$work/out" 2>"$work/err" ||
  fail "sweep failed: $(cat "$work/err")"
[ "$(wc -l <"$work/ref/results.jsonl")" -eq 49 ] || fail "results.jsonl is not header + 48 cases"
for f in summary.md summary.csv turn-dropout-0-rmse.png turn-dropout-0.1-max.png; do
  [ -s "$work/ref/$f" ] || fail "sweep did not write $f"
done
grep -q '| imm | ' "$work/out" || fail "no summary table printed"
grep -q 'cases/s' "$work/err" || fail "no progress lines"

# Killed with kill -9 and rerun: nothing lost, nothing twice.
"$bin" sweep "$work/slow.yaml" --out "$work/slowref" --threads 2 >/dev/null 2>&1 || fail "slow sweep failed"
# One thread: the 16 LSTM cases alone take seconds, so the kill lands mid-sweep;
# a sweep that finished first, or a kill that did not happen, fails the test.
"$bin" sweep "$work/slow.yaml" --out "$work/killed" --threads 1 --no-plots >/dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do
  [ -f "$work/killed/results.jsonl" ] && [ "$(wc -l <"$work/killed/results.jsonl")" -ge 4 ] && break
  sleep 0.02
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
status=$?
lines=$(wc -l <"$work/killed/results.jsonl")
if [ "$status" -eq 137 ] && [ "$lines" -lt 33 ]; then
  echo "killed with $((lines - 1)) of 32 cases written"
else
  fail "the kill did not land mid-sweep (exit $status, $lines lines)"
fi
"$bin" sweep "$work/slow.yaml" --out "$work/killed" --threads 2 >/dev/null 2>"$work/err" ||
  fail "resume failed: $(cat "$work/err")"
[ "$(wc -l <"$work/killed/results.jsonl")" -eq 33 ] || fail "resumed results are not header + 32 cases"
[ "$(grep -o '"case":[0-9]*' "$work/killed/results.jsonl" | sort | uniq -d | wc -l)" -eq 0 ] ||
  fail "a case appears twice after resume"
[ "$(identity "$work/killed/results.jsonl")" = "$(identity "$work/slowref/results.jsonl")" ] ||
  fail "resumed results differ from an uninterrupted run"

# A foreign results file is refused and left as it was.
mkdir -p "$work/foreign"
printf 't,x\n1,2\n' >"$work/foreign/results.jsonl"
"$bin" sweep "$work/quick.yaml" --out "$work/foreign" >/dev/null 2>"$work/err"
[ $? -eq 2 ] && grep -q 'refusing to touch it' "$work/err" || fail "foreign file: $(cat "$work/err")"
[ "$(cat "$work/foreign/results.jsonl")" = "$(printf 't,x\n1,2')" ] || fail "foreign file was changed"
"$bin" sweep "$work/slow.yaml" --out "$work/ref" >/dev/null 2>"$work/err"
[ $? -eq 2 ] && grep -q 'written by another sweep' "$work/err" || fail "other sweep's file: $(cat "$work/err")"

# Shards, then merge: the same results as one run.
for i in 0 1 2; do
  "$bin" sweep "$work/quick.yaml" --out "$work/sharded" --shard "$i/3" >/dev/null 2>"$work/err" ||
    fail "shard $i/3 failed: $(cat "$work/err")"
done
"$bin" sweep merge "$work/quick.yaml" --out "$work/sharded" >"$work/out" 2>"$work/err" ||
  fail "merge failed: $(cat "$work/err")"
grep -q 'merged 3 shard file(s): 48 of 48 cases' "$work/out" || fail "merge report: $(cat "$work/out")"
[ "$(identity "$work/sharded/results.jsonl")" = "$(identity "$work/ref/results.jsonl")" ] ||
  fail "merged shards differ from one run"

# A failing case is recorded, the others run, the exit code says so.
"$bin" sweep "$work/failing.yaml" --out "$work/failing" --no-plots >/dev/null 2>"$work/err"
[ $? -eq 1 ] && grep -q '16 case(s) failed' "$work/err" || fail "failing sweep: $(cat "$work/err")"
[ "$(grep -c '"status":"failed"' "$work/failing/results.jsonl")" -eq 16 ] &&
  [ "$(grep -c '"status":"ok"' "$work/failing/results.jsonl")" -eq 16 ] &&
  grep -q '"error":"RK4 step 0.07 must divide' "$work/failing/results.jsonl" ||
  fail "failed cases not recorded with their message"

# Bad arguments.
for args in "--shard 3/2" "--shard x" "--threads 0" "--limit 0"; do
  # shellcheck disable=SC2086
  "$bin" sweep "$work/quick.yaml" $args >/dev/null 2>"$work/err"
  [ $? -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] || fail "sweep $args: $(cat "$work/err")"
done

# MPI: two local ranks, one shard each, merged by rank 0.
if "$bin" sweep --help | grep -q mpirun && command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" # OpenMPI's own allocations at exit
  mpirun -n 2 --oversubscribe "$bin" sweep "$work/quick.yaml" --out "$work/mpi" --no-plots \
    >"$work/out" 2>"$work/err" || fail "mpirun -n 2 failed: $(cat "$work/err")"
  [ -s "$work/mpi/results.shard-0-of-2.jsonl" ] && [ -s "$work/mpi/results.shard-1-of-2.jsonl" ] ||
    fail "MPI ranks did not write one shard each"
  [ "$(identity "$work/mpi/results.jsonl")" = "$(identity "$work/ref/results.jsonl")" ] ||
    fail "MPI results differ from one run"
  echo "MPI checked with 2 ranks"
else
  echo "note: built without MPI (or no mpirun): MPI mode not checked"
fi

if [ "$failures" -ne 0 ]; then
  echo "$failures sweep check(s) failed"
  exit 1
fi
echo "all sweep checks passed"
