"""Runs from Python: numpy arrays, metrics equal to the CLI's, Python predictors."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import chaostrack as ct
from conftest import without_timing





@pytest.mark.parametrize("name", ["turn-30-noisy.yaml", "paper-lorenz-x.yaml"])
def test_run_metrics_equal_the_clis_metrics_json(name, shipped, chaostrack_bin, tmp_path):
    # 300 samples: past the Lorenz run's warm-up of 200 (a run that scores
    # nothing fails).
    subprocess.run([chaostrack_bin, "run", str(shipped / name), "--out", str(tmp_path),
                    "--samples", "300", "--no-expect", "--no-video", "--no-plots"], check=True,
                   capture_output=True)
    cli = json.loads((tmp_path / "metrics.json").read_text())
    result = ct.run(ct.load_scenario(str(shipped / name)), samples=300)
    # The CLI was told to check none (--no-expect); Python judges the file's.
    assert cli.pop("expectations") == []
    assert len(result.metrics.pop("expectations")) >= 1
    assert without_timing(result.metrics) == without_timing(cli)


def test_simulate_gives_numpy_arrays_of_the_run(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    series = ct.simulate(s, samples=100)
    assert series.t.dtype == np.float64 and series.t.shape == (100,)
    assert series.truth.dtype == np.float64 and series.truth.shape == (100, 3)
    assert series.measured.shape == (100, 3)
    assert series.measured_valid.dtype == np.bool_ and series.measured_valid.shape == (100,)
    assert not series.measured_valid.all()  # the scenario's dropouts
    assert np.allclose(np.diff(series.t), 0.2)
    run = ct.run(s, samples=100)
    assert np.array_equal(run.series.truth, series.truth)
    assert np.array_equal(run.series.measured_valid, series.measured_valid)


class Hold(ct.Predictor):
    """Persistence in Python: the last valid measurement."""

    def __init__(self):
        self.last = None

    def step(self, t, z, valid, t_next):
        if valid:
            self.last = z.copy()
        return None if self.last is None else self.last


def test_a_python_persistence_equals_the_built_in_one_through_dropouts(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    r = ct.run(s, samples=150, predictors=[{"type": "persistence"}, Hold()])
    assert set(r.predictors) == {"persistence", "Hold"}
    built_in, ours = r.prediction("persistence"), r.prediction("Hold")
    assert np.array_equal(np.isnan(built_in), np.isnan(ours))
    assert np.array_equal(built_in[~np.isnan(built_in)], ours[~np.isnan(ours)])
    m = {p["name"]: p for p in r.metrics["predictors"]}
    assert m["Hold"]["rmse_3d"] == m["persistence"]["rmse_3d"]
    assert np.nanmax(np.abs(r.errors("Hold"))) > 0


class Raises(ct.Predictor):
    def step(self, t, z, valid, t_next):
        if t > 1.0:
            raise ValueError("this predictor gives up")
        return z


class WrongLength(ct.Predictor):
    def step(self, t, z, valid, t_next):
        return [1.0, 2.0]


class NotFinite(ct.Predictor):
    def step(self, t, z, valid, t_next):
        return [float("nan")] * 3


@pytest.mark.parametrize("predictor, message", [
    (Raises(), r"python predictor 'Raises' at sample 6 \(t = 1\.2\d*\): ValueError: this predictor "
               r"gives up"),
    (WrongLength(), r"python predictor 'WrongLength' at sample 0 \(t = 0\): step returned 2 "
                    r"values, expected 3"),
    (NotFinite(), r"step returned a non-finite value \(nan\) for axis 0"),
])
def test_a_python_predictor_that_fails_ends_the_run_with_its_message(predictor, message, shipped):
    s = ct.load_scenario(str(shipped / "straight-level.yaml"))
    with pytest.raises(RuntimeError, match=message):
        ct.run(s, samples=50, predictors=[predictor])


def test_result_write_writes_the_clis_files(shipped, tmp_path):
    r = ct.run(ct.load_scenario(str(shipped / "straight-level.yaml")), samples=50)
    r.write(tmp_path, plots=False, video=False)
    assert json.loads((tmp_path / "metrics.json").read_text()) == r.metrics
    assert (tmp_path / "trajectory.csv").exists() and (tmp_path / "metrics.csv").exists()
    assert "straight-level" in (tmp_path / "report.html").read_text()


def test_sweep_writes_what_the_cli_writes(shipped, chaostrack_bin, tmp_path):
    (tmp_path / "sweep.yaml").write_text(
        f"experiment: sweep\nname: files\nscenarios: [{shipped / 'straight-level.yaml'}]\n"
        "grid: {sigma: [0, 1]}\nseeds: [1, 2]\npredictors: [{type: persistence}]\n"
        "expect: [{predictor: persistence, metric: rmse_3d, max: 100}]\n")
    ct.sweep(tmp_path / "sweep.yaml", threads=1, out=tmp_path / "python")
    subprocess.run([chaostrack_bin, "sweep", str(tmp_path / "sweep.yaml"), "--threads", "1",
                    "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    files = lambda d: sorted(p.name for p in (tmp_path / d).iterdir())
    assert files("python") == files("cli")
    assert {"index.html", "expectations.json", "summary.md"} <= set(files("python"))
    assert any(name.endswith(".png") for name in files("python"))
    assert (json.loads((tmp_path / "python" / "expectations.json").read_text()) ==
            json.loads((tmp_path / "cli" / "expectations.json").read_text()))


class Scaled(ct.Predictor):
    """The last valid measurement times `scale` (scale 1: persistence)."""

    def __init__(self, scale=1.0):
        if scale <= 0:
            raise ValueError(f"scale must be > 0, got {scale}")
        self.scale, self.last = scale, None

    def step(self, t, z, valid, t_next):
        if valid:
            self.last = self.scale * z
        return self.last


ct.register_predictor("py-scaled", Scaled, parameters=["scale"], summary="persistence, scaled")


def test_a_registered_python_type_is_named_in_files_and_swept(shipped, tmp_path):
    assert "py-scaled" in ct.predictor_types()
    s = ct.load_scenario(str(shipped / "straight-level-noisy.yaml"))
    r = ct.run(s, samples=80, predictors=[{"type": "persistence"},
                                          {"type": "py-scaled", "scale": 1.0}])
    assert np.array_equal(r.prediction("persistence"), r.prediction("py-scaled"), equal_nan=True)
    # The parameters in force list the class's keyword defaults, not only the keys given.
    r = ct.run(s, samples=40, predictors=[{"type": "py-scaled"}])
    assert r.metrics["predictors"][0]["parameters"] == {"scale": 1.0}
    with pytest.raises(ct.ScenarioError, match=r"unknown parameter 'scal' \(did you mean "
                                                r"'scale'\?\)"):
        ct.Scenario.from_dict({"source": {"type": "lorenz"}, "name": "x",
                               "predictors": [{"type": "py-scaled", "scal": 2}]})
    with pytest.raises(ct.ScenarioError, match=r"predictor 'py-scaled': ValueError: scale must "
                                                r"be > 0, got -1.0"):
        ct.run(s, samples=20, predictors=[{"type": "py-scaled", "scale": -1}])
    (tmp_path / "sweep.yaml").write_text(
        f"experiment: sweep\nname: py\nscenarios: [{shipped / 'straight-level.yaml'}]\n"
        "grid: {sigma: [0, 1]}\nseeds: [1, 2]\n"
        "predictors: [{type: persistence}, {type: py-scaled, scale: 1}]\n")
    summary = ct.sweep(tmp_path / "sweep.yaml", threads=2, out=tmp_path / "out")
    assert summary["cases"] == summary["completed"] == 8 and summary["failed"] == 0
    curves = {c["predictor"]: c for c in summary["curves"]}
    assert set(curves) == {"persistence", "py-scaled"}
    for a, b in zip(curves["persistence"]["points"], curves["py-scaled"]["points"]):
        assert a["sigma"] == b["sigma"] and a["rmse_median"] == b["rmse_median"]
    assert (tmp_path / "out" / "summary.csv").exists()


def test_the_examples_run(tmp_path):
    examples = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
    env = dict(os.environ)
    family = subprocess.run([sys.executable, str(examples / "turn_family.py"), str(tmp_path)],
                            capture_output=True, text=True, env=env)
    assert family.returncode == 0, family.stderr
    assert (tmp_path / "turn_family.png").stat().st_size > 10000
    imm, ca = (list(map(float, line.split()[1:])) for line in family.stdout.splitlines()[:2])
    assert len(imm) == len(ca) == 6
    mine = subprocess.run([sys.executable, str(examples / "my_predictor.py")],
                          capture_output=True, text=True, env=env)
    assert mine.returncode == 0, mine.stderr
    assert "AlphaBeta" in mine.stdout and "imm" in mine.stdout


def test_sense_applies_the_scenarios_sensor_to_a_truth_as_the_run_does(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    series = ct.simulate(s, samples=120)
    t, measured, valid = ct.sense(s, series.t, series.truth)
    assert measured.shape == (120, 3) and valid.dtype == np.bool_
    assert np.array_equal(valid, series.measured_valid)  # the same seeded streams
    assert np.array_equal(measured[valid], series.measured[valid])
    assert np.all(measured[~valid] == 0)
    # Only the noise: 1 m Gaussian and 2 % outliers of 10 m.
    assert 0.8 < np.median(np.abs(measured[valid] - series.truth[valid])) / 0.6745 < 1.3
    with pytest.raises(ValueError, match=r"truth positions n x 3, got 120 times and 120 x 2"):
        ct.sense(s, series.t, series.truth[:, :2])


def test_runs_in_several_python_threads_keep_their_own_predictors(shipped):
    import threading
    s = ct.load_scenario(str(shipped / "straight-level-noisy.yaml"))
    results, errors = [], []

    def one():
        try:
            results.append(ct.run(s, samples=60, predictors=[Hold(), {"type": "persistence"}]))
        except Exception as e:  # collected: a thread's exception would be lost
            errors.append(e)

    threads = [threading.Thread(target=one) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for r in results:
        assert np.array_equal(r.prediction("Hold"), r.prediction("persistence"), equal_nan=True)


def test_weights_of_a_mixture_and_an_imm_are_probabilities_over_time(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    r = ct.run(s, samples=150, predictors=[
        {"type": "persistence"}, {"type": "imm"},
        {"type": "mixture", "members": [{"type": "cv-kalman"}, {"type": "persistence"}]}])
    labels, w = r.weights("imm")
    assert labels == ["cv", "ct"]
    assert w.shape == (150, 2)
    stated = ~np.isnan(w[:, 0])
    assert stated.sum() >= 140
    assert np.allclose(w[stated].sum(axis=1), 1.0)
    labels, w = r.weights("mixture")
    assert labels == ["cv-kalman", "persistence"]
    assert np.all(w[~np.isnan(w[:, 0])] >= 0)
    assert r.weights("persistence")[1].shape == (150, 0)


class LatestByTime(ct.Predictor):
    """Persistence by the time taken, whatever the order of arrival."""

    def __init__(self):
        self.t, self.z = None, None

    def step(self, t, z, valid, t_next):
        if valid:
            self.t, self.z = t, z.copy()
        return self.z

    def insert(self, t, z):
        if self.t is None or t > self.t:
            self.t, self.z = t, z.copy()


def test_late_measurements_reach_a_python_predictors_insert(shipped):
    s = ct.load_scenario(str(shipped / "random-maneuvers-radar-latency.yaml"))
    r = ct.run(s, samples=150, predictors=[{"type": "persistence"}, LatestByTime(),
                                           Hold()])
    m = {p["name"]: p for p in r.metrics["predictors"]}
    assert m["LatestByTime"]["counters"]["late_inserted"][0] > 100
    assert m["LatestByTime"]["counters"]["late_dropped"] == [0]
    assert np.array_equal(r.prediction("LatestByTime"), r.prediction("persistence"),
                          equal_nan=True)
    # One with the default insert takes none: every late measurement is dropped.
    assert m["Hold"]["counters"]["late_inserted"] == [0]
    assert m["Hold"]["counters"]["late_dropped"][0] == m["LatestByTime"]["counters"][
        "late_inserted"][0]


class HoldWithForecast(Hold):
    """Hold, forecasting the last measurement at every time asked, with a
    covariance of 4 m^2 per axis at the next sample and (1 + h) m^2 ahead."""

    def covariance(self):
        return np.eye(3) * 4.0

    def forecast(self, times):
        if self.last is None:
            return None
        return [{"mean": self.last, "covariance": np.eye(3) * (1.0 + h)}
                for h, _ in enumerate(times, start=1)]


def test_a_python_predictors_forecasts_and_covariances_are_scored(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    r = ct.run(s, samples=150, predictors=[{"type": "persistence"}, HoldWithForecast(),
                                           HoldWithForecast()])
    assert list(r.predictors) == ["persistence", "HoldWithForecast", "HoldWithForecast-2"]
    for h in r.horizons:  # every horizon scored, the built-in persistence's values
        assert np.array_equal(r.prediction("HoldWithForecast", h),
                              r.prediction("persistence", h), equal_nan=True)
    m = {p["name"]: p for p in r.metrics["predictors"]}
    ours = {h["horizon"]: h for h in m["HoldWithForecast"]["horizons"]}
    # NEES at horizon 1 recomputed from the errors: |e|^2 / 4 over the samples
    # its own covariance was kept for (the first; 4 m^2 proves overconfident
    # on this turn and the calibrated region stands in for the rest).
    e = r.errors("HoldWithForecast", 1)[ours[1]["first_scored"]:]
    e = e[~np.isnan(e).any(axis=1)]
    own = ours[1]["consistency"]["own"]["scored"]
    assert 1 <= own < len(e)
    assert ours[1]["consistency"]["shares"]["corrected"] > 0.5
    assert ours[1]["consistency"]["nees"] == pytest.approx(
        np.mean((e[:own] ** 2).sum(axis=1) / 4.0), rel=1e-12)
    # Beyond: the covariance of the forecast's own entry (1 + index) m^2 per axis.
    five = r.errors("HoldWithForecast", 5)[ours[5]["first_scored"]:]
    five = five[~np.isnan(five).any(axis=1)]
    own5 = ours[5]["consistency"]["own"]["scored"]
    assert ours[5]["consistency"]["nees"] == pytest.approx(
        np.mean((five[:own5] ** 2).sum(axis=1) / 2.0), rel=1e-12)


class BadForecast(Hold):
    def forecast(self, times):
        return None if self.last is None else [[1.0, 2.0]] * len(times)


def test_a_wrong_forecast_and_an_unknown_name_say_what_is_wrong(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    with pytest.raises(RuntimeError, match=r"python predictor 'BadForecast' at sample 0 "
                                           r"\(t = 0\), forecast\(\): entry 0 \(t = 1\) must be "
                                           r"3 numbers"):
        ct.run(s, samples=50, predictors=[BadForecast()])
    r = ct.run(s, samples=50, predictors=[Hold()])
    with pytest.raises(KeyError, match=r"no predictor 'x' in this run; its predictors: Hold"):
        r.errors("x")


def test_the_external_example_over_the_protocol_and_in_process_agree_bit_for_bit():
    # examples/python/cv_extrapolator_in_process.py: late measurements,
    # covariances and every horizon, one way through a child process.
    examples = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
    sys.path.insert(0, str(examples))
    try:
        import cv_extrapolator_in_process as twin
    finally:
        sys.path.remove(str(examples))
    r = twin.both(samples=200)
    child, ours = (next(p for p in r.metrics["predictors"] if p["name"] == n)
                   for n in ("over-the-protocol", "in-process"))
    assert child["counters"]["late_inserted"][0] > 100
    assert child["counters"]["late_inserted"] == ours["counters"]["late_inserted"]
    assert [h["horizon"] for h in child["horizons"]] == [1, 5, 25]
    for a, b in zip(child["horizons"], ours["horizons"]):
        assert without_timing(a) == without_timing(b)
        assert a["consistency"]["nees"] > 0  # covariances scored both ways


def test_predictors_keep_the_expectations_on_the_predictors_they_run(shipped):
    s = ct.load_scenario(str(shipped / "turn-30-noisy.yaml"))
    whole = ct.run(s)  # the scenario as shipped: its expectations judged as the CLI does
    assert whole.expectations and whole.passed
    assert {e["predictor"] for e in whole.expectations} == {"imm"}
    kept = ct.run(s, predictors=[{"type": "imm", "measurement_noise": 1.0}, Hold()])
    assert [e["subject"] for e in kept.expectations] == [e["subject"] for e in whole.expectations]
    assert [e["value"] for e in kept.expectations] == [e["value"] for e in whole.expectations]
    gone = ct.run(s, predictors=[Hold()])
    assert gone.expectations == []
    assert any("of 'imm'" in w and "is not checked: predictors= does not run it" in w
               for w in gone.series.warnings), gone.series.warnings


def on_radar_and_gaussian(shipped, predictor_class):
    """One instance run 60 samples under the shipped radar, one under a
    position sensor (the noisy 30-degree turn)."""
    radar, gaussian = predictor_class(), predictor_class()
    ct.run(ct.load_scenario(str(shipped / "random-maneuvers-radar.yaml")), samples=60,
           predictors=[radar])
    ct.run(ct.load_scenario(str(shipped / "turn-30-noisy.yaml")), samples=60,
           predictors=[gaussian])
    return radar, gaussian


def test_a_python_predictor_gets_the_radars_measurement_covariance(shipped):
    class Seen(ct.Predictor):
        def __init__(self):
            self.given = []

        def measurement_covariance(self, R):
            self.given.append(np.array(R))

        def step(self, t, z, valid, t_next):
            return z if valid else None

    radar, gaussian = on_radar_and_gaussian(shipped, Seen)
    assert gaussian.given == []  # a sensor that states none tells none
    assert 40 <= len(radar.given) <= 60  # one per detection (p_D = 0.9)
    for R in radar.given:
        assert R.shape == (3, 3) and np.allclose(R, R.T)
        assert np.linalg.eigvalsh(R).min() > 0
        # Range sigma 5 m: the largest variance is at least 25 m^2 (along the line of sight).
        assert np.linalg.eigvalsh(R).max() >= 25 * 0.99


def test_errors_drop_the_samples_before_first_scored_so_a_naive_rmse_is_the_tools(shipped):
    # At 5 samples ahead the IMM's first rows are forecasts issued in the
    # warm-up; errors() leaves them out by default, so their RMSE is rmse_3d.
    result = ct.run(ct.load_scenario(str(shipped / "turn-30-noisy.yaml")), samples=200)
    imm = next(p for p in result.metrics["predictors"] if p["type"] == "imm")
    for entry in imm["horizons"]:
        e = result.errors(imm["name"], entry["horizon"])
        rows = e[~np.isnan(e).any(axis=1)]
        assert len(rows) == entry["against_truth"]["scored"]
        naive = float(np.sqrt(np.mean(np.sum(rows ** 2, axis=1))))
        assert naive == pytest.approx(entry["against_truth"]["rmse_3d"], rel=1e-12)
        everything = result.errors(imm["name"], entry["horizon"], scored_only=False)
        assert np.isnan(e[:entry["first_scored"]]).all()
        assert (~np.isnan(everything).any(axis=1)).sum() > len(rows)


def test_a_python_predictor_gets_the_radars_raw_readings_with_its_site(shipped):
    class Seen(ct.Predictor):
        def __init__(self):
            self.pairs, self.raw = [], None

        def raw_reading(self, reading):
            self.raw = reading

        def step(self, t, z, valid, t_next):
            if valid:
                self.pairs.append((self.raw, np.array(z)))
            self.raw = None
            return z if valid else None

    radar, gaussian = on_radar_and_gaussian(shipped, Seen)
    assert all(r is None for r, _ in gaussian.pairs)  # a position sensor gives none
    assert 40 <= len(radar.pairs) <= 60
    for r, z in radar.pairs:
        assert list(r["site"]) == [1500, -2500, 0]
        assert r["range_sigma"] == 5 and r["range_rate_sigma"] == 0.5
        assert abs(r["azimuth_sigma"] - 0.1 * np.pi / 180) < 1e-15
        ce = np.cos(r["elevation"])
        p = r["site"] + r["range"] * np.array(
            [ce * np.cos(r["azimuth"]), ce * np.sin(r["azimuth"]), np.sin(r["elevation"])])
        assert np.allclose(p, z, atol=1e-6)  # converted, the reading is the measurement
        assert r["range_rate"] is not None


def test_the_python_ukf_example_equals_the_built_in_cv_ukf():
    examples = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
    sys.path.insert(0, str(examples))
    import radar_ukf  # registers cv-ukf-py
    result = ct.run(ct.load_scenario(str(examples / "far-radar-python.yaml")), samples=150)
    py, built_in = (result.metrics["predictors"][i]["horizons"][0] for i in range(2))
    assert py["against_truth"]["scored"] == built_in["against_truth"]["scored"] > 0
    # The same arithmetic in another order: equal to rounding.
    assert abs(py["against_truth"]["rmse_3d"] / built_in["against_truth"]["rmse_3d"] - 1) < 1e-9
    assert abs(py["consistency"]["nees"] / built_in["consistency"]["nees"] - 1) < 1e-9
