#!/usr/bin/env bash
# Runs chaostrack on two noisy shipped scenarios (one with dropouts and
# outliers) and checks every filter's predictions and metrics against the
# independent NumPy reference (filters_reference.py).
# Usage: run_reference.sh path/to/chaostrack path/to/scenarios/shipped PYTHON
set -u
bin=$(realpath "$1")
shipped=$(realpath "$2")
python=$3
here=$(dirname "$(realpath "$0")")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The filters' measurement noise set to 2.5 m (the sensor's is 1 m): a noise
# of 1 would hide a variance written where a standard deviation belongs.
for s in turn-30-noisy speed-changes-noisy; do
  sed -E 's/measurement_noise: [0-9.]+/measurement_noise: 2.5/' "$shipped/$s.yaml" >"$work/$s.yaml"
  grep -q 'measurement_noise: 2.5' "$work/$s.yaml" || { echo "FAIL: $s has no measurement_noise"; exit 1; }
  "$bin" run "$work/$s.yaml" --out "$work/$s" --samples 150 --no-expect --no-plots --no-video >/dev/null ||
    { echo "FAIL: chaostrack run $s"; exit 1; }
done
"$python" "$here/filters_reference.py" "$work/turn-30-noisy" "$work/speed-changes-noisy"
