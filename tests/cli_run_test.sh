#!/usr/bin/env bash
# End-to-end checks of `chaostrack run`: outputs, exit codes, one-line errors.
# Usage: cli_run_test.sh path/to/chaostrack path/to/scenarios/shipped
set -u
bin=$(realpath "$1")
shipped=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect CODE PATTERN ARGS...: exit code, and for failures one stderr line matching PATTERN.
expect() {
  local code=$1 pattern=$2
  shift 2
  "$bin" run "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  [ "$got" -eq "$code" ] || { fail "run $* exited $got, expected $code: $(cat "$work/stderr")"; return; }
  if [ "$code" -ne 0 ]; then
    [ "$(wc -l <"$work/stderr")" -eq 1 ] && grep -q -E -- "$pattern" "$work/stderr" ||
      fail "run $*: expected one line matching '$pattern', got: $(cat "$work/stderr")"
  fi
}

expect 0 '' "$shipped/turn-30-noisy.yaml" --out "$work/one" --samples 80 --no-expect --video-size 320x240
for f in metrics.json metrics.csv trajectory.csv trajectory_columns.csv trajectory.png errors.png \
  block_mae.png step_time.png video.mp4; do
  [ -s "$work/one/$f" ] || fail "run did not write $f"
done
for key in '"schema": "chaostrack.metrics/2"' '"scenario": "turn-30-noisy"' '"rmse_3d"' \
  '"max_error_3d"' '"step_time_us"' '"median"' '"p95"' '"mse"' '"mape"' '"r2"' '"name": "ca-kalman"'; do
  grep -q -- "$key" "$work/one/metrics.json" || fail "metrics.json lacks $key"
done
[ "$(wc -l <"$work/one/trajectory.csv")" -eq 81 ] || fail "trajectory.csv is not 80 samples"
[ "$(wc -l <"$work/one/metrics.csv")" -eq 13 ] || fail "metrics.csv is not 4 predictors x 3 horizons"
grep -q -i -E 'nan|inf' "$work/one"/*.csv "$work/one/metrics.json" && fail "NaN or Inf in the outputs"
grep -q 'ca-kalman' "$work/stdout" || fail "no table printed"
grep -q '"parameters": {' "$work/one/metrics.json" && grep -q '"process_noise": 3' "$work/one/metrics.json" ||
  fail "metrics.json lacks the parameters in force"
grep -q '"updates": \[' "$work/one/metrics.json" || fail "metrics.json lacks the counters"

# scenario.resolved.yaml repeats the run bit for bit, with no options at all.
[ -s "$work/one/scenario.resolved.yaml" ] || fail "run did not write scenario.resolved.yaml"
expect 0 '' "$work/one/scenario.resolved.yaml" --out "$work/resolved" --no-plots --no-video
cmp -s "$work/one/trajectory.csv" "$work/resolved/trajectory.csv" ||
  fail "the resolved scenario did not repeat the run's predictions"
cmp -s "$work/one/scenario.resolved.yaml" "$work/resolved/scenario.resolved.yaml" ||
  fail "the resolved scenario does not resolve to itself"

# chaostrack predictors lists every type and prints a type's declared parameters.
"$bin" predictors | grep -q '^otp-ssct ' || fail "predictors does not list otp-ssct"
"$bin" predictors imm | grep -q '| `stay_probability` | number | 0.95 | (0, 1) |' ||
  fail "predictors imm does not show stay_probability"
"$bin" predictors nope 2>"$work/stderr" >/dev/null
[ $? -eq 2 ] && grep -q "unknown predictor type 'nope'" "$work/stderr" || fail "predictors nope: $(cat "$work/stderr")"

# --seed changes the noise, not the flight; the same seed repeats bit for bit.
expect 0 '' "$shipped/turn-30-noisy.yaml" --out "$work/two" --samples 80 --no-expect
cmp -s "$work/one/trajectory.csv" "$work/two/trajectory.csv" || fail "same seed, different trajectory.csv"
expect 0 '' "$shipped/turn-30-noisy.yaml" --out "$work/three" --samples 80 --no-expect --seed 7
cmp -s "$work/one/trajectory.csv" "$work/three/trajectory.csv" && fail "--seed did not change the noise"
[ "$(cut -d, -f1-5 "$work/one/trajectory.csv")" = "$(cut -d, -f1-5 "$work/three/trajectory.csv")" ] ||
  fail "--seed changed the truth"

# The default suite (shortened), each scenario in its folder, with a summary.
n=$(ls "$shipped"/*.yaml | wc -l)
# (CI produces every shipped scenario's plots and video this way.)
(cd "$work" && "$bin" run --samples 240 --no-expect --video-size 320x240 --video-codec mp4v >suite.out 2>suite.err) ||
  fail "suite run failed: $(cat "$work/suite.err")"
[ "$(ls "$work"/results/*/video.mp4 | wc -l)" -eq "$n" ] || fail "not every scenario has a video"
[ "$(ls "$work"/results/*/trajectory.png | wc -l)" -eq "$n" ] || fail "not every scenario has plots"
[ "$(ls -d "$work"/results/*/ | wc -l)" -eq "$n" ] || fail "suite did not write $n folders"
rows=1
for m in "$work"/results/*/metrics.csv; do rows=$((rows + $(wc -l <"$m") - 1)); done
[ "$(wc -l <"$work/results/summary.csv")" -eq "$rows" ] || fail "summary.csv is not every scenario's rows"
find "$work" -name '*.partial-*' | grep -q . && fail "a partial file was left behind"

# Bad input: exit 2, one line naming file:line:column.
printf 'name: t\nsamplng: 1\nsource: {type: lorenz}\n' >"$work/typo.yaml"
expect 2 "typo.yaml:2:1: unknown key 'samplng' in the scenario \(did you mean 'sampling'\?\)" "$work/typo.yaml"
printf 'name: t\nsource: {type: lorenz, sigma: -1}\n' >"$work/range.yaml"
expect 2 'range.yaml:2:31: sigma = -1 is out of range' "$work/range.yaml"
expect 2 'nothere.yaml: cannot open the scenario file' "$work/nothere.yaml"
printf 't,x,y,z\n0,0,0,0\n0.2,1,nan,0\n' >"$work/bad.csv"
printf 'name: t\nsource: {type: csv, file: bad.csv}\n' >"$work/csv.yaml"
expect 2 'bad.csv:3:7: y is nan, not a finite number' "$work/csv.yaml" --out "$work/csvout"
[ -e "$work/csvout/metrics.json" ] && fail "a failed run wrote metrics"
expect 2 'unrecognised option' --bogus
expect 2 "unrecognised option '--no-vido' \(did you mean '--no-video'\?\)" --no-vido
expect 2 'samples must be >= 2' "$shipped/turn-30.yaml" --samples 1
expect 2 'video-size must be WIDTHxHEIGHT' "$shipped/turn-30.yaml" --video-size 12x
expect 2 'video size 322x100 must be even' "$shipped/turn-30.yaml" --video-size 322x100
expect 2 "video preset must be one of ultrafast, .*, got 'fast4'" "$shipped/turn-30.yaml" --video-preset fast4
expect 2 'video crf must be in \[0, 51\], got 60' "$shipped/turn-30.yaml" --video-crf 60
expect 0 '' "$shipped/turn-30.yaml" --out "$work/novideo" --samples 40 --no-expect --no-video --no-plots
[ -e "$work/novideo/video.mp4" ] || [ -e "$work/novideo/errors.png" ] && fail "--no-video/--no-plots still wrote them"
# A video that cannot be finished still leaves the metrics, and says so.
mkdir -p "$work/vfail/video.mp4/blocker"
expect 1 'video failed \(metrics were written\): video: cannot rename' "$shipped/turn-30.yaml" \
  --out "$work/vfail" --samples 40 --no-expect --video-size 320x240
[ -s "$work/vfail/metrics.json" ] && [ -s "$work/vfail/errors.png" ] || fail "a failed video lost the metrics"
ls "$work/vfail" | grep -q partial && fail "a failed video left a partial file"
expect 1 'cannot create output directory' "$shipped/turn-30.yaml" --out /proc/forbidden --samples 30

# The identification experiment (Table 1), shortened.
"$bin" experiment identification --runs 2 --out "$work/ident" >"$work/ident.out" 2>&1 ||
  fail "experiment identification failed: $(cat "$work/ident.out")"
[ "$(wc -l <"$work/ident/table1.csv")" -eq 20 ] || fail "table1.csv is not 19 kernels"
grep -q '^wls,' "$work/ident/summary.csv" || fail "summary.csv has no wls row"
grep -q 'h3(2,2,2)' "$work/ident.out" || fail "no Table 1 printed"
printf 'experiment: identification\nkernels: [1, 2]\n' >"$work/ident.yaml"
"$bin" experiment identification "$work/ident.yaml" >/dev/null 2>"$work/stderr"
[ $? -eq 2 ] && grep -q 'ident.yaml:2:10: 2 kernels given' "$work/stderr" ||
  fail "bad experiment file: $(cat "$work/stderr")"
"$bin" experiment lottery >/dev/null 2>"$work/stderr"
[ $? -eq 2 ] || fail "unknown experiment accepted"

# A comparison experiment (the format of Tables 3 and 4), two runs.
cat >"$work/cmp.yaml" <<EOF
experiment: comparison
name: cmp
scenario: $shipped/paper-uav.yaml
runs: 2
predictors:
  - {type: krls, label: ours, tau: [5, 6, 6], m: 2}
  - {type: imm, measurement_noise: 0.01}
paper:
  ours: {x: {rmse: 0.5934}, max_3d: 1.34}
EOF
"$bin" experiment comparison "$work/cmp.yaml" --out "$work/cmp" --jobs 2 >"$work/cmp.out" 2>&1 ||
  fail "experiment comparison failed: $(cat "$work/cmp.out")"
for f in table.md table.csv summary.csv; do [ -s "$work/cmp/$f" ] || fail "comparison did not write $f"; done
grep -q '| x | ours | .* | 0.5934 |' "$work/cmp.out" || fail "no table beside the paper printed"
[ "$(wc -l <"$work/cmp/table.csv")" -eq 7 ] || fail "table.csv is not 2 predictors x 3 axes"
"$bin" experiment comparison >/dev/null 2>"$work/stderr"
[ $? -eq 2 ] && grep -q 'needs an experiment FILE' "$work/stderr" || fail "comparison without a file"
printf 'experiment: comparison\nscenario: %s/paper-uav.yaml\nrunz: 2\n' "$shipped" >"$work/bad.yaml"
"$bin" experiment comparison "$work/bad.yaml" >/dev/null 2>"$work/stderr"
[ $? -eq 2 ] && grep -q "bad.yaml:3:1: unknown key 'runz'" "$work/stderr" ||
  fail "bad comparison file: $(cat "$work/stderr")"

# A predictor that scores nothing fails the run (exit 1), its outputs written;
# allow_unscored: true lets it pass.
cat >"$work/unscored.yaml" <<EOF
name: unscored
source: {type: kinematic, model: cv}
sampling: {interval: 0.2, samples: 30}
predictors: [{type: cv-kalman}]
metrics: {warmup: 100}
outputs: {plots: false, video: false}
EOF
expect 1 'unscored: cv-kalman scored none of the 30 samples: .*warmup 100' "$work/unscored.yaml" \
  --out "$work/unscored"
[ -s "$work/unscored/metrics.json" ] && grep -q '"unscored": "cv-kalman scored none' \
  "$work/unscored/metrics.json" || fail "an unscored run's metrics.json does not say why"
echo "allow_unscored: true" >>"$work/unscored.yaml"
expect 0 '' "$work/unscored.yaml" --out "$work/unscored"

if [ "$failures" -ne 0 ]; then
  echo "$failures run check(s) failed"
  exit 1
fi
echo "all run checks passed"
