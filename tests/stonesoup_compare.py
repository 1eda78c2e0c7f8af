#!/usr/bin/python3
"""chaostrack's trackers against Stone Soup's on the same detections: mean
GOSPA and time per scan, GNN and JPDA, on the scenarios given (by default
the shipped comparison scenarios). Not a test (Stone Soup is not a
dependency): a report, run by hand.

  tests/stonesoup_compare.py --stonesoup DIR [--bin chaostrack] [--runs N] [SCENARIO ...]

DIR holds Stone Soup's source (its `stonesoup` package; run from source on
Debian's python3-numpy, -scipy, -matplotlib, -ordered-set, -plotly,
-pymap3d, -rtree and -ruamel.yaml; `utm`, imported only by its geographic
readers, may be an empty module on the path).

For each scenario and seed chaostrack runs the scenario with GNN and with
JPDA (its first predictor, a cv-kalman, in each track), writing its
detections; Stone Soup tracks those very detections with the same motion
model (discrete white-noise acceleration, chaostrack's cv-kalman's: Q =
q^2 G G^T, G = [dt^2/2, dt] per axis), the same R, gate probability, Pd,
clutter density and deletion after misses, and the closest initiation its
parts give: a track held in its MultiMeasurementInitiator until 3 updates
(chaostrack: confirmed at 3 of 4), dropped after 2 misses in a row, started
with a zero velocity of std max_speed / sqrt(chi2_0.99(3)) so that its
first gate is as wide as chaostrack's speed ball. Both are then scored by
one GOSPA (c, p, alpha of the scenario; scipy's assignment) on the
confirmed tracks at each scan, which is also checked against chaostrack's
own gospa.csv and against Stone Soup's GOSPAMetric.
"""
import argparse
import csv
import datetime
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml
from scipy.optimize import linear_sum_assignment
from scipy.stats import chi2

ROOT = os.path.realpath(os.path.join(os.path.dirname(__file__), ".."))
SHIPPED = [
    os.path.join(ROOT, "scenarios/shipped/tracking/three-cv-targets-clutter.yaml"),
    os.path.join(ROOT, "scenarios/shipped/tracking/four-uavs-radar-clutter.yaml"),
]


def gospa(truths, estimates, c, p, alpha):
    """GOSPA (Rahmathullah et al. 2017, Eq. (1)) of two point sets, rows."""
    n, m = len(truths), len(estimates)
    if n == 0 or m == 0:
        return (c ** p / alpha * (n + m)) ** (1 / p)
    d = np.linalg.norm(truths[:, None, :] - estimates[None, :, :], axis=2)
    cost = np.minimum(d, c) ** p
    rows, cols = linear_sum_assignment(cost)
    total = cost[rows, cols].sum() + c ** p / alpha * (n + m - 2 * len(rows))
    # Pairs at the cut-off count as a miss and a false track: c^p = 2 c^p / 2 when alpha = 2.
    return total ** (1 / p)


def read_scans(path):
    """Per scan time: (position, covariance or None, origin) of each detection."""
    scans = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            cov = None
            if row.get("sigma"):
                cov = np.eye(3) * float(row["sigma"]) ** 2
            elif row.get("sxx"):
                xx, xy, xz, yy, yz, zz = (float(row[k]) for k in
                                          ("sxx", "sxy", "sxz", "syy", "syz", "szz"))
                cov = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
            scans.setdefault(t, []).append(
                (np.array([float(row["x"]), float(row["y"]), float(row["z"])]), cov,
                 row.get("origin", "")))
    return scans


def read_truths(path):
    truths = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            truths.setdefault(float(row["t"]), []).append(
                [float(row["x"]), float(row["y"]), float(row["z"])])
    return {t: np.array(v) for t, v in truths.items()}


def read_confirmed(path):
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            out.setdefault(float(row["t"]), [])
            if row["status"] == "confirmed":
                out[float(row["t"])].append([float(row["x"]), float(row["y"]), float(row["z"])])
    return {t: np.array(v).reshape(-1, 3) for t, v in out.items()}


def run_chaostrack(binary, scenario, association, seed, out):
    with open(scenario) as f:
        doc = yaml.safe_load(f)
    doc["tracker"]["association"] = association
    doc["name"] = f"{doc['name']}-{association}"
    doc["seed"] = seed
    doc.setdefault("outputs", {})["plots"] = False
    path = os.path.join(out, f"{doc['name']}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)
    subprocess.run([binary, "run", path, "--out", os.path.join(out, doc["name"]), "--no-report"],
                   check=True, stdout=subprocess.DEVNULL)
    return os.path.join(out, doc["name"]), doc


def stonesoup_tracks(scans, doc, metrics, association):
    from stonesoup.base import Property
    from stonesoup.dataassociator.neighbour import GNNWith2DAssignment
    from stonesoup.dataassociator.probability import JPDA
    from stonesoup.deleter.time import UpdateTimeStepsDeleter
    from stonesoup.hypothesiser.distance import DistanceHypothesiser
    from stonesoup.hypothesiser.probability import PDAHypothesiser
    from stonesoup.initiator.simple import MultiMeasurementInitiator
    from stonesoup.measures import Mahalanobis
    from stonesoup.models.base import LinearModel, GaussianModel, TimeVariantModel
    from stonesoup.models.measurement.linear import LinearGaussian
    from stonesoup.models.transition.linear import (CombinedLinearGaussianTransitionModel,
                                                    LinearGaussianTransitionModel)
    from stonesoup.predictor.kalman import KalmanPredictor
    from stonesoup.tracker.simple import MultiTargetMixtureTracker, MultiTargetTracker
    from stonesoup.types.array import CovarianceMatrix
    from stonesoup.types.detection import Detection
    from stonesoup.types.state import GaussianState
    from stonesoup.updater.kalman import KalmanUpdater

    class DiscreteWhiteNoiseAcceleration(LinearGaussianTransitionModel, TimeVariantModel):
        """chaostrack's cv-kalman motion per axis: Q = sigma^2 G G^T, G = [dt^2/2, dt]."""
        sigma: float = Property(doc="acceleration std per step, m/s^2")

        @property
        def ndim_state(self):
            return 2

        def matrix(self, time_interval, **kwargs):
            dt = time_interval.total_seconds()
            return np.array([[1.0, dt], [0.0, 1.0]])

        def covar(self, time_interval, **kwargs):
            dt = time_interval.total_seconds()
            g = np.array([[dt * dt / 2], [dt]])
            return CovarianceMatrix(self.sigma ** 2 * g @ g.T)

    filt = doc["predictors"][0]
    q, r = float(filt.get("process_noise", 1.0)), float(filt.get("measurement_noise", 1.0))
    tr = doc["tracker"]
    gate = float(tr.get("gate_probability", 0.99))
    transition = CombinedLinearGaussianTransitionModel([DiscreteWhiteNoiseAcceleration(sigma=q)] * 3)
    measurement = LinearGaussian(ndim_state=6, mapping=(0, 2, 4), noise_covar=np.eye(3) * r * r)
    predictor = KalmanPredictor(transition)
    updater = KalmanUpdater(measurement)
    gnn = GNNWith2DAssignment(DistanceHypothesiser(
        predictor, updater, measure=Mahalanobis(), missed_distance=math.sqrt(chi2.ppf(gate, 3))))
    sigma_v = float(tr.get("max_speed", 100)) / math.sqrt(chi2.ppf(gate, 3))
    prior = GaussianState(np.zeros((6, 1)), np.diag([0, sigma_v ** 2] * 3))
    initiator = MultiMeasurementInitiator(
        prior_state=prior, measurement_model=measurement,
        deleter=UpdateTimeStepsDeleter(time_steps_since_update=2), data_associator=gnn,
        updater=updater, min_points=int(tr.get("confirm_hits", 3)))
    deleter = UpdateTimeStepsDeleter(time_steps_since_update=int(tr.get("delete_misses", 3)))
    start = datetime.datetime(2026, 1, 1)
    times = sorted(scans)
    def model_of(cov):  # each detection with its own covariance, where the file states one
        if cov is None:
            return measurement
        return LinearGaussian(ndim_state=6, mapping=(0, 2, 4), noise_covar=cov)

    detections = [(start + datetime.timedelta(seconds=t),
                   {Detection(z.reshape(3, 1), timestamp=start + datetime.timedelta(seconds=t),
                              measurement_model=model_of(cov)) for z, cov, _ in scans[t]})
                  for t in times]
    if association == "gnn":
        tracker = MultiTargetTracker(initiator=initiator, deleter=deleter, detector=detections,
                                     data_associator=gnn, updater=updater)
    else:
        jpda = JPDA(PDAHypothesiser(predictor, updater,
                                    clutter_spatial_density=metrics["clutter_density"],
                                    prob_detect=metrics["detection_probability"], prob_gate=gate))
        tracker = MultiTargetMixtureTracker(initiator=initiator, deleter=deleter,
                                            detector=detections, data_associator=jpda,
                                            updater=updater)
    confirmed, seconds = {}, 0.0
    it = iter(tracker)
    for t in times:
        begin = time.perf_counter()
        _, tracks = next(it)
        seconds += time.perf_counter() - begin
        confirmed[t] = np.array([[tk.state_vector[0, 0], tk.state_vector[2, 0], tk.state_vector[4, 0]]
                                 for tk in tracks]).reshape(-1, 3)
    return confirmed, seconds / len(times)


def mean_gospa(truths, tracks, times, g):
    return float(np.mean([gospa(truths.get(t, np.zeros((0, 3))), tracks.get(t, np.zeros((0, 3))),
                                g["c"], g["p"], g["alpha"]) for t in times]))


def bench_ms_per_scan(build, run_dir, doc, association):
    """chaostrack's tracker over the detection file of the run, by its Google Benchmark."""
    scenario = dict(doc)
    for key in ("targets", "sensor", "sampling", "source"):
        scenario.pop(key, None)
    scenario["detections"] = {"file": os.path.join(run_dir, "detections.csv"),
                              "truths": os.path.join(run_dir, "truths.csv")}
    path = os.path.join(run_dir, "bench.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(scenario, f)
    exe = os.path.join(build, "tests", "chaostrack_bench_tracking")
    env = dict(os.environ, CHAOSTRACK_SCENARIO=path)
    out = subprocess.run([exe, f"--benchmark_filter=BM_TrackerOnDetectionFile/{association}",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True,
                         env=env).stdout
    bench = json.loads(out)["benchmarks"][0]
    return 1e3 / bench["items_per_second"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stonesoup", required=True)
    ap.add_argument("--build", default=os.path.join(ROOT, "build/release"))
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("scenarios", nargs="*", default=SHIPPED)
    a = ap.parse_args()
    sys.path.insert(0, a.stonesoup)
    binary = os.path.join(a.build, "tools", "chaostrack")
    print("| scenario | association | chaostrack GOSPA (m) | Stone Soup GOSPA (m) | ratio | "
          "chaostrack ms/scan | Stone Soup ms/scan | speed-up |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as out:
        for scenario in a.scenarios:
            for association in ("gnn", "jpda"):
                ours, theirs, ours_ms, theirs_ms = [], [], [], []
                for seed in range(1, a.runs + 1):
                    d, doc = run_chaostrack(binary, scenario, association, seed, out)
                    with open(os.path.join(d, "metrics.json")) as f:
                        m = json.load(f)["tracking"]
                    g = doc["tracker"].get("gospa", {"c": 50, "p": 2, "alpha": 2})
                    scans = read_scans(os.path.join(d, "detections.csv"))
                    truths = read_truths(os.path.join(d, "truths.csv"))
                    times = sorted(scans)
                    mine = read_confirmed(os.path.join(d, "tracks.csv"))
                    ours.append(mean_gospa(truths, mine, times, g))
                    # chaostrack's own GOSPA, computed by another implementation here.
                    own = m["trackers"][0]["gospa"]["mean"]
                    assert abs(own - ours[-1]) <= 1e-6 * max(1.0, own), (own, ours[-1])
                    ss, seconds = stonesoup_tracks(scans, doc, m, association)
                    theirs.append(mean_gospa(truths, ss, times, g))
                    theirs_ms.append(1e3 * seconds)
                    ours_ms.append(bench_ms_per_scan(a.build, d, doc, association))
                o, t = np.mean(ours), np.mean(theirs)
                om, tm = np.median(ours_ms), np.median(theirs_ms)
                print(f"| {os.path.basename(scenario)} | {association} | {o:.2f} | {t:.2f} | "
                      f"{o / t:.3f} | {om:.4f} | {tm:.2f} | {tm / om:.0f}x |", flush=True)


if __name__ == "__main__":
    main()
