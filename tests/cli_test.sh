#!/usr/bin/env bash
# End-to-end checks of `chaostrack simulate`: outputs, exit codes and one-line
# error messages. Usage: cli_test.sh path/to/chaostrack
set -u
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

# expect CODE PATTERN ARGS...: exit code CODE; on failure exactly one stderr
# line matching PATTERN; never a NaN or a partial file in the output.
expect() {
  local code=$1 pattern=$2
  shift 2
  local out="$work/out$RANDOM"
  "$bin" simulate --out "$out" "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  local lines
  lines=$(wc -l <"$work/stderr")
  if [ "$got" -ne "$code" ]; then
    echo "FAIL: simulate $* exited $got, expected $code; stderr: $(cat "$work/stderr")"
    failures=$((failures + 1))
    return
  fi
  if [ "$code" -ne 0 ]; then
    if [ "$lines" -ne 1 ] || ! grep -q -E -- "$pattern" "$work/stderr"; then
      echo "FAIL: simulate $*: expected one line matching '$pattern', got: $(cat "$work/stderr")"
      failures=$((failures + 1))
    fi
  fi
  if [ -d "$out" ]; then
    if ls "$out" | grep -q partial; then
      echo "FAIL: simulate $* left a partial file"; failures=$((failures + 1))
    fi
    if grep -q -i -E 'nan|inf' "$out"/*.csv 2>/dev/null; then
      echo "FAIL: simulate $* wrote NaN or Inf"; failures=$((failures + 1))
    fi
  fi
  last_out=$out
}

expect 0 '' # the built-in default: the paper's cases
for f in paper_uav_truth paper_uav_measurements paper_lorenz_truth paper_lorenz_measurements; do
  [ -s "$last_out/$f.csv" ] || { echo "FAIL: default run did not write $f.csv"; failures=$((failures + 1)); }
done
[ "$(wc -l <"$last_out/paper_uav_truth.csv")" -eq 301 ] || { echo "FAIL: UAV truth is not 300 samples"; failures=$((failures + 1)); }
[ "$(wc -l <"$last_out/paper_lorenz_truth.csv")" -eq 701 ] || { echo "FAIL: Lorenz truth is not 700 samples"; failures=$((failures + 1)); }
head -1 "$last_out/paper_uav_truth.csv" | grep -qx 't,x,y,z,v,theta,psi,F,T,phi' || { echo "FAIL: UAV header"; failures=$((failures + 1)); }

expect 0 '' --model lorenz --integrator cvode-adams --rtol 1e-6 --noise-sigma 0.5 \
  --dropout-prob 0.1 --dropout-burst 2 --seed 5
grep -q ',,,,0$' "$last_out/lorenz_measurements.csv" || { echo "FAIL: no dropouts written"; failures=$((failures + 1)); }
expect 0 '' --model uav3dof --schedule 'level:5; turn:10,bank=30; climb:5,gamma=8' --name s \
  --noise-sigma 1,1,2 --outlier-rate 0.05 --outlier-scale 10 --bias 0,0,1 --quantization 0.1
[ "$(wc -l <"$last_out/s_truth.csv")" -eq 102 ] || { echo "FAIL: scheduled UAV is not 101 samples"; failures=$((failures + 1)); }
# A turn by heading change: 2 pi v / (g tan 35 deg) = 27.45 s at 30 m/s, so the
# flight ends at sample 138, t = 27.6 s (at 27.4 s it is short of 360 degrees).
expect 0 '' --model uav3dof --schedule 'turn,bank=35,heading_change=360' --name circle \
  --initial 0,0,1000,30,0,0
[ "$(wc -l <"$last_out/circle_truth.csv")" -eq 140 ] || { echo "FAIL: the 360-degree turn is not 139 samples"; failures=$((failures + 1)); }
# A waypoint 300 m ahead at 30 m/s with a 10 m capture radius: reached at the
# first sample past x = 290 m, t = 9.8 s (x = 294); a climb of 200 m over
# the 306 m left (33.2 deg) is steeper than max_gamma 15: a warning, exit 0.
expect 0 '' --model uav3dof --schedule 'waypoints,to=300/0/1000,to=600/0/1200' --name wp
grep -q '^waypoint 1 of maneuver 1 at (300, 0, 1000) m: reached at t = 9.8 s' "$work/stdout" || { echo "FAIL: waypoint 1 line: $(cat "$work/stdout")"; failures=$((failures + 1)); }
grep -q 'warning: .*waypoint 2 at (600, 0, 1200) m missed: .*flight-path angle of 33.2 deg, max_gamma is 15 deg' "$work/stderr" || { echo "FAIL: waypoint 2 warning: $(cat "$work/stderr")"; failures=$((failures + 1)); }
expect 2 "waypoint 1 needs z|expected to=x/y/z" --model uav3dof --schedule 'waypoints,to=300/0'

"$bin" simulate --help >/dev/null || { echo "FAIL: --help"; failures=$((failures + 1)); }

expect 2 'speed v = -5 m/s is not positive' --model uav3dof --initial 0,0,1000,-5,0,0
expect 2 'reaches \+-90 deg' --model uav3dof --initial 0,0,1000,30,90,0
expect 2 'not a finite number' --model uav3dof --initial 0,0,nan,30,0,0
expect 2 "segment 1 'level:-3': duration must be positive" --model uav3dof --schedule 'level:-3'
expect 2 'Lorenz sigma must be positive and finite, got nan' --model lorenz --lorenz-sigma nan
expect 2 'expected 3 comma-separated numbers' --model lorenz --noise-sigma 1,2
expect 2 "unknown integrator 'foo'" --model lorenz --integrator foo
expect 2 'unrecognised option' --bogus
expect 2 'dropout probability must be in' --model lorenz --dropout-prob 1.5
expect 1 'speed v = .* is not positive at t = ' --model uav3dof --schedule 'raw:20,F=-1,T=1,phi=0'
[ -e "$last_out/uav3dof_truth.csv" ] && { echo "FAIL: a failed simulation wrote output"; failures=$((failures + 1)); }
expect 1 'Lorenz state .* is not finite at t = ' --model lorenz --lorenz-r 1e6 --integrator rk4 \
  --interval 0.5 --duration 100
"$bin" simulate --out /proc/forbidden/x >/dev/null 2>"$work/stderr"
[ $? -eq 1 ] && [ "$(wc -l <"$work/stderr")" -eq 1 ] && grep -q 'cannot create output directory' "$work/stderr" ||
  { echo "FAIL: unwritable --out: $(cat "$work/stderr")"; failures=$((failures + 1)); }

if [ "$failures" -ne 0 ]; then
  echo "$failures CLI check(s) failed"
  exit 1
fi
echo "all CLI checks passed"
