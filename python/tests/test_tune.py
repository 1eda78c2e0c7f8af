"""ct.tune: the closed form of chaostrack tune's own test (the CV filter on
its own model finds the ratio of its noises by RMSE), and a type registered
in Python tuned like a built-in one."""
import numpy as np
import pytest

import chaostrack as ct

CV_TRUTH = {"name": "cv-truth",
            "source": {"type": "kinematic", "model": "cv", "process_noise": 0.5},
            "sampling": {"interval": 0.5, "samples": 400}, "sensor": {"gaussian": {"sigma": 2.0}},
            "predictors": [{"type": "cv-kalman"}], "metrics": {"warmup": 20}}


def test_tune_finds_the_cv_filters_noise_ratio(tmp_path):
    r = ct.tune(ct.Scenario.from_dict(CV_TRUTH),
                {"type": "cv-kalman", "process_noise": 2.0, "measurement_noise": 0.7},
                ["process_noise", "measurement_noise"], objective="rmse_3d@1",
                train_seeds=range(1, 11), test_seeds=range(11, 17), budget=80, out=tmp_path)
    tuned = {p["key"]: p["tuned"] for p in r["parameters"]}
    assert tuned["process_noise"] / tuned["measurement_noise"] == pytest.approx(0.25, rel=0.2)
    assert len(r["test"]["rmse_3d_tuned"]) == 6 and (tmp_path / "tune.json").exists()
    assert r["evaluations"][r["best"]]["objective"] <= r["evaluations"][0]["objective"]


class Smoothed(ct.Predictor):
    """Exponential smoothing of the position, gain `alpha`."""

    def __init__(self, alpha=0.5):
        self.alpha, self.x = alpha, None

    def step(self, t, z, valid, t_next):
        if valid:
            self.x = z.copy() if self.x is None else self.x + self.alpha * (z - self.x)
        return self.x


def test_a_python_type_is_tuned_like_a_built_in_one():
    ct.register_predictor("smoothed-py", Smoothed, ["alpha"])
    d = dict(CV_TRUTH, sampling={"interval": 0.5, "samples": 120})
    r = ct.tune(ct.Scenario.from_dict(d), {"type": "smoothed-py", "alpha": 0.1}, ["alpha"],
                train_seeds=[1, 2, 3], test_seeds=[4, 5, 6, 7, 8], budget=15,
                bounds={"alpha": (0.01, 1.0)})
    (p,) = r["parameters"]
    # Holding still is worst on a moving target: the gain rises from 0.1.
    assert p["tuned"] > 0.3 and p["lo"] == 0.01 and p["hi"] == 1.0
    assert np.mean(r["test"]["rmse_3d_tuned"]) < np.mean(r["test"]["rmse_3d_given"])


def test_tune_errors_name_the_problem():
    with pytest.raises(ValueError, match="both a training and a test seed"):
        ct.tune(ct.Scenario.from_dict(CV_TRUTH), "cv-kalman", ["process_noise"],
                train_seeds=[1, 2], test_seeds=[2, 3])


def test_the_tune_command_writes_its_files_and_refuses_bad_input(chaostrack_bin, tmp_path):
    import subprocess
    scenario = tmp_path / "cv.yaml"
    scenario.write_text(ct.Scenario.from_dict(CV_TRUTH).to_yaml())
    out = tmp_path / "out"
    r = subprocess.run([chaostrack_bin, "tune", str(scenario), "--predictor",
                        "{type: cv-kalman, process_noise: 2}", "--params",
                        "process_noise,measurement_noise", "--budget", "30", "--train-seeds",
                        "1-5", "--test-seeds", "6-10", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "tune: 10/30 evaluations, objective" in r.stderr and "ETA" in r.stderr  # progress
    tuned = ct.Scenario.from_yaml((out / "tuned.yaml").read_text().replace(
        "- {", "name: t\nsource: {type: kinematic}\npredictors:\n  - {", 1))
    assert tuned.to_dict()["predictors"][0]["type"] == "cv-kalman"
    assert (out / "convergence.png").stat().st_size > 1000 and (out / "tune.json").exists()
    assert "# Objective: rmse_3d@1, the mean over training seeds 1-5." in (
        out / "tuned.yaml").read_text()
    for args, message in [
            (["--params", "colour"], "cv-kalman has no parameter 'colour'"),
            (["--params", "process_noise", "--train-seeds", "1-5", "--test-seeds", "5-9"],
             "seed 5 is both a training and a test seed"),
            (["--params", "process_noise", "--bounds", "process_noise=3:1"],
             "an empty or inverted range"),
            (["--params", "process_noise", "--objective", "rmse_3d@0.3s"],
             "whole number of samples"),
            (["--params", "process_noise", "--train-seeds", "5-1"], "empty or inverted range")]:
        r = subprocess.run([chaostrack_bin, "tune", str(scenario), "--predictor", "cv-kalman",
                            *args, "--out", str(tmp_path / "bad")], capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1
