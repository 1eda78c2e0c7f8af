"""Timing of the Python face (reported in notes, never asserted):
1. a Python predictor's cost per step: a run with it minus the same run without it;
2. a built-in predictor run from Python against the CLI: the mean step time
   each run measures inside C++, and the wall time of the whole run.

    PYTHONPATH=build/release/python /usr/bin/python3 python/tests/timing.py build/release/tools/chaostrack
"""
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import chaostrack as ct

ROOT = pathlib.Path(__file__).resolve().parents[2]
cli = sys.argv[1]


class Hold(ct.Predictor):
    def __init__(self):
        self.last = None

    def step(self, t, z, valid, t_next):
        if valid:
            self.last = z
        return self.last


def best_of(n, f):
    times = []
    for _ in range(n):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


level = ct.load_scenario(str(ROOT / "scenarios/shipped/straight-level-noisy.yaml"))
samples = 5000
level_dict = level.to_dict()
level_dict["sampling"] = {"interval": 0.01}  # 5000 samples of the 60 s flight
long_level = ct.Scenario.from_dict(level_dict, level.base_directory)
base = best_of(3, lambda: ct.run(long_level, samples=samples, predictors=[{"type": "persistence"}]))
with_py = best_of(3, lambda: ct.run(long_level, samples=samples,
                                    predictors=[{"type": "persistence"}, Hold()]))
print(f"Python predictor: {(with_py - base) / samples * 1e6:.1f} us per 3-axis step "
      f"(run of {samples} samples: {with_py:.3f} s with it, {base:.3f} s without)")

# Step times on this machine vary by 2-3x from run to run, so the CLI and
# Python runs alternate and each side's median over the repetitions is compared.
import statistics

for name in ["turn-60-noisy.yaml", "paper-uav.yaml"]:
    path = ROOT / "scenarios/shipped" / name
    scenario = ct.load_scenario(str(path))
    steps = {"python": {}, "cli": {}}
    walls = {"python": [], "cli": []}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(7):
            start = time.perf_counter()
            subprocess.run([cli, "run", str(path), "--out", out, "--no-video", "--no-plots"],
                           check=True, capture_output=True)
            walls["cli"].append(time.perf_counter() - start)
            cli_metrics = json.loads((pathlib.Path(out) / "metrics.json").read_text())
            start = time.perf_counter()
            py_metrics = ct.run(scenario).metrics
            walls["python"].append(time.perf_counter() - start)
            for side, m in (("python", py_metrics), ("cli", cli_metrics)):
                for p in m["predictors"]:
                    steps[side].setdefault(p["name"], []).append(p["step_time_us"]["mean"])
    print(f"{name}: median wall of 7: Python run() {statistics.median(walls['python']):.3f} s, "
          f"CLI {statistics.median(walls['cli']):.3f} s (with its process start and files)")
    for predictor, values in steps["python"].items():
        pa, pb = statistics.median(values), statistics.median(steps["cli"][predictor])
        print(f"  {predictor:<14} mean step {pa:9.3f} us from Python, {pb:9.3f} us from the CLI "
              f"({(pa / pb - 1) * 100:+.1f} %)")
