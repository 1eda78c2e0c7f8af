#!/usr/bin/python3
"""The paper's UAV and Lorenz cases by every chaostrack integrator and by
SciPy's solve_ivp (LSODA, DOP853), measured in one run, side by side: time
per case, steps, right-hand-side evaluations and the largest position error.

  tests/bench_sim_compare.py [--build DIR]

chaostrack's numbers come from chaostrack_bench_sim (Google Benchmark, JSON);
SciPy flies the same controls (those of `chaostrack simulate`'s paper case,
held over each 0.2 s interval) with a restart per interval, as chaostrack
does, and Lorenz by its dense output (t_eval). SciPy's errors are against its
own DOP853 at 1e-12, chaostrack's against ARKODE Fehlberg 8(7) at 1e-12.
Not a test: a report (Debian's python3-scipy; run it on an idle machine).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

ROOT = os.path.realpath(os.path.join(os.path.dirname(__file__), ".."))
G = 9.80665


def uav_rhs(control):
    F, T, phi = control

    def f(_t, s):
        v, theta, psi = s[3], s[4], s[5]
        ct, st = math.cos(theta), math.sin(theta)
        return [v * ct * math.cos(psi), v * ct * math.sin(psi), v * st, G * (F - st),
                G / v * (T * math.cos(phi) - ct), G * T * math.sin(phi) / (v * ct)]
    return f


def lorenz(_t, s):
    return [10.0 * (s[1] - s[0]), s[0] * (28.0 - s[2]) - s[1], s[0] * s[1] - 8.0 / 3.0 * s[2]]


def fly_uav(rows, method, tol):
    """Every 0.2 s interval integrated from its start, its controls held."""
    state = np.array([float(rows[0][c]) for c in ("x", "y", "z", "v", "theta", "psi")])
    positions, steps, evaluations = [state[:3].copy()], 0, 0
    for k in range(len(rows) - 1):
        t0, t1 = float(rows[k]["t"]), float(rows[k + 1]["t"])
        control = tuple(float(rows[k][c]) for c in ("F", "T", "phi"))
        r = solve_ivp(uav_rhs(control), (t0, t1), state, method=method, rtol=tol, atol=tol)
        if not r.success:
            sys.exit(f"solve_ivp {method} failed at t = {t0}: {r.message}")
        state = r.y[:, -1]
        positions.append(state[:3].copy())
        steps += r.t.size - 1
        evaluations += r.nfev
    return np.array(positions), steps, evaluations


def fly_lorenz(times, method, tol):
    r = solve_ivp(lorenz, (times[0], times[-1]), [1.0, 0.0, 0.0], method=method, t_eval=times,
                  rtol=tol, atol=tol)
    if not r.success:
        sys.exit(f"solve_ivp {method} failed on Lorenz: {r.message}")
    return r.y.T, "-", r.nfev  # with t_eval, solve_ivp reports no step count


def timed(run, repeats):
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        out = run()
        best = min(best, time.perf_counter() - start)
    return best * 1e3, out


def largest(a, b):
    return float(np.max(np.linalg.norm(a - b, axis=1)))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    bench = os.path.join(a.build, "tests", "chaostrack_bench_sim")
    program = os.path.join(a.build, "tools", "chaostrack")
    for f in (bench, program):
        if not os.access(f, os.X_OK):
            sys.exit(f"{f} not found: build with -DCHAOSTRACK_BUILD_BENCHMARKS=ON")
    rows = [["case", "integrator", "tolerance", "time ms", "steps", "rhs", "error m"]]
    out = subprocess.run([bench, "--benchmark_filter=BM_PaperUav|BM_PaperLorenz/",
                          "--benchmark_format=json", "--benchmark_min_time=0.2"],
                         check=True, capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        name = b["name"]  # BM_PaperUav/method:2/tol_exp:8
        tol = "1e-" + name.split("tol_exp:")[1].split("/")[0]
        rows.append(["UAV" if "Uav" in name else "Lorenz", b["label"], tol,
                     f"{b['real_time']:.3g}", f"{b['steps']:.0f}", f"{b['rhs']:.0f}",
                     f"{b['error_m']:.2g}"])
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([program, "simulate", "--out", d], check=True, capture_output=True)
        with open(os.path.join(d, "paper_uav_truth.csv")) as f:
            uav = list(csv.DictReader(f))
        with open(os.path.join(d, "paper_lorenz_truth.csv")) as f:
            times = np.array([float(r["t"]) for r in csv.DictReader(f)])
    uav_reference = fly_uav(uav, "DOP853", 1e-12)[0]
    lorenz_reference = fly_lorenz(times, "DOP853", 1e-12)[0]
    for method in ("LSODA", "DOP853"):
        for tol in (1e-6, 1e-8, 1e-10):
            ms, (pos, steps, nfev) = timed(lambda: fly_uav(uav, method, tol), a.repeats)
            rows.append(["UAV", f"scipy {method}", f"{tol:.0e}", f"{ms:.3g}", str(steps),
                         str(nfev), f"{largest(pos, uav_reference):.2g}"])
            ms, (pos, steps, nfev) = timed(lambda: fly_lorenz(times, method, tol), a.repeats)
            rows.append(["Lorenz", f"scipy {method}", f"{tol:.0e}", f"{ms:.3g}", str(steps),
                         str(nfev), f"{largest(pos, lorenz_reference):.2g}"])
    rows[1:] = sorted(rows[1:], key=lambda r: (r[0] != "UAV", r[1], -float(r[2])))
    print("| " + " | ".join(rows[0]) + " |")
    print("|" + "---|" * len(rows[0]))
    for r in rows[1:]:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
