"""Every CSV the project writes has one header and fixed fields:
each file read with Python's csv module, every row as long as its header."""
import csv
import subprocess


def check_csv_files(root):
    files = sorted(root.rglob("*.csv"))
    assert files, f"no CSV under {root}"
    for path in files:
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
        assert rows, f"{path} is empty"
        width = len(rows[0])
        ragged = [i + 1 for i, row in enumerate(rows) if len(row) != width]
        assert not ragged, f"{path}: lines {ragged[:5]} do not have the header's {width} fields"
    return {path.name for path in files}


def run(args):
    done = subprocess.run(args, capture_output=True, text=True)
    # 3: an expectation failed on the shortened runs, which is not what this checks.
    assert done.returncode in (0, 3), done.stderr
    return done


def test_a_suite_of_one_and_three_axis_runs_writes_csvs_of_fixed_fields(shipped, chaostrack_bin,
                                                                         tmp_path):
    names = ["paper-lorenz-x.yaml", "turn-30-noisy.yaml", "recorded-flight.yaml"]
    run([chaostrack_bin, "run", *[str(shipped / n) for n in names], "--out", str(tmp_path),
         "--no-video", "--no-plots", "--samples", "300"])  # past the Lorenz warm-up of 200
    written = check_csv_files(tmp_path)
    assert {"summary.csv", "metrics.csv", "trajectory.csv"} <= written
    with open(tmp_path / "summary.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    lorenz = [r for r in rows if r["scenario"] == "paper-lorenz-x"]
    assert lorenz and all(r["rmse_y"] == "" and r["rmse_z"] == "" for r in lorenz)


def test_simulate_and_sweep_csvs_have_fixed_fields(shipped, chaostrack_bin, tmp_path):
    run([chaostrack_bin, "simulate", "--model", "uav3dof", "--out", str(tmp_path / "sim"),
         "--schedule", "level:10", "--dropout-prob", "0.2", "--dropout-burst", "2"])
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"experiment: sweep\nname: csv\nscenarios: [{shipped / 'turn-30.yaml'}]\n"
                     "grid: {sigma: [0, 1]}\nseeds: [1, 2]\n"
                     "predictors: [{type: persistence}, {type: cv-kalman}]\n")
    run([chaostrack_bin, "sweep", str(sweep), "--out", str(tmp_path / "sweep"), "--no-plots"])
    written = check_csv_files(tmp_path)
    assert {"uav3dof_truth.csv", "uav3dof_measurements.csv", "summary.csv"} <= written


def test_experiment_csvs_have_fixed_fields(shipped, chaostrack_bin, tmp_path):
    run([chaostrack_bin, "experiment", "identification", "--runs", "1", "--out",
         str(tmp_path / "identification")])
    comparison = tmp_path / "comparison.yaml"
    comparison.write_text(f"experiment: comparison\nname: csv\nscenario: {shipped / 'paper-lorenz-x.yaml'}\n"
                          "runs: 2\nseed: 1\npredictors: [{type: persistence}, {type: ca-kalman}]\n")
    run([chaostrack_bin, "experiment", "comparison", str(comparison), "--out",
         str(tmp_path / "comparison")])
    written = check_csv_files(tmp_path)
    assert {"table1.csv", "table.csv", "summary.csv", "horizons.csv"} <= written
