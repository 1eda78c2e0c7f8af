"""A predictor of your own in Python (an alpha-beta filter per axis) beside
the built-in ones on the shipped noisy 30-degree turn.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/my_predictor.py
"""
import pathlib

import numpy as np

import chaostrack as ct


class AlphaBeta(ct.Predictor):
    """x+ = x + a r, v+ = v + b r / dt, r = z - (x + v dt); predicts x + v dt."""

    def __init__(self, alpha=0.5, beta=0.2):
        self.alpha, self.beta = alpha, beta
        self.x = self.v = self.t = None

    def step(self, t, z, valid, t_next):
        if self.x is None:
            if not valid:
                return None
            self.x, self.v, self.t = z.copy(), np.zeros_like(z), t
            return self.x
        dt = t - self.t
        self.x = self.x + self.v * dt
        if valid:
            r = z - self.x
            self.x = self.x + self.alpha * r
            self.v = self.v + self.beta * r / dt
        self.t = t
        return self.x + self.v * (t_next - t)


shipped = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "shipped"
scenario = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
result = ct.run(scenario, predictors=[AlphaBeta(0.5, 0.15), {"type": "persistence"},
                                      {"type": "cv-kalman", "process_noise": 3.0},
                                      {"type": "imm", "measurement_noise": 1.0}])
for p in result.metrics["predictors"]:
    print(f"{p['name']:<12} next-sample 3-D RMSE {p['rmse_3d']:7.3f} m")
errors = result.errors("AlphaBeta")
print("AlphaBeta's largest error:", f"{np.nanmax(np.linalg.norm(errors, axis=1)):.2f} m")
