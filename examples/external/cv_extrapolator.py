#!/usr/bin/python3
"""A constant-velocity extrapolator over chaostrack.external/1 (standard
library only): the velocity from the last two observations, each horizon
x + v (time - t), and a covariance growing with the horizon from the
parameter `sigma` (m). The protocol: scenarios/README.md."""
import json
import sys


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()  # one line per answer, at once


hello = json.loads(sys.stdin.readline())
if hello.get("protocol") != "chaostrack.external" or hello.get("version") != 1:
    send({"error": "this predictor speaks chaostrack.external version 1"})
    sys.exit(0)
d = hello["dimension"]
sigma = float(hello["parameters"].get("sigma", 1.0))
send({"name": "cv_extrapolator.py", "version": "1"})
previous = last = None  # (t, position)
for line in sys.stdin:
    request = json.loads(line)
    t, z = request["t"], request["observation"]
    if z is not None:
        previous, last = last, (t, z)
    if previous is None:
        send({"predictions": None})
        continue
    (t0, z0), (t1, z1) = previous, last
    v = [(b - a) / (t1 - t0) for a, b in zip(z0, z1)]
    out = []
    for time in request["times"]:
        ahead = time - t1
        # Two noisy positions: variance sigma^2 (1 + 2 (ahead / dt)^2 + 2 ahead / dt).
        k = ahead / (t1 - t0)
        var = sigma * sigma * (1 + 2 * k + 2 * k * k)
        out.append({"mean": [z + vi * ahead for z, vi in zip(z1, v)],
                    "covariance": [[var if r == c else 0.0 for c in range(d)] for r in range(d)]})
    send({"predictions": out})
