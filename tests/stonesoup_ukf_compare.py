#!/usr/bin/python3
"""chaostrack's UKF step against Stone Soup's UnscentedKalmanPredictor plus
UnscentedKalmanUpdater on the same model: a constant-velocity state in 3-D,
measured as elevation, bearing, range (and range rate with --range-rate),
sampled at 1 s on a straight flight 3 km from the radar (5 m, 0.5 deg,
0.5 deg, 0.5 m/s), the sigma points of alpha 1, beta 0, kappa 0 (the
cubature rule, chaostrack's default). Not a test (Stone Soup is not a
dependency): a report, run by hand.

  tests/stonesoup_ukf_compare.py --stonesoup DIR [--bench build/release/tests/chaostrack_bench_radar_filters]

DIR holds Stone Soup's source, run on Debian's python3-numpy, -scipy,
-matplotlib, -ordered-set, -plotly, -pymap3d, -rtree and -ruamel.yaml (an
empty `utm` module on the path serves). chaostrack's time per step is read
from its Google Benchmark (BM_RadarFilterStep/cv_ukf[_range_rate]), which
flies the same flight. Stone Soup's ConstantVelocity is the continuous
white-noise model, chaostrack's the discrete one: the same sizes and the
same work per step.
"""
import argparse
import datetime
import json
import math
import subprocess
import sys
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stonesoup", required=True)
    ap.add_argument("--bench", default="build/release/tests/chaostrack_bench_radar_filters")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--range-rate", action="store_true")
    a = ap.parse_args()
    sys.path[:0] = [a.stonesoup, a.stonesoup + "/stub"]
    from stonesoup.models.transition.linear import (
        CombinedLinearGaussianTransitionModel, ConstantVelocity)
    from stonesoup.models.measurement.nonlinear import (
        CartesianToElevationBearingRange, CartesianToElevationBearingRangeRate)
    from stonesoup.predictor.kalman import UnscentedKalmanPredictor
    from stonesoup.updater.kalman import UnscentedKalmanUpdater
    from stonesoup.types.detection import Detection
    from stonesoup.types.state import GaussianState
    from stonesoup.types.hypothesis import SingleHypothesis

    deg = math.pi / 180
    transition = CombinedLinearGaussianTransitionModel([ConstantVelocity(1.0)] * 3)
    if a.range_rate:
        noise = np.diag([(0.5 * deg) ** 2, (0.5 * deg) ** 2, 25.0, 0.25])
        model = CartesianToElevationBearingRangeRate(
            ndim_state=6, mapping=(0, 2, 4), velocity_mapping=(1, 3, 5), noise_covar=noise)
    else:
        noise = np.diag([(0.5 * deg) ** 2, (0.5 * deg) ** 2, 25.0])
        model = CartesianToElevationBearingRange(ndim_state=6, mapping=(0, 2, 4),
                                                 noise_covar=noise)
    predictor = UnscentedKalmanPredictor(transition, alpha=1.0, beta=0.0, kappa=0.0)
    updater = UnscentedKalmanUpdater(model, alpha=1.0, beta=0.0, kappa=0.0)
    rng = np.random.default_rng(5)
    t0 = datetime.datetime(2026, 1, 1)
    detections = []
    for k in range(a.steps):
        p, v = np.array([3000.0, -1000.0 + 50 * k, 500.0]), np.array([0.0, 50.0, 0.0])
        z = [math.atan2(p[2], math.hypot(p[0], p[1])), math.atan2(p[1], p[0]),
             np.linalg.norm(p)]
        if a.range_rate:
            z.append(p @ v / np.linalg.norm(p))
        z = np.array(z) + rng.standard_normal(len(z)) * np.sqrt(np.diag(noise))
        detections.append(Detection(z.reshape(-1, 1), timestamp=t0 + datetime.timedelta(
            seconds=k), measurement_model=model))
    prior = GaussianState(np.array([[3000.0], [0.0], [-1000.0], [50.0], [500.0], [0.0]]),
                          np.diag([100.0, 100.0, 100.0, 100.0, 100.0, 100.0]) ** 2,
                          timestamp=t0)
    start = time.perf_counter()
    for d in detections[1:]:
        prediction = predictor.predict(prior, timestamp=d.timestamp)
        prior = updater.update(SingleHypothesis(prediction, d))
    ss_us = (time.perf_counter() - start) / (len(detections) - 1) * 1e6
    name = "cv_ukf_range_rate" if a.range_rate else "cv_ukf"
    out = subprocess.run([a.bench, f"--benchmark_filter=BM_RadarFilterStep/{name}$",
                          "--benchmark_format=json", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true"],
                         capture_output=True, text=True, check=True).stdout
    runs = json.loads(out)["benchmarks"]
    ct_us = next(b["real_time"] for b in runs if b.get("aggregate_name") == "median")
    unit = next(b["time_unit"] for b in runs if b.get("aggregate_name") == "median")
    ct_us = ct_us / 1000 if unit == "ns" else ct_us
    print(f"UKF step ({'with' if a.range_rate else 'without'} range rate), 6 states: "
          f"Stone Soup {ss_us:.1f} us, chaostrack {ct_us:.2f} us (median of 5), "
          f"{ss_us / ct_us:.0f}x; Stone Soup's final position "
          f"{prior.state_vector[[0, 2, 4]].ravel().round(1)}")


if __name__ == "__main__":
    main()
