"""A constant-velocity UKF on a radar's own readings, written in Python
(numpy), registered as the predictor type `cv-ukf-py`: the same filter as
the built-in cv-ukf (the cubature rule's 2n equally weighted sigma points,
Arasaratnam and Haykin 2009; the discrete white-noise-acceleration model),
to show what a Python predictor gets from a radar: its `raw_reading(reading)`
method is called before each measurement with the site, range, azimuth,
elevation, range rate and their sigmas (metres, radians, m/s).

    build/release/tools/chaostrack run examples/python/far-radar-python.yaml \\
        --python examples/python/radar_ukf.py --out results/far-radar-python
"""
import math

import numpy as np

import chaostrack as ct


def reading_of(x, site, range_rate):
    """Range, azimuth, elevation (and range rate) of state x = [p, v]."""
    d = x[:3] - site
    r = np.linalg.norm(d)
    h = [r, math.atan2(d[1], d[0]), math.atan2(d[2], math.hypot(d[0], d[1]))]
    if range_rate:
        h.append(d @ x[3:] / r)
    return np.array(h)


def wrapped(angle):
    return math.remainder(angle, 2 * math.pi)


class CvUkfPy(ct.Predictor):
    def __init__(self, process_noise=1.0, range_rate=True):
        if not process_noise >= 0:
            raise ValueError(f"cv-ukf-py needs process_noise >= 0, got {process_noise}")
        self.q2 = float(process_noise) ** 2
        self.use_range_rate = bool(range_rate)
        self.raw = None      # the reading of the next measurement
        self.first = []      # (t, position, covariance) until two are in
        self.x = self.P = None
        self.t = None
        self.dt_next = None

    def raw_reading(self, reading):
        self.raw = reading

    def transition(self, dt):
        F = np.eye(6)
        F[:3, 3:] = dt * np.eye(3)
        g = np.array([dt * dt / 2, dt])
        Q = np.zeros((6, 6))
        for k in range(3):
            Q[np.ix_([k, 3 + k], [k, 3 + k])] = self.q2 * np.outer(g, g)
        return F, Q

    def predict(self, x, P, dt):
        F, Q = self.transition(dt)
        return F @ x, F @ P @ F.T + Q

    def converted(self, r):
        ce, se = math.cos(r["elevation"]), math.sin(r["elevation"])
        ca, sa = math.cos(r["azimuth"]), math.sin(r["azimuth"])
        rho = r["range"]
        J = np.array([[ce * ca, -rho * ce * sa, -rho * se * ca],
                      [ce * sa, rho * ce * ca, -rho * se * sa],
                      [se, 0, rho * ce]])
        s2 = np.diag([r["range_sigma"] ** 2, r["azimuth_sigma"] ** 2, r["elevation_sigma"] ** 2])
        return r["site"] + rho * np.array([ce * ca, ce * sa, se]), J @ s2 @ J.T

    def update(self, r):
        rr = self.use_range_rate and r["range_rate"] is not None
        z = [r["range"], r["azimuth"], r["elevation"]] + ([r["range_rate"]] if rr else [])
        s = [r["range_sigma"], r["azimuth_sigma"], r["elevation_sigma"]] + (
            [r["range_rate_sigma"]] if rr else [])
        n = 6
        L = np.linalg.cholesky(self.P) * math.sqrt(n)
        X = np.hstack([self.x[:, None] + L, self.x[:, None] - L])  # 2n points, weight 1/2n
        Z = np.array([reading_of(X[:, i], r["site"], rr) for i in range(2 * n)]).T
        centre = reading_of(self.x, r["site"], rr)[1]
        Z[1] = centre + np.array([wrapped(a - centre) for a in Z[1]])
        zhat = Z.mean(axis=1)
        dZ, dX = Z - zhat[:, None], X - self.x[:, None]
        S = dZ @ dZ.T / (2 * n) + np.diag(np.square(s))
        K = np.linalg.solve(S, (dX @ dZ.T / (2 * n)).T).T
        nu = np.array(z) - zhat
        nu[1] = wrapped(nu[1])
        self.x = self.x + K @ nu
        self.P = self.P - K @ S @ K.T
        self.P = (self.P + self.P.T) / 2

    def step(self, t, z, valid, t_next):
        raw, self.raw = self.raw, None
        if self.x is None:
            if valid and raw is not None:
                self.first.append((t, *self.converted(raw)))
            if len(self.first) < 2:
                return None
            (t1, a, Ra), (t2, b, Rb) = self.first
            dt = t2 - t1
            self.x = np.concatenate([b, (b - a) / dt])
            self.P = np.block([[Rb, Rb / dt], [Rb / dt, (Ra + Rb) / dt ** 2]])
            self.t = t2
        self.x, self.P = self.predict(self.x, self.P, t - self.t)
        self.t = t
        if valid and raw is not None and len(self.first) != 2:
            self.update(raw)
        self.first = []
        self.dt_next = t_next - t
        x, self.next_P = self.predict(self.x, self.P, self.dt_next)
        return x[:3]

    def covariance(self):
        return self.next_P[:3, :3]


ct.register_predictor("cv-ukf-py", CvUkfPy, ["process_noise", "range_rate"],
                      "constant-velocity UKF on a radar's raw readings in Python "
                      "(examples/python/radar_ukf.py)")
