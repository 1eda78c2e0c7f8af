#!/usr/bin/env bash
# Runs, in order and as written, every shell block of README.md preceded by
# `<!-- ci: run -->`, in a scratch checkout: the source tree's folders linked
# in, build/release linking to this build, `chaostrack` on PATH as after
# ./quickstart run. Whatever the blocks write stays in the scratch folder.
# Usage: readme_snippets_test.sh SOURCE_DIR BUILD_DIR
set -u
source=$(realpath "$1")
build=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# examples/ is copied: its scenarios reach ../../build, which must be this one.
for entry in "$source"/*; do
  name=$(basename "$entry")
  case "$name" in
  build) ;;
  examples) cp -r "$entry" "$work/$name" ;;
  *) ln -s "$entry" "$work/$name" ;;
  esac
done
mkdir -p "$work/build" "$work/bin"
ln -s "$build" "$work/build/release"
ln -s "$build/tools/chaostrack" "$work/bin/chaostrack"
export PATH="$work/bin:$PATH"

# The blocks, one file each: the ```sh fence after each marker, up to its close.
# Blocks marked `<!-- ci: run (python) -->` need the Python module: skipped
# in a build without it (the sanitizer build).
python=1
[ -d "$build/python/chaostrack" ] || python=0
awk -v dir="$work" -v python="$python" '
  /^<!-- ci: run -->$/ { marked = 1; next }
  /^<!-- ci: run \(python\) -->$/ { marked = python; if (!python) skipped++; next }
  marked && /^```sh$/ { n++; file = sprintf("%s/block-%02d.sh", dir, n); inside = 1; marked = 0; next }
  inside && /^```$/ { inside = 0; close(file); next }
  inside { print > file }
' "$source/README.md"
blocks=$(ls "$work"/block-*.sh 2>/dev/null | wc -l)
[ "$blocks" -ge 1 ] || { echo "FAIL: README.md has no block marked <!-- ci: run -->"; exit 1; }

failures=0
for block in "$work"/block-*.sh; do
  echo "--- $(basename "$block"):"
  cat "$block"
  if ! (cd "$work" && bash -e "$block") >"$block.log" 2>&1; then
    echo "FAIL: $(basename "$block") (its last lines:)"
    tail -15 "$block.log"
    failures=$((failures + 1))
  fi
done
outs="out/external/metrics.json out/external-cpp/metrics.json out/plugin/metrics.json"
outs="$outs out/consumer/metrics.json"
[ "$python" = 1 ] && outs="$outs out/python/metrics.json out/python-cli/metrics.json"
for out in $outs; do
  [ -s "$work/$out" ] || { echo "FAIL: the blocks wrote no $out"; failures=$((failures + 1)); }
done
if [ "$failures" -eq 0 ]; then echo "README snippets: all $blocks blocks ran"; fi
exit "$failures"
