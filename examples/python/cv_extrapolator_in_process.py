"""The external example's constant-velocity extrapolator
(examples/external/cv_extrapolator.py) run in-process as a chaostrack
Predictor, beside the same file run over the protocol, on the shipped
radar run with latency: late measurements, covariances and horizons 1, 5
and 25 both ways, and the same metrics bit for bit.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/cv_extrapolator_in_process.py
"""
import pathlib
import sys

import numpy as np

import chaostrack as ct

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "external"))
from cv_extrapolator import CvExtrapolator  # noqa: E402  (the same arithmetic)


class InProcess(ct.Predictor):
    name = "in-process"

    def __init__(self, sigma=1.0):
        self.model = CvExtrapolator(sigma)
        self.variance = None

    def step(self, t, z, valid, t_next):
        if valid:
            self.model.observe(t, z.tolist())
        predicted = self.model.predict([t_next])
        if predicted is None:
            return None
        mean, self.variance = predicted[0]
        return mean

    def covariance(self):
        return np.eye(3) * self.variance

    def forecast(self, times):
        predicted = self.model.predict(times)
        return None if predicted is None else [
            {"mean": mean, "covariance": np.eye(3) * var} for mean, var in predicted]

    def insert(self, t, z):
        self.model.observe(t, z.tolist())


def both(samples=None):
    scenario = ct.load_scenario(str(ROOT / "scenarios" / "shipped" /
                                    "random-maneuvers-radar-latency.yaml"))
    child = {"type": "external", "label": "over-the-protocol",
             "command": [sys.executable, str(ROOT / "examples" / "external" / "cv_extrapolator.py")],
             "parameters": {"sigma": 1.0}}
    return ct.run(scenario, samples=samples, predictors=[child, InProcess()])


if __name__ == "__main__":
    result = both()
    for p in result.metrics["predictors"]:
        print(p["name"], [round(h["against_truth"]["rmse_3d"], 3) for h in p["horizons"]])
