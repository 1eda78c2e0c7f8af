#!/usr/bin/python3
"""The coverage of calibrated 95 % regions (predictor/calibration), every
predictor under `calibrate:`, at horizons 1, 5 and 25: on every shipped
noisy scenario of 300 samples or more, and on IGC flight logs if given.
A measurement, not a test (minutes on 2 cores):

    PYTHONPATH=build/release/python /usr/bin/python3 tests/calibration/coverage_table.py \\
        [--flights ../shared/data/real-flights] [--method aci] [--gamma 0.05] [--window 200]

Prints a Markdown table of coverage_95 per predictor and horizon, and the
share of cells within [0.94, 0.96]."""
import argparse
import pathlib

import chaostrack as ct

ROOT = pathlib.Path(__file__).resolve().parents[2]
HORIZONS = [1, 5, 25]


def calibrated(d, calibrate, predictors=None):
    d = dict(d)
    if predictors is not None:
        d["predictors"] = predictors
    d["predictors"] = [dict(p, calibrate=calibrate) for p in d["predictors"]]
    d["metrics"] = dict(d.get("metrics", {}), horizons=HORIZONS)
    d.pop("expect", None)
    return d


def noisy(d):
    sensor = d.get("sensor", {})
    g = sensor.get("gaussian", {})
    def positive(v):
        return any(float(x) > 0 for x in (v if isinstance(v, list) else [v]))
    return "radar" in sensor or any(positive(v) for k, v in g.items() if k.startswith("sigma"))


def rows(scenario):
    r = ct.run(scenario)
    out = []
    for p in r.metrics["predictors"]:
        cells = []
        for h in p["horizons"]:
            c = h.get("consistency") or {}
            cells.append(c.get("coverage_95"))
        out.append((p["name"], cells))
    return len(r.series.t), out


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--flights", type=pathlib.Path)
    a.add_argument("--method", default="aci")
    a.add_argument("--gamma", type=float, default=0.1)  # the defaults of calibrate:
    a.add_argument("--window", type=int, default=200)
    a.add_argument("--only", help="scenario names containing this")
    o = a.parse_args()
    calibrate = {"coverage": 0.95, "window": o.window, "method": o.method, "gamma": o.gamma}
    runs = []
    for f in sorted((ROOT / "scenarios" / "shipped").glob("*.yaml")):
        d = ct.load_scenario(str(f)).to_dict()
        if o.only and o.only not in d["name"]:
            continue
        if noisy(d):
            runs.append((d["name"], ct.Scenario.from_dict(calibrated(d, calibrate),
                                                         str(f.parent))))
    if o.flights:
        every = [{"type": t} for t in sorted(ct.predictor_types())
                 if t not in ("external", "python") and not t.startswith("cv-kalman-py")]
        for f in sorted(o.flights.glob("*.igc")):
            d = {"name": f.stem, "source": {"type": "igc", "file": str(f), "altitude": "gps"},
                 "sampling": {"interval": 1}, "metrics": {"warmup": 100}}
            runs.append((f.stem, ct.Scenario.from_dict(calibrated(d, calibrate, every))))
    print("| scenario | samples | predictor | " + " | ".join(f"h = {h}" for h in HORIZONS) + " |")
    print("|---|---|---|" + "---|" * len(HORIZONS))
    inside = total = 0
    for name, s in runs:
        n, table = rows(s)
        if n < 300:
            continue
        for predictor, cells in table:
            text = []
            for c in cells:
                if c is None:
                    text.append("none")
                    total += 1
                    continue
                total += 1
                inside += 0.94 <= c <= 0.96
                text.append(f"{c:.3f}" if 0.94 <= c <= 0.96 else f"**{c:.3f}**")
            print(f"| {name} | {n} | {predictor} | " + " | ".join(text) + " |", flush=True)
    print(f"\n{inside} of {total} cells within [0.94, 0.96] ({o.method}, gamma {o.gamma}, "
          f"window {o.window})")


if __name__ == "__main__":
    main()
