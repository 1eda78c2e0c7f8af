#!/usr/bin/python3
"""Independent references for a chaostrack run, written from the documented
equations (Bar-Shalom, Li, Kirubarajan, Sections 6.3 and 11.6) with NumPy,
not from the library's code:

- the run loop: predictor P's prediction of sample k+1 is made from the
  measurements up to sample k (never the truth);
- persistence, the CV and CA Kalman filters per axis, and the IMM of CV and
  the coordinated turn, recomputed prediction by prediction from the
  measurement columns of trajectory.csv with the parameters metrics.json
  says were in force;
- their predictions at every horizon (each model propagated sample by
  sample without measurements; the IMM's models with Markov-propagated
  weights and the mixture covariance) and the standard deviations;
- the metrics at every horizon: RMSE per axis, 3-D RMSE and largest 3-D
  error against the truth, recomputed from the CSV, and for the filters the
  NEES, the coverage of the 95 % ellipsoid and the mean log density from the
  reference's own covariances;
- the calibrated region of a predictor that states no covariance (adaptive
  conformal inference, Gibbs and Candes 2021, Eq. 2, over the second moment
  of its last errors against the measurements; predictor/README.md,
  "Calibration"), recomputed row by row from its predictions and the
  measurements in the CSV, and its NEES, coverage and log density against
  the measurement.

Usage: filters_reference.py RUN_DIR [RUN_DIR ...]; prints one line per check
and "N passed, M failed"; exits 1 on any failure.
"""
import csv
import json
import math
import sys

import numpy as np

TOLERANCE = 1e-9  # m: predictions and metrics agree to this
CHI2_3_95 = 7.814727903251178  # chi-square quantile, 3 degrees of freedom, 0.95 (tables)


def read_run(directory):
    with open(f"{directory}/trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    with open(f"{directory}/trajectory_columns.csv") as f:
        columns = {(r["predictor"], int(r["horizon"])): r["column_prefix"] for r in csv.DictReader(f)}
    with open(f"{directory}/metrics.json") as f:
        metrics = json.load(f)
    return rows, columns, metrics


def cell(row, key):
    return float(row[key]) if row[key] != "" else None


# --- per-axis kinematic Kalman filters (Sections 6.3.2, 6.3.3) ---------------


def kinematic_transition(n, dt):
    F = np.eye(n)
    F[0, 1] = dt
    if n == 3:
        F[0, 2] = dt * dt / 2
        F[1, 2] = dt
    return F


def kinematic_noise(n, dt, q):
    G = np.array([dt * dt / 2, dt]) if n == 2 else np.array([dt * dt / 2, dt, 1.0])
    return q * q * np.outer(G, G)


class KinematicKalman:
    """Initialised by the polynomial through the first n valid samples
    (derivatives at the last one), P = r J J^T for that linear map J."""

    def __init__(self, n, q, r):
        self.n, self.q, self.r = n, q, r
        self.first = []
        self.x = None

    def step(self, t, z, t_next):
        if self.x is None:
            if z is not None:
                self.first.append((t, z))
            if len(self.first) < self.n:
                return None
            s = np.array([tk - self.first[-1][0] for tk, _ in self.first])
            V = np.vander(s, self.n, increasing=True)
            J = np.linalg.inv(V)
            J[2:, :] *= 2.0  # second derivative = 2 c_2
            self.x = J @ np.array([zk for _, zk in self.first])
            self.P = self.r * self.r * J @ J.T
            self.t = self.first[-1][0]
        else:
            dt = t - self.t
            if dt != 0:
                F = kinematic_transition(self.n, dt)
                self.x = F @ self.x
                self.P = F @ self.P @ F.T + kinematic_noise(self.n, dt, self.q)
                self.t = t
            if z is not None:
                S = self.P[0, 0] + self.r * self.r
                K = self.P[:, 0] / S
                self.x = self.x + K * (z - self.x[0])
                self.P = self.P - np.outer(K, self.P[0, :])
        self.dt = t_next - self.t
        return (kinematic_transition(self.n, t_next - self.t) @ self.x)[0]

    def forecast(self, h):
        """Mean and variance of the position h sample intervals after the last step."""
        F, Q = kinematic_transition(self.n, self.dt), kinematic_noise(self.n, self.dt, self.q)
        x, P = self.x, self.P
        for _ in range(h):
            x, P = F @ x, F @ P @ F.T + Q
        return x[0], P[0, 0]


class Persistence:
    def __init__(self):
        self.last = None

    def step(self, t, z, t_next):
        if z is not None:
            self.last = z
        return self.last

    def forecast(self, h):
        return self.last, None


# --- the IMM (Section 11.6): CV [x vx y vy z vz], CT [x vx y vy w z vz] -----

CV_IN_CT = [0, 1, 2, 3, 5, 6]


def dwna(dt, s):
    return s * s * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt * dt]])


def ct_motion(x, dt):
    """The coordinated turn and its Jacobian, by the closed form and (near
    w = 0) its series."""
    w, vx, vy = x[4], x[1], x[3]
    s, c = math.sin(w * dt), math.cos(w * dt)
    if abs(w * dt) < 1e-4:
        a, b = dt - w * w * dt**3 / 6, w * dt * dt / 2
        da, db = -w * dt**3 / 3, dt * dt / 2
    else:
        a, b = s / w, (1 - c) / w
        da, db = (dt * c - a) / w, (dt * s - b) / w
    y = x.copy()
    y[0] = x[0] + a * vx - b * vy
    y[1] = c * vx - s * vy
    y[2] = x[2] + b * vx + a * vy
    y[3] = s * vx + c * vy
    y[5] = x[5] + dt * x[6]
    F = np.eye(7)
    F[0, 1], F[0, 3], F[0, 4] = a, -b, da * vx - db * vy
    F[1, 1], F[1, 3], F[1, 4] = c, -s, -dt * s * vx - dt * c * vy
    F[2, 1], F[2, 3], F[2, 4] = b, a, db * vx + da * vy
    F[3, 1], F[3, 3], F[3, 4] = s, c, dt * c * vx - dt * s * vy
    F[5, 6] = dt
    return y, F


class Imm:
    def __init__(self, p):
        self.p = p
        self.first = []
        self.ready = False
        self.mu = np.array([0.5, 0.5])

    def predict_cv(self, x, P, dt):
        F, Q = np.eye(6), np.zeros((6, 6))
        for k in range(3):
            F[2 * k, 2 * k + 1] = dt
            Q[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = dwna(dt, self.p["cv_process_noise"])
        return F @ x, F @ P @ F.T + Q

    def predict_ct(self, x, P, dt):
        y, F = ct_motion(x, dt)
        Q = np.zeros((7, 7))
        Q[0:2, 0:2] = Q[2:4, 2:4] = dwna(dt, self.p["ct_process_noise"])
        Q[5:7, 5:7] = dwna(dt, self.p["cv_process_noise"])
        Q[4, 4] = (self.p["turn_rate_noise"] * dt) ** 2
        return y, F @ P @ F.T + Q

    def cv_to_ct(self, x, P):
        y, Q = np.zeros(7), np.zeros((7, 7))
        y[CV_IN_CT] = x
        Q[np.ix_(CV_IN_CT, CV_IN_CT)] = P
        Q[4, 4] = self.p["initial_turn_rate_sd"] ** 2
        return y, Q

    def step(self, t, z, t_next):
        p = self.p
        if not self.ready:
            if z is None:
                return None
            self.first.append((t, z))
            if len(self.first) < 2:
                return None
            (t0, z0), (t1, z1) = self.first
            dt, r2 = t1 - t0, p["measurement_noise"] ** 2
            v = (z1 - z0) / dt
            self.cv = np.array([z1[0], v[0], z1[1], v[1], z1[2], v[2]])
            self.cvP = np.zeros((6, 6))
            for k in range(3):  # two-point differencing
                self.cvP[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [
                    [r2, r2 / dt],
                    [r2 / dt, 2 * r2 / dt**2],
                ]
            self.ct, self.ctP = self.cv_to_ct(self.cv, self.cvP)
            self.t, self.ready = t1, True
        else:
            if t > self.t:
                self.mix_and_predict(t - self.t)
            self.t = t
            if z is not None:
                self.update(z)
        self.dt = t_next - self.t
        return self.forecast(1)[0]

    def forecast(self, h):
        """Each model h steps without measurements, weights (Pi^T)^h mu, and the
        position mixture with the spread of the means."""
        stay = self.p["stay_probability"]
        Pi = np.array([[stay, 1 - stay], [1 - stay, stay]])
        (xv, Pv), (xc, Pc), mu = (self.cv, self.cvP), (self.ct, self.ctP), self.mu
        for _ in range(h):
            xv, Pv = self.predict_cv(xv, Pv, self.dt)
            xc, Pc = self.predict_ct(xc, Pc, self.dt)
            mu = Pi.T @ mu
        a, b = xv[[0, 2, 4]], xc[[0, 2, 5]]
        m = mu[0] * a + mu[1] * b
        P = mu[0] * (Pv[np.ix_([0, 2, 4], [0, 2, 4])] + np.outer(a - m, a - m)) + mu[1] * (
            Pc[np.ix_([0, 2, 5], [0, 2, 5])] + np.outer(b - m, b - m)
        )
        return m, P

    def mix_and_predict(self, dt):
        stay = self.p["stay_probability"]
        Pi = np.array([[stay, 1 - stay], [1 - stay, stay]])
        c = Pi.T @ self.mu
        mixing = Pi * self.mu[:, None] / c[None, :]  # mu_{i|j}
        xs, Ps = zip(self.cv_to_ct(self.cv, self.cvP), (self.ct, self.ctP))
        mixed = []
        for j in range(2):
            x = sum(mixing[i, j] * xs[i] for i in range(2))
            P = sum(mixing[i, j] * (Ps[i] + np.outer(xs[i] - x, xs[i] - x)) for i in range(2))
            mixed.append((x, P))
        self.cv = mixed[0][0][CV_IN_CT]
        self.cvP = mixed[0][1][np.ix_(CV_IN_CT, CV_IN_CT)]
        self.ct, self.ctP = mixed[1]
        self.mu = c
        self.cv, self.cvP = self.predict_cv(self.cv, self.cvP, dt)
        self.ct, self.ctP = self.predict_ct(self.ct, self.ctP, dt)

    def update(self, z):
        R = np.eye(3) * self.p["measurement_noise"] ** 2

        def kalman(x, P, at):
            H = np.zeros((3, len(x)))
            H[[0, 1, 2], at] = 1.0
            nu = z - H @ x
            S = H @ P @ H.T + R
            lik = math.exp(-0.5 * nu @ np.linalg.solve(S, nu))
            lik /= (2 * math.pi) ** 1.5 * math.sqrt(np.linalg.det(S))
            K = P @ H.T @ np.linalg.inv(S)
            return x + K @ nu, (np.eye(len(x)) - K @ H) @ P, max(lik, 1e-300)

        self.cv, self.cvP, l_cv = kalman(self.cv, self.cvP, [0, 2, 4])
        self.ct, self.ctP, l_ct = kalman(self.ct, self.ctP, [0, 2, 5])
        mu = self.mu * np.array([l_cv, l_ct])
        m0 = min(max(mu[0] / mu.sum(), 1e-12), 1 - 1e-12)
        self.mu = np.array([m0, 1 - m0])


# --- the checks ---------------------------------------------------------------


class PerAxis:
    def __init__(self, make, axes):
        self.filters = [make() for _ in axes]

    def step(self, t, z, t_next):
        out = [f.step(t, None if z is None else z[a], t_next) for a, f in enumerate(self.filters)]
        return None if any(v is None for v in out) else np.array(out)

    def forecast(self, h):
        out = [f.forecast(h) for f in self.filters]
        mean = np.array([m for m, _ in out])
        variances = [v for _, v in out]
        return mean, None if any(v is None for v in variances) else np.diag(variances)


def reference_for(entry, axes):
    p, kind = entry["parameters"], entry["type"]
    if kind == "persistence":
        return PerAxis(Persistence, axes)
    if kind in ("cv-kalman", "ca-kalman"):
        n = 2 if kind == "cv-kalman" else 3
        q, r = p["process_noise"], p["measurement_noise"]
        if isinstance(q, list) or isinstance(r, list):
            return None
        return PerAxis(lambda: KinematicKalman(n, q, r), axes)
    if kind == "imm":
        # The reference has the two-model IMM only.
        return Imm(p) if p.get("models", "cv-ct") == "cv-ct" else None
    return None


def check_run(directory, report):
    rows, columns, metrics = read_run(directory)
    axes = metrics["axes"]
    warmup = metrics["warmup"]
    t = [float(r["t"]) for r in rows]
    meas = [
        np.array([cell(r, f"meas_{a}") for a in axes]) if r["meas_valid"] == "1" else None
        for r in rows
    ]
    truth = np.array([[cell(r, f"truth_{a}") for a in axes] for r in rows])
    truth_ok = [r["truth_valid"] == "1" for r in rows]
    n, horizons = len(rows), metrics["horizons"]
    for entry in metrics["predictors"]:
        name = entry["name"]
        reference = reference_for(entry, axes)
        # want[h][k]: the reference's (mean, covariance) of sample k made after sample k - h.
        want = {h: [None] * n for h in horizons}
        if reference is not None:
            for k in range(n - 1):
                if reference.step(t[k], meas[k], t[k + 1]) is None:
                    continue
                for h in horizons:
                    if k + h < n:
                        want[h][k + h] = reference.forecast(h)
        # A horizon-h prediction counts if issued at or after the sample the
        # first scored 1-step prediction was issued at (f - 1).
        one = columns[(name, 1)]
        f = next((k for k in range(warmup, n) if rows[k][f"{one}_{axes[0]}"] != "" and truth_ok[k]),
                 n)
        for i, h in enumerate(horizons):
            start = warmup if h == 1 else max(warmup, f - 1 + h)
            check_horizon(directory, report, rows, columns, entry, axes, start, truth, truth_ok,
                          h, entry["horizons"][i], want[h] if reference is not None else None)


def check_horizon(directory, report, rows, columns, entry, axes, start, truth, truth_ok, h,
                  scores, want):
    name, n = entry["name"], len(rows)
    prefix = columns[(name, h)]
    got = [
        None if rows[k][f"{prefix}_{axes[0]}"] == "" else
        np.array([cell(rows[k], f"{prefix}_{a}") for a in axes])
        for k in range(n)
    ]
    where = f"{directory}: {name} ({entry['type']}) h {h}"
    if want is not None:
        worst, worst_sd, mismatched = 0.0, 0.0, 0
        for k in range(n):
            if (want[k] is None) != (got[k] is None):
                mismatched += 1
            elif want[k] is not None:
                mean, P = want[k]
                worst = max(worst, float(np.max(np.abs(mean - got[k]))))
                # The filter's own covariance where the run kept it (not
                # replaced by the calibration once it proved overconfident).
                if P is not None and rows[k].get(f"{prefix}_region") == "own":
                    sd = np.array([cell(rows[k], f"{prefix}_sd_{a}") for a in axes])
                    worst_sd = max(worst_sd, float(np.max(np.abs(np.sqrt(np.diag(P)) - sd))))
        report(
            mismatched == 0 and worst <= TOLERANCE * 10 * h and worst_sd <= TOLERANCE * 10 * h,
            f"{where} prediction by prediction: largest difference {worst:.3g} m, of the "
            f"standard deviations {worst_sd:.3g} m, {mismatched} samples predicted by one side only",
        )
    # The metrics against the truth, from the CSV.
    scored = [k for k in range(start, n) if got[k] is not None and truth_ok[k]]
    e = np.array([got[k] - truth[k] for k in scored])
    expect = {
        "rmse_3d": math.sqrt(float(np.mean(np.sum(e * e, axis=1)))),
        "max_error_3d": float(np.max(np.sqrt(np.sum(e * e, axis=1)))),
    }
    for a, axis in enumerate(axes):
        expect[f"rmse_{axis}"] = math.sqrt(float(np.mean(e[:, a] ** 2)))
    m = scores["against_truth"]
    have = {"rmse_3d": m["rmse_3d"], "max_error_3d": m["max_error_3d"]}
    for axis in axes:
        have[f"rmse_{axis}"] = m["axes"][axis]["rmse"]
    worst = max(abs(expect[k] - have[k]) for k in expect)
    report(
        worst <= TOLERANCE * max(1.0, expect["rmse_3d"]) and m["scored"] == len(scored)
        and scores["first_scored"] == start,
        f"{where} metrics from the CSV: largest difference {worst:.3g}, "
        f"scored {len(scored)} vs {m['scored']} from sample {start} vs {scores['first_scored']}",
    )
    regions = scores["consistency"]
    if regions is not None and regions["calibrated"] is not None and regions["own"] is None:
        check_calibrated(report, where, rows, axes, prefix, got, start, h, entry["calibrate"],
                         regions["calibrated"])
        return
    if want is None or regions is None or regions["own"] is None:
        return
    # NEES, coverage and log density from the reference's own covariances,
    # on the rows whose region is the filter's own.
    nees, logd = [], []
    for k in [k for k in scored if rows[k].get(f"{prefix}_region") == "own"]:
        mean, P = want[k]
        d = got[k] - truth[k]
        q = float(d @ np.linalg.solve(P, d))
        nees.append(q)
        logd.append(-0.5 * (len(axes) * math.log(2 * math.pi) + math.log(np.linalg.det(P)) + q))
    c = regions["own"]
    if not nees:
        return
    coverage = sum(q <= CHI2_3_95 for q in nees) / len(nees)
    diffs = [abs(np.mean(nees) - c["nees"]) / max(1.0, c["nees"]),
             abs(np.mean(logd) - c["log_density"]) / max(1.0, abs(c["log_density"]))]
    report(
        max(diffs) <= 1e-7 and coverage == c["coverage_95"] and c["scored"] == len(nees),
        f"{where} NEES {np.mean(nees):.6g} vs {c['nees']:.6g}, coverage {coverage:.4g} vs "
        f"{c['coverage_95']:.4g}, log density {np.mean(logd):.6g} vs {c['log_density']:.6g}",
    )


def calibrated_regions(got, meas, h, spec):
    """Row k's region (a covariance) for the prediction of sample k made at
    step k - h, or None: at each step the outcome of row k first (its score
    under the S it was issued with moves the level, or the tracked quantile),
    then the region of row k + h from the last `window` errors."""
    n, d = len(got), len(got[0] if got[0] is not None else next(g for g in got if g is not None))
    coverage, window, gamma = spec["coverage"], spec["window"], spec["gamma"]
    tracking = spec["method"] == "quantile-tracking"
    chi2 = {1: 3.841458820694124, 3: CHI2_3_95}[d] if coverage == 0.95 else None
    min_errors = max(2 * d, 10, math.ceil((1 - (1 - coverage)) / (1 - coverage)))
    errors, level, issued, regions = [], 1 - coverage, {}, [None] * n
    q = None  # quantile tracking's radius
    for k in range(n):
        if k in issued and meas[k] is not None:  # the outcome of row k
            e = meas[k] - got[k]
            S_inv, radius, eta = issued[k]
            if S_inv is not None:
                miss = 0.0 if e @ S_inv @ e <= radius else 1.0
                if tracking:  # q += eta (err - alpha), kept >= 0
                    q = max(0.0, q + eta * (miss - (1 - coverage)))
                else:
                    level += gamma * ((1 - coverage) - miss)
            errors = (errors + [e])[-window:]
        if k + h >= n or k + 1 >= n or got[k + h] is None:
            continue
        if len(errors) < min_errors:
            issued[k + h] = (None, None, None)
            continue
        E = np.array(errors)
        S = E.T @ E / len(errors)
        S += np.eye(d) * (1e-9 * np.trace(S) / d + 1e-300)
        S_inv = np.linalg.inv(S)
        scores = sorted(float(x @ S_inv @ x) for x in E)
        rank = math.ceil((1 - level) * (len(scores) + 1))
        if tracking:
            if q is None:  # split conformal's quantile of the first scores
                q = scores[min(math.ceil(coverage * (len(scores) + 1)), len(scores)) - 1]
            issued[k + h] = (S_inv, q, gamma * scores[-1])
            regions[k + h] = S * (max(q, 1e-12) / chi2)
            continue
        if level >= 1:
            radius = -math.inf
        elif level <= 0 or rank > len(scores):
            radius = math.inf
        else:
            radius = scores[max(rank, 1) - 1]
        issued[k + h] = (S_inv, radius, None)
        r = 1e6 * max(1.0, scores[-1]) if radius == math.inf else radius
        regions[k + h] = S * (max(r, 1e-12) / chi2)
    return regions


def check_calibrated(report, where, rows, axes, prefix, got, start, h, spec, c):
    meas = [np.array([cell(r, f"meas_{a}") for a in axes]) if r["meas_valid"] == "1" else None
            for r in rows]
    regions = calibrated_regions(got, meas, h, spec)
    worst, mismatched = 0.0, 0
    for k, P in enumerate(regions):
        stated = rows[k][f"{prefix}_sd_{axes[0]}"] != ""
        if (P is not None) != stated:
            mismatched += 1
        elif P is not None:
            sd = np.array([cell(rows[k], f"{prefix}_sd_{a}") for a in axes])
            worst = max(worst, float(np.max(np.abs(np.sqrt(np.diag(P)) / sd - 1))))
    report(worst <= 1e-7 and mismatched == 0,
           f"{where} calibrated region row by row: largest relative difference of the standard "
           f"deviations {worst:.3g}, {mismatched} rows with a region on one side only")
    scored = [k for k in range(start, len(rows))
              if regions[k] is not None and meas[k] is not None]
    nees = [float((meas[k] - got[k]) @ np.linalg.solve(regions[k], meas[k] - got[k]))
            for k in scored]
    coverage = sum(q <= CHI2_3_95 for q in nees) / len(nees)
    # The 95 % region's geometric-mean semi-axis, sqrt(chi2) det(P)^(1/2d).
    sharpness = np.mean([math.sqrt(CHI2_3_95) * np.linalg.det(regions[k]) ** (1 / (2 * len(axes)))
                         for k in scored])
    report(abs(sharpness - c["sharpness_95"]) <= 1e-7 * max(1.0, sharpness)
           and coverage == c["coverage_95"] and c["scored"] == len(scored),
           f"{where} calibrated region's sharpness {sharpness:.6g} vs {c['sharpness_95']:.6g}, "
           f"coverage {coverage:.4g} vs {c['coverage_95']:.4g} against the measurement, scored "
           f"{len(scored)} vs {c['scored']}")


def main(directories):
    passed = failed = 0

    def report(ok, line):
        nonlocal passed, failed
        print(("ok   " if ok else "FAIL ") + line)
        passed, failed = passed + ok, failed + (not ok)

    for d in directories:
        check_run(d, report)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed or not passed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
