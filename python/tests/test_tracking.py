"""A tracker's run from Python: the tracks and metrics the CLI writes, and
PDA on a recorded scan file against a NumPy reference of the documented
update (predictor/tracking/README.md)."""
import json
import subprocess

import numpy as np
import pytest
from scipy.stats import chi2, multivariate_normal

import chaostrack as ct
from conftest import without_timing





def test_a_trackers_run_gives_the_clis_metrics_and_its_tracks(shipped, chaostrack_bin, tmp_path):
    path = shipped / "tracking" / "two-uavs-crossing.yaml"
    subprocess.run([chaostrack_bin, "run", str(path), "--out", str(tmp_path), "--no-plots"],
                   check=True, capture_output=True)
    cli = json.loads((tmp_path / "metrics.json").read_text())
    r = ct.run(path)
    assert r.passed and len(r.expectations) == 3
    assert isinstance(r, ct.TrackingResult)
    assert without_timing(r.metrics) == without_timing(cli)
    assert r.trackers == ["cv-kalman", "imm", "otp-ssct-robust", "analog"]
    tracks = r.tracks("imm")
    n = len(tracks["t"])
    assert tracks["estimate"].shape == (n, 3) and len(tracks["target"]) == n
    # Each scan's confirmed tracks held to a target are as many as GOSPA's
    # assigned pairs: the targets alive less the missed ones.
    g = r.gospa("imm")
    assert len(g["t"]) == 151
    alive = 2 * np.ones(151)  # both fly the whole run
    for k, t in enumerate(g["t"]):
        held = sum(1 for i in range(n) if tracks["t"][i] == t and tracks["confirmed"][i]
                   and tracks["target"][i])
        missed_count = g["missed"][k] / (50.0 ** 2 / 2)
        assert held == pytest.approx(alive[k] - missed_count)
    d = r.detections()
    assert set(d["origin"]) == {"east", "north", "clutter"}
    with pytest.raises(KeyError, match="no tracker"):
        r.tracks("ukf")


def per_axis_pda_reference(scans, q, r, pd, density, gate):
    """The documented tracker for one target: a track from its first two
    detections (two-point start), GNN while tentative, confirmed at its third
    hit, PDA from then on, per axis with the 3-D association weights."""
    threshold = chi2.ppf(gate, 3)
    F = np.array([[1.0, 1.0], [0.0, 1.0]])
    G = np.array([[0.5], [1.0]])
    Q = q * q * G @ G.T
    z0, z1 = scans[0][0], scans[1][0]
    x = [np.array([z1[a], z1[a] - z0[a]]) for a in range(3)]
    J = np.array([[0.0, 1.0], [-1.0, 1.0]])
    P = [r * J @ J.T for _ in range(3)]
    estimates = [np.array([x[a][0] for a in range(3)])]
    for k in range(2, len(scans)):
        x = [F @ x[a] for a in range(3)]
        P = [F @ P[a] @ F.T + Q for a in range(3)]
        S = np.diag([P[a][0, 0] + r for a in range(3)])
        mean = np.array([x[a][0] for a in range(3)])
        gated = [z for z in scans[k] if (z - mean) @ np.linalg.solve(S, z - mean) <= threshold]
        if k == 2:  # still tentative: the nearest (its only) gated detection, a Kalman update
            beta, beta0 = [1.0], 0.0
            gated = gated[:1]
        else:
            w = [pd * multivariate_normal(mean, S).pdf(z) for z in gated]
            none = density * (1 - pd * gate)
            total = none + sum(w)
            beta, beta0 = [v / total for v in w], none / total
        for a in range(3):
            s = P[a][0, 0] + r
            K = P[a][:, 0] / s
            nus = [z[a] - x[a][0] for z in gated]
            nu = sum(b * v for b, v in zip(beta, nus))
            spread = sum(b * v * v for b, v in zip(beta, nus)) - nu * nu
            updated = P[a] - s * np.outer(K, K)
            x[a] = x[a] + K * nu
            P[a] = beta0 * P[a] + (1 - beta0) * updated + spread * np.outer(K, K)
        estimates.append(np.array([x[a][0] for a in range(3)]))
    return estimates


def test_pda_on_a_recorded_scan_file_matches_a_numpy_reference(tmp_path):
    rng = np.random.default_rng(4)
    rows, scans = ["t,x,y,z,origin,sigma"], []
    for k in range(30):
        target = np.array([10.0 * k, 2.0 * k, 1000.0]) + rng.normal(0, 3, 3)
        scan = [target]
        rows.append(f"{k},{target[0]!r},{target[1]!r},{target[2]!r},a,3")
        if k >= 3:  # a false alarm inside the gate from the fourth scan on
            near = target + rng.normal(0, 6, 3)
            scan.append(near)
            rows.append(f"{k},{near[0]!r},{near[1]!r},{near[2]!r},clutter,3")
        far = np.array([5e4, 5e4, 0.0]) + rng.uniform(-1e3, 1e3, 3)  # a track of its own
        rows.append(f"{k},{far[0]!r},{far[1]!r},{far[2]!r},clutter,3")
        scans.append(scan)
    (tmp_path / "det.csv").write_text("\n".join(rows) + "\n")
    pd, density = 0.9, 1e-7
    r = ct.run({
        "name": "pda-file",
        "detections": {"file": str(tmp_path / "det.csv")},
        "tracker": {"association": "pda", "detection_probability": pd,
                    "clutter_density": density, "gate_probability": 0.99, "max_speed": 60},
        "predictors": [{"type": "cv-kalman", "process_noise": 1.0, "measurement_noise": 3.0,
                        "calibrate": False}],
    })
    tracks = r.tracks("cv-kalman")
    mine = [tracks["estimate"][i] for i in range(len(tracks["t"])) if tracks["track"][i] == 1]
    reference = per_axis_pda_reference(scans, 1.0, 9.0, pd, density, 0.99)
    # Track 1 from its second scan on (its first holds the detection alone).
    assert len(mine) == 30
    np.testing.assert_allclose(np.array(mine[1:]), np.array(reference), rtol=0, atol=1e-9)


def test_a_tracker_takes_types_not_objects():
    class Mine(ct.Predictor):
        def step(self, t, z, valid, t_next):
            return z

    scenario = {"name": "objects", "tracker": {"association": "gnn"},
                "targets": [{"id": "a", "source": {"type": "kinematic"}}],
                "sampling": {"interval": 1, "samples": 10}}
    with pytest.raises(TypeError, match="a predictor per track"):
        ct.run(scenario, predictors=[Mine()])
