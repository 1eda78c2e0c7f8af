#!/usr/bin/env bash
# CI-grade results end to end: expectations and exit 3, JUnit XML read back
# by Python's XML parser, the Markdown summary, `chaostrack compare`, the
# reports, and experiments and sweeps with expectations.
# Usage: cli_ci_test.sh path/to/chaostrack path/to/python3
set -u
bin=$(realpath "$1")
python=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
cd "$work"

# Noise-free straight flight at 5 m/s, 0.5 s samples: persistence misses by
# exactly 2.5 m every sample; a CV filter converges on the line.
scenario() { # NAME CV_PROCESS_NOISE EXPECT_LINES
  cat >"$1.yaml" <<YAML
name: $1
description: "a line & <two> predictors"
source: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, 0], velocity: [3, 4, 0]}
sampling: {interval: 0.5, samples: 40}
sensor: {gaussian: {sigma: 0.1}}
predictors: [{type: persistence}, {type: cv-kalman, label: cv, process_noise: $2, measurement_noise: 0.1}]
outputs: {video: false}
expect:
$3
YAML
}
scenario pass 0.01 '  - {predictor: persistence, metric: rmse_3d, min: 2.4, max: 2.6}
  - {predictor: "*", metric: max_error_3d, max: 10}'
scenario miss 0.01 '  - {predictor: persistence, metric: rmse_3d, max: 2.0}
  - {predictor: cv, metric: rmse_3d, max: 1.0}'

"$bin" run pass.yaml --out one >out.txt 2>err.txt
code=$?
[ $code -eq 0 ] || fail "a run whose expectations pass exited $code: $(cat err.txt)"
grep -q -E '^PASS  pass +persistence +rmse_3d' out.txt || fail "no PASS line: $(cat out.txt)"
grep -q 'expectations: 3 passed, 0 failed of 3' out.txt || fail "no count line"
for f in metrics.json report.html trajectory.png; do [ -s one/$f ] || fail "run wrote no $f"; done
grep -q '"passed": true' one/metrics.json || fail "metrics.json lacks the outcomes"

"$bin" run pass.yaml miss.yaml --out suite --junit suite/junit.xml --summary-md summary.md \
  >out.txt 2>err.txt
code=$?
[ $code -eq 3 ] || fail "a failed expectation exited $code, expected 3: $(cat err.txt)"
grep -q -E '^FAIL  miss +persistence +rmse_3d +2.505 m > max 2 m' out.txt ||
  fail "no FAIL line with the value and the bound: $(cat out.txt)"
for f in pass/metrics.json miss/metrics.json miss/report.html index.html summary.csv junit.xml; do
  [ -s suite/$f ] || fail "a failing run still writes everything: no $f"
done
"$python" - suite/junit.xml <<'PY' || fail "JUnit XML"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites", root.tag
suites = root.findall("testsuite")
assert [s.get("name") for s in suites] == ["pass", "miss"], [s.get("name") for s in suites]
cases = [c for s in suites for c in s.findall("testcase")]
# per scenario: 2 predictor runs, then the expectations (3 and 2)
assert len(cases) == 9 and root.get("tests") == "9", (len(cases), root.get("tests"))
fails = [c for c in cases if c.find("failure") is not None]
assert root.get("failures") == "1" and len(fails) == 1, root.get("failures")
msg = fails[0].find("failure").get("message")
assert fails[0].get("name") == "expect persistence rmse_3d" and msg.endswith("m > max 2 m"), msg
assert all(float(c.get("time")) >= 0 for c in cases)
assert suites[1].find("testcase").get("name") == "run persistence"
PY
grep -q '^- \*\*miss\*\* persistence rmse_3d: 2.5.* m > max 2 m' summary.md || fail "summary lacks the failure"
grep -q '| persistence | 39 | 2.505 |' summary.md || fail "summary lacks the metrics table: $(cat summary.md)"
grep -q '\[report.html\](suite/miss/report.html)' summary.md || fail "summary lacks the links"
grep -q 'href="miss/report.html"' suite/index.html || fail "index.html does not link the reports"
grep -q '<td>a line &amp; &lt;two&gt; predictors</td>' suite/index.html || fail "index.html escaping"

# A bad expectation: exit 2, one line naming file:line:column, nothing written.
scenario bad 0.01 '  - {predictor: imm, metric: rmse_3d, max: 1}'
"$bin" run bad.yaml --out bad >out.txt 2>err.txt
code=$?
[ $code -eq 2 ] && [ "$(wc -l <err.txt)" -eq 1 ] && grep -q 'bad.yaml:9:17: expect: no predictor' err.txt ||
  fail "a bad expectation: exit $code, $(cat err.txt)"
[ -e bad ] && fail "a bad scenario wrote output"

# compare: the same scenario with a worse CV filter (far too much process noise).
scenario pass 1000 '  - {predictor: "*", metric: rmse_3d, max: 100}'
"$bin" run pass.yaml --out worse >/dev/null 2>&1
"$bin" compare worse one >out.txt 2>err.txt
code=$?
[ $code -eq 3 ] || fail "compare of a regression exited $code: $(cat out.txt err.txt)"
grep -q '^pass .* cv .* rmse_3d .* REGRESSION' out.txt || fail "compare flags no regression: $(cat out.txt)"
grep -q '^pass .* persistence .* ok' out.txt || fail "compare: persistence changed: $(cat out.txt)"
[ -s worse/compare.md ] && [ -s worse/compare.csv ] || fail "compare wrote no files"
"$bin" compare one one --metric rmse_3d --metric max_error_3d@h1 >out.txt 2>&1 ||
  fail "compare of a folder with itself: $(cat out.txt)"
grep -q '0 regression(s) beyond 5 % (and 0 absolute) in 4 comparisons' out.txt || fail "$(cat out.txt)"
"$bin" compare suite one >out.txt 2>&1
[ $? -eq 0 ] && grep -q 'scenario miss: only in new' out.txt || fail "one-sided scenario: $(cat out.txt)"
# A predictor of the base missing from the new results is a regression
# (exit 3) unless --allow-missing; a renamed scenario leaves nothing to
# compare (exit 2).
cp -r one renamed
sed -i 's/"name": *"cv"/"name": "cv-renamed"/' renamed/metrics.json
"$bin" compare renamed one >out.txt 2>&1
[ $? -eq 3 ] && grep -q '1 missing from the new results' out.txt ||
  fail "a predictor missing from the new results passed: $(cat out.txt)"
"$bin" compare renamed one --allow-missing >out.txt 2>&1 || fail "--allow-missing: $(cat out.txt)"
sed -i 's/"scenario": *"pass"/"scenario": "pass-renamed"/' renamed/metrics.json
"$bin" compare renamed one >out.txt 2>err.txt
code=$?
[ $code -eq 2 ] && grep -q 'nothing to compare' err.txt ||
  fail "a renamed scenario: exit $code, $(cat out.txt err.txt)"
mkdir -p notresults
"$bin" compare notresults one >out.txt 2>err.txt
code=$?
[ $code -eq 2 ] && [ "$(wc -l <err.txt)" -eq 1 ] && grep -q 'not a results folder' err.txt ||
  fail "compare of a non-results folder: exit $code, $(cat err.txt)"
"$bin" compare one one --tolerance 5x >/dev/null 2>err.txt
[ $? -eq 2 ] || fail "a bad tolerance is not bad input"
# The tolerance in each written form, against a change of exactly +7 %: the
# cv filter's every rmse_3d scaled by 1.07.
cp -r one seven
"$python" - seven/metrics.json <<'PY' || fail "could not scale seven/metrics.json"
import json, sys
m = json.load(open(sys.argv[1]))
def scale(o):
    if isinstance(o, dict):
        for k, v in o.items():
            if k == "rmse_3d" and isinstance(v, (int, float)):
                o[k] = v * 1.07
            else:
                scale(v)
    elif isinstance(o, list):
        for v in o:
            scale(v)
for p in m["predictors"]:
    if p["name"] == "cv":
        scale(p)
json.dump(m, open(sys.argv[1], "w"))
PY
for t in 5% 0.05 6.9%; do
  "$bin" compare seven one --metric rmse_3d --tolerance "$t" >out.txt 2>&1
  [ $? -eq 3 ] && grep -q 'cv .* rmse_3d .* +7.0 %  REGRESSION' out.txt ||
    fail "+7 % against --tolerance $t is no regression: $(cat out.txt)"
done
for t in 7.1% 0.071 10%; do
  "$bin" compare seven one --metric rmse_3d --tolerance "$t" >out.txt 2>&1 ||
    fail "+7 % against --tolerance $t is a regression: $(cat out.txt)"
done
for t in "5 %" 5%% -1 "" 0x5; do
  "$bin" compare seven one --tolerance "$t" >/dev/null 2>err.txt
  [ $? -eq 2 ] && grep -q -- '--tolerance must be' err.txt ||
    fail "--tolerance '$t' is not bad input: $(cat err.txt)"
done

# A comparison experiment and a sweep carry expectations too.
cat >exp.yaml <<'YAML'
experiment: comparison
name: exp
scenario: miss.yaml
runs: 2
expect:
  - {predictor: persistence, metric: rmse_3d, max: 2.0}
  - {predictor: cv, metric: step_time_mean_us, max: 1e9}
YAML
"$bin" experiment comparison exp.yaml --out exp --junit exp.xml --summary-md exp.md >out.txt 2>err.txt
code=$?
[ $code -eq 3 ] || fail "an experiment's failed expectation exited $code: $(cat err.txt)"
grep -q 'expectations: 1 passed, 1 failed of 2' out.txt || fail "experiment table: $(cat out.txt)"
[ -s exp/index.html ] && [ -s exp/expectations.json ] || fail "experiment wrote no index.html"
"$python" -c "import xml.etree.ElementTree as ET,sys; r=ET.parse('exp.xml').getroot(); assert r.get('tests')=='4' and r.get('failures')=='1', r.attrib" ||
  fail "experiment JUnit"
cat >sweep.yaml <<'YAML'
experiment: sweep
name: sw
scenarios: [miss.yaml]
grid: {sigma: [0, 1]}
seeds: {from: 1, count: 2}
expect:
  - {predictor: persistence, metric: rmse_3d, sigma: 0, max: 2.6}
  - {predictor: "*", metric: rmse_3d, max: 0.001}
YAML
"$bin" sweep sweep.yaml --out sw --no-plots --junit sw.xml >out.txt 2>err.txt
code=$?
[ $code -eq 3 ] || fail "a sweep's failed expectation exited $code: $(cat err.txt)"
grep -q 'expectations: 2 passed, 3 failed of 5' out.txt || fail "sweep table: $(cat out.txt)"
[ -s sw/index.html ] || fail "sweep wrote no index.html"
sed -i 's/sigma: 0, max/sigma: 0.5, max/' sweep.yaml
"$bin" sweep sweep.yaml --out sw2 >out.txt 2>err.txt
[ $? -eq 2 ] && grep -q 'sweep.yaml:7:54: expect: sigma 0.5 is not swept here' err.txt ||
  fail "an unswept sigma: $(cat err.txt)"
"$bin" run --help | grep -q '3 runs completed but an expectation' || fail "--help lacks the exit codes"

[ "$failures" -eq 0 ] && echo "cli ci: all checks passed"
exit $((failures > 0))
