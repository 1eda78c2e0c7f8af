#!/usr/bin/python3
"""Persistence over chaostrack.external/1, for the tests: every horizon is
the last observation; nothing before the first one. Standard library only.
With an argument MODE it misbehaves in one way (see below) at sample AT."""
import json
import signal
import sys
import time

mode = sys.argv[1] if len(sys.argv) > 1 else ""
at = int(sys.argv[2]) if len(sys.argv) > 2 else 0


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


hello = json.loads(sys.stdin.readline())
assert hello["protocol"] == "chaostrack.external" and hello["version"] == 1
if mode == "refuse":
    send({"error": "this test refuses"})
    sys.exit(0)
if mode == "ignore-sigterm":
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
send({"name": "persistence.py", "version": "1"})
print("handshake done", file=sys.stderr, flush=True)
dimension, last, sample = hello["dimension"], None, 0
for line in sys.stdin:
    request = json.loads(line)
    if request["observation"] is not None:
        last = request["observation"]
    if sample == at and mode:
        print(f"misbehaving: {mode} at sample {sample}", file=sys.stderr, flush=True)
        if mode == "sleep":
            time.sleep(30)
        elif mode == "garbage":
            sys.stdout.write("this is not json\n")
            sys.stdout.flush()
        elif mode == "exit":
            sys.exit(3)
        elif mode == "dimension":
            send({"predictions": [{"mean": [0.0]} for _ in request["times"]]})
        elif mode == "nan":
            sys.stdout.write('{"predictions": [{"mean": [NaN, 0, 0]}]}\n')
            sys.stdout.flush()
        elif mode in ("negative", "asymmetric") and last is not None:
            # A covariance no Gaussian has: a negative variance of y, or
            # (x, y) and (y, x) that differ.
            cov = [[1.0, 0.0, 0.0], [0.0, -1.0 if mode == "negative" else 1.0, 0.0],
                   [0.0, 0.0, 1.0]]
            if mode == "asymmetric":
                cov[0][1] = 0.5
            send({"predictions": [{"mean": last, "covariance": cov} for _ in request["times"]]})
        elif mode == "ignore-sigterm":
            pass
        sample += 1
        if mode in ("garbage", "dimension", "nan", "negative", "asymmetric"):
            continue
    sample += 1
    if mode == "ignore-sigterm" and sample > at:
        time.sleep(30)  # never answers again, and ignores SIGTERM
    send({"predictions": None if last is None else [{"mean": last} for _ in request["times"]]})
