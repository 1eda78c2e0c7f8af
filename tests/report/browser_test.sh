#!/usr/bin/env bash
# A run's report.html and a suite's index.html in headless Chromium: no
# console errors, the H.264 video reaches loadedmetadata with its duration,
# images decode, links resolve, the page is not blank.
# Usage: browser_test.sh path/to/chaostrack path/to/python3 path/to/check_in_browser.py SHIPPED
set -u
bin=$(realpath "$1")
python=$2
check=$(realpath "$3")
shipped=$(realpath "$4")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
for tool in /usr/bin/chromium /usr/bin/chromedriver; do
  [ -x $tool ] || { echo "FAIL: $tool is missing (./quickstart installs chromium and chromium-driver)"; exit 1; }
done
# 60 samples at 30 frames/s: a 2 s video.
"$bin" run "$shipped/turn-60-noisy.yaml" "$shipped/straight-level.yaml" --out suite --samples 60 \
  --video-size 640x360 --video-codec avc1 >/dev/null || { echo "FAIL: the run failed"; exit 1; }
HOME=$work "$python" "$check" suite/turn-60-noisy/report.html --video-seconds 2.0 \
  suite/index.html
