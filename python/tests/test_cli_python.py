"""The chaostrack command with --python FILE.py: a type a Python file
registers runs in the CLI as a built-in one does, gated by expect:, JUnit
and compare (examples/python/cv_kalman.py, radar-latency-python.yaml)."""
import json
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

import chaostrack as ct
from test_run import without_timing

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
SCENARIO = EXAMPLES / "radar-latency-python.yaml"
FILE = EXAMPLES / "cv_kalman.py"


def cli(bin_, *args):
    return subprocess.run([bin_, *map(str, args)], capture_output=True, text=True, timeout=300)


def test_a_registered_python_type_runs_in_the_cli_as_in_python(chaostrack_bin, tmp_path):
    out, junit = tmp_path / "run", tmp_path / "junit.xml"
    r = cli(chaostrack_bin, "run", SCENARIO, "--python", FILE, "--out", out, "--junit", junit,
            "--no-video", "--no-plots")
    assert r.returncode == 0, r.stdout + r.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    # The resolved scenario and metrics.json say where its Python types came from.
    source = str(pathlib.Path(FILE).resolve())
    assert metrics["python_files"] == [source]
    lines = (out / "scenario.resolved.yaml").read_text().splitlines()
    assert f"# its predictor types come from Python files: run it with --python {source}" in lines
    mine = next(p for p in metrics["predictors"] if p["name"] == "cv-kalman-py")
    assert [h["horizon"] for h in mine["horizons"]] == [1, 5, 25]
    assert all(h["consistency"]["own"]["against"] == "the truth" for h in mine["horizons"])  # its own
    calibrated = next(p for p in metrics["predictors"] if p["name"] == "cv-kalman-py-calibrated")
    assert all(h["consistency"]["calibrated"]["against"] == "the measurement (calibrated region)"
               and h["consistency"]["own"] is None and h["consistency"]["nees"] is None
               for h in calibrated["horizons"])
    assert mine["counters"]["late_inserted"][0] > 100  # late measurements taken
    # JUnit: one case per predictor run and per expectation, none failed.
    suite = ET.parse(junit).getroot()
    cases = [c.get("name") for c in suite.iter("testcase")]
    assert "run cv-kalman-py" in cases and "run cv-kalman-py-calibrated" in cases
    # Four runs; the four on type cv-kalman-py judge both of its entries, and three more.
    assert len(cases) == 4 + 2 * 4 + 3
    assert suite.get("failures") == "0" and suite.get("errors") == "0"

    # In-process: the same file imported registers the type in the module;
    # the same metrics bit for bit (timings apart).
    sys.path.insert(0, str(EXAMPLES))
    try:
        import cv_kalman  # noqa: F401  (registers cv-kalman-py)
    finally:
        sys.path.remove(str(EXAMPLES))
    here = ct.run(ct.load_scenario(str(SCENARIO))).metrics
    assert without_timing(here["predictors"]) == without_timing(metrics["predictors"])

    # compare: the same run again is no regression; a worse setting is (exit 3).
    again = tmp_path / "again"
    assert cli(chaostrack_bin, "run", SCENARIO, "--python", FILE, "--out", again,
               "--no-video", "--no-plots", "--no-report").returncode == 0
    assert cli(chaostrack_bin, "compare", out, again).returncode == 0
    worse_yaml = tmp_path / "worse.yaml"
    worse_yaml.write_text(SCENARIO.read_text().replace(
        "{type: cv-kalman-py, process_noise: 3.0", "{type: cv-kalman-py, process_noise: 0.3"))
    worse = tmp_path / "worse"
    r = cli(chaostrack_bin, "run", worse_yaml, "--python", FILE, "--out", worse, "--no-expect",
            "--no-video", "--no-plots", "--no-report")
    assert r.returncode == 0, r.stderr
    r = cli(chaostrack_bin, "compare", worse, out)  # NEW_DIR BASE_DIR
    assert r.returncode == 3 and "cv-kalman-py" in r.stdout, r.stdout + r.stderr


def test_the_python_filter_is_a_kalman_filter():
    # One update by hand: prior x = 0, P = diag(4 I, 9 I), z = (2, 0, 0), R = I.
    sys.path.insert(0, str(EXAMPLES))
    try:
        from cv_kalman import CvKalmanPy
    finally:
        sys.path.remove(str(EXAMPLES))
    x, P = CvKalmanPy._update(np.zeros(6), np.diag([4.0] * 3 + [9.0] * 3),
                              np.array([2.0, 0, 0]), np.eye(3))
    assert np.allclose(x, [1.6, 0, 0, 0, 0, 0])  # K = 4 / 5
    assert np.allclose(np.diag(P), [0.8] * 3 + [9.0] * 3)  # (1 - K)^2 4 + K^2 = 0.8
    f = CvKalmanPy(process_noise=2.0)
    x, P = f._advance(np.array([0, 0, 0, 1.0, 0, 0]), np.zeros((6, 6)), 0.5)
    assert np.allclose(x[:3], [0.5, 0, 0])
    assert np.isclose(P[0, 0], 4 * 0.125 ** 2) and np.isclose(P[0, 3], 4 * 0.125 * 0.5)


def test_python_file_errors_name_the_file_and_line(chaostrack_bin, tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import chaostrack as ct\nx = 1\ny = undefined_name\n")
    r = cli(chaostrack_bin, "run", SCENARIO, "--python", bad, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert r.stderr.strip() == (f"chaostrack run: --python {bad}, line 3: "
                                "NameError: name 'undefined_name' is not defined")
    assert not (tmp_path / "o").exists()
    r = cli(chaostrack_bin, "sweep", "x.yaml", "--python", tmp_path / "none.py")
    assert r.returncode == 2 and "none.py: no such file" in r.stderr
    # Without the file, the type is unknown: a scenario error naming it (exit 2).
    r = cli(chaostrack_bin, "run", SCENARIO, "--out", tmp_path / "o", "--no-video")
    assert r.returncode == 2 and "cv-kalman-py" in r.stderr


def test_the_predictors_command_lists_a_python_files_types(chaostrack_bin):
    r = cli(chaostrack_bin, "predictors", "cv-kalman-py", "--python", FILE)
    assert r.returncode == 0, r.stderr
    for key in ("process_noise", "measurement_noise", "initial_speed", "kept"):
        assert f"`{key}`" in r.stdout


def test_a_python_file_runs_as_a_module_named_after_its_stem(chaostrack_bin, tmp_path):
    # Its `if __name__ == "__main__":` code (a script's demo) does not run.
    f = tmp_path / "my_types.py"
    f.write_text('print("loaded as", __name__)\n'
                 'if __name__ == "__main__":\n    raise SystemExit(5)\n')
    r = cli(chaostrack_bin, "predictors", "--python", f)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == "loaded as my_types"
