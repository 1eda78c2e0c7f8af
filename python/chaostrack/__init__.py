"""chaostrack: online trajectory prediction of maneuvering targets.

Scenarios as dicts or YAML (the format of scenarios/README.md), simulation
and runs returning numpy arrays, and predictors written in Python. The C++
underneath runs with the GIL released; a Python predictor takes it for each
step, so Python predictors run one at a time.
"""
import json as _json

import tempfile as _tempfile

from ._chaostrack import (HorizonRun, PredictorRun, RunResult, Scenario, ScenarioError, Series,
                          load_plugin, load_scenario, predictor_types, register_predictor,
                          sense, simulate)
from ._chaostrack import TrackingResult as _TrackingResult
from ._chaostrack import run as _run
from ._chaostrack import sweep as _sweep
from ._chaostrack import tune as _tune

__all__ = ["Predictor", "Result", "Scenario", "ScenarioError", "Series", "load_plugin",
           "load_scenario", "predictor_types", "register_predictor", "run", "sense", "simulate", "sweep", "tune"]


class Predictor:
    """A predictor of your own: override step(t, z, valid, t_next).

    z is a numpy array of the sample's coordinates (meaningful only if valid);
    return the prediction of the target at t_next as a sequence of numbers,
    or None while it cannot predict.

    Optional, each used where present:
      name            its label in the outputs (default: the class's name,
                      then name-2, name-3 for further instances);
      covariance()    after a step that predicted: None or the d x d
                      covariance of that prediction (scored: NEES, coverage,
                      log score);
      forecast(times) after a step that predicted: the predictions at
                      `times` (the run's horizons beyond the next sample,
                      ascending), None, or one entry per time, each a mean
                      (d numbers) or {"mean": ..., "covariance": d x d}
                      (covariances for every time or none); without it only
                      horizon 1 is scored;
      insert(t, z)    a late measurement (below);
      measurement_covariance(R)
                      the d x d covariance of the measurement the next
                      step() or insert() gets, where the sensor states one
                      (a radar's, converted to x, y, z); return False to
                      decline it;
      raw_reading(reading)
                      a radar's own reading of the measurement the next
                      step() or insert() gets: a dict of sensor, site (3
                      numbers), range, azimuth, elevation, range_rate (None
                      where the radar reads none) and range_sigma,
                      azimuth_sigma, elevation_sigma, range_rate_sigma
                      (metres, radians, m/s); called only under a radar
                      (examples/python/radar_ukf.py).
    A value that is not finite, or of the wrong size, ends the run with one
    message naming the predictor, the sample and the method."""

    def step(self, t, z, valid, t_next):
        raise NotImplementedError("a chaostrack.Predictor overrides step(t, z, valid, t_next)")

    def insert(self, t, z):
        """A measurement taken at t (no later than the last step's), arriving
        late under a scenario's sensor latency; it counts from the next step
        on. Return False if you cannot take it (the run counts it in the
        counter late_dropped). This default takes none."""
        return False


class Result:
    """A run: its series, each predictor's predictions per horizon, and its
    metrics as a dict equal to the metrics.json `chaostrack run` writes."""

    def __init__(self, raw):
        self._raw = raw
        self.series = raw.series
        self.horizons = list(raw.horizons)
        self.predictors = {p.name: p for p in raw.predictors}
        self.metrics = _json.loads(raw.metrics_json())
        # The scenario's expect:, judged as `chaostrack run` judges them (of
        # the full run: a samples= run judges a shortened one). With
        # predictors=, those on a predictor it does not run are not checked,
        # and series.warnings says so.
        self.expectations = list(raw.expectations())
        self.passed = all(e["passed"] for e in self.expectations)

    def _run(self, name):
        if name not in self.predictors:
            raise KeyError(f"no predictor {name!r} in this run; its predictors: "
                           f"{', '.join(self.predictors)}")
        return self.predictors[name]

    def prediction(self, name, horizon=1):
        """The predictions of `name` h samples ahead, row k for sample k (NaN where none)."""
        import numpy as np
        for h in self._run(name).horizons:
            if h.horizon == horizon:
                p = np.array(h.prediction, dtype=float)
                p[~h.predicted] = np.nan
                return p
        raise KeyError(f"horizon {horizon} was not scored; scored: {self.horizons}")

    def errors(self, name, horizon=1, scored_only=True):
        """prediction - truth, per sample and axis (NaN where either is missing).
        With scored_only (the default), also NaN before the horizon's
        first_scored sample (the warm-up, and at h > 1 forecasts issued before
        the first scored one-step prediction), so that the RMSE of the rows
        left equals the tool's rmse_3d; scored_only=False keeps them."""
        import numpy as np
        e = self.prediction(name, horizon) - self.series.truth
        e[~self.series.truth_valid] = np.nan
        if scored_only:
            first = next(h.first_scored for h in self._run(name).horizons
                         if h.horizon == horizon)
            e[:first] = np.nan
        return e

    def weights(self, name):
        """(labels, weights) of a mixture's members or an IMM's modes: row k after
        the step on sample k (NaN where none was stated); ([], n x 0) for other types."""
        import numpy as np
        run = self._run(name)
        w = np.array(run.component_weights, dtype=float).reshape(len(self.series.t), -1)
        if w.shape[1]:
            w[~run.component_weights_valid] = np.nan
        return list(run.component_labels), w

    def write(self, directory, plots=True, video=True):
        """metrics.json, metrics.csv, trajectory.csv (and plots, the video)."""
        self._raw.write(str(directory), plots, video)


class TrackingResult:
    """A tracker's run (a scenario with tracker:): each predictor's tracker on
    the same scans. metrics is the dict metrics.json holds; tracks(name),
    detections() and gospa(name) give numpy arrays."""

    def __init__(self, raw):
        self._raw = raw
        self.trackers = list(raw.trackers)
        self.horizons = list(raw.horizons)
        self.interval = raw.interval
        self.metrics = _json.loads(raw.metrics_json())
        self.expectations = self.metrics["expectations"]
        self.passed = all(e["passed"] for e in self.expectations)

    def tracker(self, name):
        """The tracker's metrics (metrics["tracking"]["trackers"] entry) by name."""
        for t in self.metrics["tracking"]["trackers"]:
            if t["name"] == name:
                return t
        raise KeyError(f"no tracker {name!r} in this run; its trackers: {', '.join(self.trackers)}")

    def tracks(self, name):
        """Every track of tracker `name` after every scan: dict of t, track,
        confirmed, hit, estimate (n x 3) and target ('' where none)."""
        return self._raw.tracks(name)

    def detections(self):
        """Every detection: t, position (n x 3), origin (a target id or 'clutter')."""
        return self._raw.detections()

    def gospa(self, name):
        """GOSPA per scan of tracker `name`, its parts and OSPA."""
        return self._raw.gospa(name)

    def write(self, directory, plots=True):
        """What chaostrack run writes for it (metrics.json, tracks.csv, ...)."""
        self._raw.write(str(directory), plots)


def run(scenario, seed=None, predictors=None, samples=None):
    """Runs `scenario` (a Scenario, a dict or a path); predictors= replaces
    its list with dicts ({'type': 'cv-kalman', ...}) and Predictor objects.
    A scenario with tracker: returns a TrackingResult (its predictors by
    type only: each track builds its own)."""
    if isinstance(scenario, dict):
        scenario = Scenario.from_dict(scenario)
    elif not isinstance(scenario, Scenario):
        scenario = load_scenario(str(scenario))
    raw = _run(scenario, seed, list(predictors) if predictors is not None else None, samples)
    return TrackingResult(raw) if isinstance(raw, _TrackingResult) else Result(raw)


def tune(scenario, predictor, params, objective="rmse_3d@1", train_seeds=range(1, 11),
         test_seeds=range(11, 31), split=0.5, algorithm="bobyqa", budget=60, bounds=None,
         out=None):
    """`chaostrack tune` from Python: fits `params` (names) of `predictor` (a
    dict as in a file's list, or a type name) on `scenario`, and returns what
    tune.json holds, as a dict: every evaluation, the parameters given and
    tuned, and the test of both on `test_seeds` (a recorded track: `split`).
    `bounds`: {name: (lo, hi)}. `out`: a folder that also gets tune.json."""
    text = _tune(scenario, predictor, list(params), objective, list(train_seeds),
                 list(test_seeds), float(split), algorithm, int(budget), dict(bounds or {}))
    if out is not None:
        import pathlib
        pathlib.Path(out).mkdir(parents=True, exist_ok=True)
        (pathlib.Path(out) / "tune.json").write_text(text)
    return _json.loads(text)


def sweep(path, threads=0, out=None):
    """Runs a sweep file (scenarios/README.md, "Noise sweeps") into `out`
    (default: a new temporary folder; an earlier run there is resumed) and
    returns its summary as a dict (per curve, the points by sigma). A Python
    predictor in it takes the GIL per step, so those cases run one at a time."""
    out = out if out is not None else _tempfile.mkdtemp(prefix="chaostrack-sweep-")
    return _sweep(str(path), str(out), threads)
