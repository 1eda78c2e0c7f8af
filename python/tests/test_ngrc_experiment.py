"""`chaostrack experiment ngrc` against an independent NumPy implementation of
Gauthier et al.'s (2021) protocol (their Eqs. 4-5 written out: features by
loops, the ridge by least squares on the augmented system), both on the
trajectory `chaostrack simulate` integrates the same way."""
import csv
import subprocess

import numpy as np

INITIAL = "17.67715816276679,12.931379185960404,43.91404334248268"
DT, WARMUP, TRAIN, LYAP, RIDGE = 0.025, 200, 400, 44, 2.5e-6


def features(x, n):
    """Constant, x(n), x(n - 1) and the 21 unique quadratic monomials of those six."""
    lin = np.concatenate([x[:, n], x[:, n - 1]])
    quad = [lin[i] * lin[j] for i in range(6) for j in range(i, 6)]
    return np.concatenate([[1.0], lin, quad])


def reference_trial(x, warm):
    end = warm + TRAIN
    X = np.array([features(x, n) for n in range(warm - 1, end - 1)])
    Y = (x[:, warm:end] - x[:, warm - 1:end - 1]).T
    A = np.vstack([X, np.sqrt(RIDGE) * np.eye(X.shape[1])])
    B = np.vstack([Y, np.zeros((X.shape[1], 3))])
    W = np.linalg.lstsq(A, B, rcond=None)[0]
    variance = np.var(x[:, :end + LYAP + 1])  # every component pooled, as np.var of the array
    train = np.sqrt(np.mean((Y - X @ W) ** 2) / variance)
    run = x[:, :end].copy()
    for n in range(end - 1, end - 2 + LYAP):
        run = np.hstack([run, (run[:, n] + features(run, n) @ W)[:, None]])
    test = np.sqrt(np.mean((x[:, end - 1:end - 1 + LYAP] - run[:, end - 1:end - 1 + LYAP]) ** 2)
                   / variance)
    return train, test


def test_the_published_protocol_matches_a_numpy_reimplementation(chaostrack_bin, tmp_path):
    trials = 3
    samples = WARMUP + (trials - 1) * TRAIN + TRAIN + LYAP + 1
    r = subprocess.run([chaostrack_bin, "experiment", "ngrc", "--runs", str(trials), "--out",
                        str(tmp_path / "ngrc")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "x the published 0.0015" in r.stdout
    r = subprocess.run([chaostrack_bin, "simulate", "--model", "lorenz", "--initial", INITIAL,
                        "--interval", str(DT), "--duration", f"{(samples - 1) * DT:.3f}",
                        "--integrator", "arkode-bogacki-shampine", "--rtol", "1e-3",
                        "--atol", "1e-6", "--out", str(tmp_path / "sim")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    truth = np.loadtxt(tmp_path / "sim" / "lorenz_truth.csv", delimiter=",", skiprows=1)
    assert truth.shape == (samples, 4)
    x = truth[:, 1:].T
    with open(tmp_path / "ngrc" / "as-published" / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(row["warmup"]) for row in rows] == [5, 15, 25]
    for k, row in enumerate(rows):
        train, test = reference_trial(x, WARMUP + k * TRAIN)
        assert np.isclose(float(row["train_nrmse"]), train, rtol=1e-6), (k, row, train)
        assert np.isclose(float(row["test_nrmse"]), test, rtol=1e-4), (k, row, test)
        assert test < 0.05  # at the published scale, not a forecast that left the attractor
