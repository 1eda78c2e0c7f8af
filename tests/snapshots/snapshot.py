#!/usr/bin/python3
"""Snapshot tests of every seeded output: each shipped scenario (cut short),
the experiments at a few runs and each shipped sweep at a few cases are run,
and what they write is compared with a stored snapshot, value by value.

  snapshot.py check  --bin build/release/tools/chaostrack --tiles TILES --toolchain "GNU 12.2.0"
  snapshot.py update --bin build/release/tools/chaostrack --tiles TILES --toolchain "GNU 12.2.0"

(TILES: the image_tiles helper the build makes, build/release/tests/snapshot_image_tiles.)
check: exit 0 if every value matches, 1 with the first values that differ
(file, path, stored, now). Values must match bit for bit when the toolchain
is the one the snapshot was written with, else within 1e-9 relative (and
1e-12 absolute near zero). Timings are left out. Images (the plots and
video stills, as 64-pixel tiles: a hash and the mean colour) and the
Markdown tables, whose numbers are rounded for reading, are checked on the
snapshot's toolchain only: elsewhere a last-bit difference may move a pixel
or flip a rounded digit, and they are skipped with a line saying so. update: writes the
snapshot anew and prints which values moved and by how much; use it when a
change of results is meant, and say why in the commit.
Standard library only; the snapshot is tests/snapshots/data/*.json.gz."""
import argparse
import csv
import gzip
import io
import json
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
RELATIVE, ABSOLUTE = 1e-9, 1e-12
# Wall times and what is derived from them: never part of a result.
TIMING = re.compile(r"(^|_)(time|times|seconds|us|ms|step_us|step_time_us|forecast_time_us)($|_)")


def cases():
    """(name, chaostrack arguments, files kept) of every snapshot case."""
    shipped = SOURCE / "scenarios" / "shipped"
    out = []
    for path in sorted(shipped.glob("*.yaml")):
        text = path.read_text()
        warmup = int(m.group(1)) if (m := re.search(r"warmup:\s*(\d+)", text)) else 0
        samples = max(120, warmup + 80)  # past the warm-up: a run scoring nothing fails
        out.append((f"run-{path.stem}",
                    ["run", str(path), "--samples", str(samples), "--no-video", "--no-plots",
                     "--no-report", "--no-expect"], ["metrics.json", "trajectory.csv"]))
    experiments = shipped / "experiments"
    # Table 3's predictors state no covariance of their own: their calibrated
    # regions have no NEES, so no anees.png.
    for which, runs, anees in [("table3", 2, []), ("table4", 2, ["anees.png"])]:
        out.append((f"experiment-{which}", ["experiment", which, "--runs", str(runs)],
                    ["summary.csv", "horizons.csv", "table.csv", "table.md"] + anees))
    out.append(("experiment-identification", ["experiment", "identification", "--runs", "2"],
                ["*.csv"]))
    out.append(("experiment-ngrc", ["experiment", "ngrc"], ["*.csv"]))
    for m in ("cv", "ca"):
        out.append((f"experiment-consistency-{m}",
                    ["experiment", "comparison", str(experiments / f"consistency-{m}.yaml"),
                     "--runs", "5"], ["horizons.csv", "anees.csv", "table.md", "anees.png"]))
    # The pictures: every plot but step_time.png (wall times), and video stills,
    # of a 3-D run with an IMM (modes' weights, NEES), a one-axis run (Lorenz
    # x) and a mixture whose members also run alone (their colours).
    plots = ["*.png"]
    for stem, samples, frames in [("turn-60-noisy", 150, "0,20,40,75,149"),
                                  ("paper-lorenz-x", 260, "5,150,259")]:
        out.append((f"images-{stem}",
                    ["run", str(shipped / f"{stem}.yaml"), "--samples", str(samples), "--no-video",
                     "--no-report", "--no-expect", "--video-frames", frames], plots))
    out.append(("images-mixture",
                ["run", str(Path(__file__).resolve().parent / "mixture.yaml"), "--no-video",
                 "--no-report", "--no-expect", "--video-frames", "60,119"], plots))
    for path in sorted((shipped / "sweeps").glob("*.yaml")):
        # The first cases with their summary, and every 40th case (all predictors).
        out.append((f"sweep-{path.stem}",
                    ["sweep", str(path), "--limit", "24", "--threads", "1"],
                    ["results.jsonl", "summary.csv", "summary.md", "*.png"]))
        out.append((f"sweep-{path.stem}-every-40th",
                    ["sweep", str(path), "--shard", "0/40", "--threads", "1", "--no-plots"],
                    ["results.shard-0-of-40.jsonl"]))
    return out


def without_timings(value):
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if not TIMING.search(k)}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def markdown_without_timings(text):
    """Markdown as lines, with the cells of a table's wall-time columns (a
    header naming a time) blanked."""
    lines, timing = [], set()
    for line in text.splitlines():
        if not line.startswith("|"):
            timing = set()
            lines.append(line)
            continue
        cells = line.strip().strip("|").split("|")
        if not timing and not lines[-1].startswith("|"):  # a table's header row
            timing = {i for i, c in enumerate(cells) if "time" in c.lower()} or {-1}
        lines.append("|".join("" if i in timing else c for i, c in enumerate(cells)))
    return lines


# Checked on the snapshot's toolchain only (see the top).
EXACT_ONLY = (".png", ".md")


def read_file(path, tiles):
    """A file as JSON-ready data: JSON as is, JSON lines as a list, CSV as rows of
    cells, Markdown as lines, an image as its tiles."""
    if path.suffix == ".png":
        done = subprocess.run([tiles, str(path)], capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"snapshot: {tiles} {path}: {done.stderr.strip()}")
        return json.loads(done.stdout)
    text = path.read_text()
    if path.suffix == ".md":
        return markdown_without_timings(text)
    if path.suffix == ".json":
        return without_timings(json.loads(text))
    if path.suffix == ".jsonl":
        return [without_timings(json.loads(line)) for line in text.splitlines() if line.strip()]
    rows = list(csv.reader(io.StringIO(text)))
    keep = [i for i, h in enumerate(rows[0]) if not TIMING.search(h)] if rows else []
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def run_case(binary, tiles, name, args, files, work):
    out = work / name
    done = subprocess.run([binary, *args, "--out", str(out)], capture_output=True, text=True)
    if done.returncode not in (0, 3):  # 3: an expectation failed on a shortened run
        raise SystemExit(f"snapshot {name}: chaostrack {' '.join(args)} exited "
                         f"{done.returncode}: {done.stderr.strip()[-2000:]}")
    found = {}
    for f in files:
        matches = sorted(out.rglob(f))
        if not matches:
            raise SystemExit(f"snapshot {name}: it wrote no {f}")
        for path in matches:
            if path.name != "step_time.png":  # wall times
                found[str(path.relative_to(out))] = read_file(path, tiles)
    return found


def leaves(value, path=""):
    if isinstance(value, dict):
        for k in sorted(value):
            yield from leaves(value[k], f"{path}.{k}" if path else k)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from leaves(v, f"{path}[{i}]")
    else:
        yield path, value


def number(v):
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, (int, float)):
        return float(v)
    try:
        return float(v)
    except ValueError:
        return None


def differences(stored, now, exact):
    """(path, stored, now, relative change) of every value that differs."""
    a, b = dict(leaves(stored)), dict(leaves(now))
    out = []
    for path in sorted(set(a) | set(b)):
        x, y = a.get(path, "<absent>"), b.get(path, "<absent>")
        if x == y:
            continue
        nx, ny = number(x), number(y)
        if nx is not None and ny is not None and math.isfinite(nx) and math.isfinite(ny):
            change = abs(ny - nx) / max(abs(nx), ABSOLUTE)
            if exact or abs(ny - nx) > max(RELATIVE * abs(nx), ABSOLUTE):
                out.append((path, x, y, change))
        else:
            out.append((path, x, y, math.inf))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mode", choices=["check", "update"])
    parser.add_argument("--bin", required=True, help="the chaostrack executable")
    parser.add_argument("--tiles", required=True, help="the image_tiles helper")
    parser.add_argument("--toolchain", required=True, help="compiler id and version")
    parser.add_argument("--only", default="", help="cases whose name contains this")
    o = parser.parse_args()
    DATA.mkdir(exist_ok=True)
    failed = moved = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, args, files in cases():
            if o.only not in name:
                continue
            now = run_case(o.bin, o.tiles, name, args, files, Path(tmp))
            stored_path = DATA / f"{name}.json.gz"
            stored = (json.loads(gzip.decompress(stored_path.read_bytes()))
                      if stored_path.exists() else None)
            if o.mode == "update":
                if stored is not None:
                    diff = differences(stored["files"], now, exact=True)
                    moved += len(diff)
                    if diff:
                        worst = sorted(diff, key=lambda d: -d[3])
                        print(f"{name}: {len(diff)} values moved; the largest:")
                        for path, x, y, change in worst[:8]:
                            how = f" ({change:.3g} relative)" if math.isfinite(change) else ""
                            print(f"  {path}: {x} -> {y}{how}")
                else:
                    print(f"{name}: new")
                blob = json.dumps({"toolchain": o.toolchain, "args": args, "files": now},
                                  sort_keys=True, separators=(",", ":"))
                stored_path.write_bytes(gzip.compress(blob.encode(), mtime=0))
                continue
            if stored is None:
                print(f"FAIL {name}: no snapshot ({stored_path.name}); run snapshot.py update")
                failed += 1
                continue
            exact = stored["toolchain"] == o.toolchain
            skipped = [] if exact else [f for f in stored["files"] if f.endswith(EXACT_ONLY)]
            if skipped:
                print(f"     {name}: {len(skipped)} images and Markdown tables not checked: "
                      f"written on {stored['toolchain']}, this is {o.toolchain}")
                for f in skipped:
                    stored["files"].pop(f)
                    now.pop(f, None)
            diff = differences(stored["files"], now, exact)
            if diff:
                failed += 1
                print(f"FAIL {name}: {len(diff)} values differ "
                      f"({'bit for bit' if exact else f'beyond {RELATIVE:g} relative'}); the first:")
                for path, x, y, change in diff[:10]:
                    print(f"  {path}: stored {x}, now {y}")
            else:
                print(f"ok   {name} ({'bit for bit' if exact else f'within {RELATIVE:g}'})")
    if o.mode == "update":
        print(f"snapshots written to {DATA}; {moved} values moved")
        return 0
    print(f"snapshots: {'all match' if not failed else f'{failed} case(s) differ'}; to accept "
          f"an intended change: tests/snapshots/snapshot.py update --bin ... --toolchain ...")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
