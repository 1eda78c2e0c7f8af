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

for name in ["turn-60-noisy.yaml", "paper-uav.yaml"]:
    path = ROOT / "scenarios/shipped" / name
    scenario = ct.load_scenario(str(path))
    py_wall = best_of(3, lambda: ct.run(scenario))
    py_metrics = ct.run(scenario).metrics
    with tempfile.TemporaryDirectory() as out:
        cli_wall = best_of(3, lambda: subprocess.run(
            [cli, "run", str(path), "--out", out, "--no-video", "--no-plots"], check=True,
            capture_output=True))
        cli_metrics = json.loads((pathlib.Path(out) / "metrics.json").read_text())
    print(f"{name}: wall, best of 3: Python run() {py_wall:.3f} s, CLI (writing its files) "
          f"{cli_wall:.3f} s")
    for a, b in zip(py_metrics["predictors"], cli_metrics["predictors"]):
        pa, pb = a["step_time_us"]["median"], b["step_time_us"]["median"]
        print(f"  {a['name']:<14} median step {pa:9.3f} us from Python, {pb:9.3f} us from the "
              f"CLI ({(pa / pb - 1) * 100:+.1f} %)")
