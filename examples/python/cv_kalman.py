"""A constant-velocity Kalman filter written in Python (numpy), registered
as the predictor type `cv-kalman-py`: load it into the chaostrack command
with --python and name it in any scenario, sweep or experiment.

    build/release/tools/chaostrack run examples/python/radar-latency-python.yaml \\
        --python examples/python/cv_kalman.py --junit junit.xml --out results/radar-latency-python

It uses all a Python predictor can: the radar's stated measurement
covariance (the full 3 x 3, where the built-in per-axis cv-kalman keeps only
its diagonal), late measurements (kept by time and the filter run again from
the oldest kept one), the covariance of the next prediction, forecasts
with covariances at every horizon the run scores, and its filtered estimate
(what a tracker reports as its track's position).
"""
import numpy as np

import chaostrack as ct


class CvKalmanPy(ct.Predictor):
    """The discrete white-noise-acceleration model on each axis, the state
    (position, velocity) x 3: F = [[I, dt I], [0, I]], Q = q^2 G G^T with
    G = [dt^2/2, dt] (Bar-Shalom, Li and Kirubarajan 2001, section 6.3.2), as
    the built-in cv-kalman has it. It starts at the first measurement with
    the velocity unknown (a standard deviation of `initial_speed` m/s)."""

    def __init__(self, process_noise=3.0, measurement_noise=5.0, initial_speed=100.0, kept=20):
        if not (process_noise >= 0 and measurement_noise > 0 and initial_speed > 0 and kept >= 1):
            raise ValueError("cv-kalman-py needs process_noise >= 0, measurement_noise > 0, "
                             f"initial_speed > 0, kept >= 1; got {process_noise}, "
                             f"{measurement_noise}, {initial_speed}, {kept}")
        self.q2 = float(process_noise) ** 2
        self.r = float(measurement_noise) ** 2 * np.eye(3)
        self.initial_speed = float(initial_speed)
        self.kept = int(kept)
        self.next_r = None  # the sensor's covariance of the next measurement
        self.base = None    # (t, x, P) before the oldest measurement kept
        self.measurements = []  # (t, z, R) by time, at most `kept`
        self.now = None     # (t, x, P) after the newest

    # -- the model
    def _advance(self, x, P, dt):
        F = np.eye(6)
        F[:3, 3:] = dt * np.eye(3)
        G = np.array([dt * dt / 2, dt])
        Q = self.q2 * np.kron(np.outer(G, G), np.eye(3))
        return F @ x, F @ P @ F.T + Q

    @staticmethod
    def _update(x, P, z, R):
        S = P[:3, :3] + R
        K = np.linalg.solve(S, P[:3, :]).T  # P H^T S^-1, S symmetric
        I_KH = np.eye(6)
        I_KH[:, :3] -= K
        return x + K @ (z - x[:3]), I_KH @ P @ I_KH.T + K @ R @ K.T  # Joseph form

    def _refilter(self):
        t, x, P = self.base
        for tm, z, R in self.measurements:
            x, P = self._advance(x, P, tm - t)
            x, P = self._update(x, P, z, R)
            t = tm
        self.now = (t, x, P)

    def _take(self, t, z):
        R = self.r if self.next_r is None else self.next_r
        self.next_r = None
        if self.base is None:
            P = np.zeros((6, 6))
            P[:3, :3] = R
            P[3:, 3:] = self.initial_speed ** 2 * np.eye(3)
            self.base = (t, np.concatenate([z, np.zeros(3)]), P)
            self.now = self.base
            return True
        if t <= self.base[0]:
            return False  # older than anything kept: cannot be taken
        self.measurements.append((t, np.array(z, dtype=float), R))
        self.measurements.sort(key=lambda m: m[0])
        if len(self.measurements) > self.kept:  # fold the oldest into the base
            tm, zm, Rm = self.measurements.pop(0)
            tb, xb, Pb = self.base
            xb, Pb = self._advance(xb, Pb, tm - tb)
            self.base = (tm, *self._update(xb, Pb, zm, Rm))
        self._refilter()
        return True

    # -- chaostrack.Predictor
    def measurement_covariance(self, R):
        self.next_r = np.array(R, dtype=float)

    def insert(self, t, z):
        return self._take(t, z)

    def step(self, t, z, valid, t_next):
        if valid:
            self._take(t, z)
        self.next_r = None
        self.t = t
        if self.now is None:
            return None
        self.ahead = self.forecast([t_next])[0]
        return self.ahead["mean"]

    def covariance(self):
        return self.ahead["covariance"]

    def estimate(self):
        """The filtered position at the last step's t (a tracker's track estimate)."""
        if self.now is None:
            return None
        t, x, P = self.now
        return self._advance(x, P, self.t - t)[0][:3]

    def forecast(self, times):
        t, x, P = self.now
        out = []
        for time in times:  # each from the last, as the model's noise adds up
            x, P = self._advance(x, P, time - t)
            t = time
            out.append({"mean": x[:3], "covariance": P[:3, :3]})
        return out


ct.register_predictor("cv-kalman-py", CvKalmanPy,
                      ["process_noise", "measurement_noise", "initial_speed", "kept"],
                      "constant-velocity Kalman filter in Python (examples/python/cv_kalman.py)")
