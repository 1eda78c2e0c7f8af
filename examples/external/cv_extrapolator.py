#!/usr/bin/python3
"""A constant-velocity extrapolator over chaostrack.external, version 2
(standard library only): the velocity from the two newest observations by
time, each horizon x + v (time - t), and a covariance growing with the
horizon from the parameter `sigma` (m). It takes late measurements: one
that arrives late still counts if it is among the two newest. The
protocol: scenarios/README.md."""
import json
import sys


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()  # one line per answer, at once


hello = json.loads(sys.stdin.readline())
if hello.get("protocol") != "chaostrack.external" or 2 not in hello.get("versions", [1]):
    send({"error": "this predictor speaks chaostrack.external version 2"})
    sys.exit(0)
d = hello["dimension"]
sigma = float(hello["parameters"].get("sigma", 1.0))
send({"name": "cv_extrapolator.py", "version": "2", "protocol_version": 2, "takes": ["late"]})
newest = []  # the two newest (t, position) by time


def observe(t, z):
    global newest
    newest = sorted(newest + [(t, z)])[-2:]


for line in sys.stdin:
    message = json.loads(line)
    if "late" in message:  # before the next request; no answer
        observe(message["late"]["t"], message["late"]["observation"])
        continue
    if message["observation"] is not None:
        observe(message["t"], message["observation"])
    if len(newest) < 2:
        send({"predictions": None})
        continue
    (t0, z0), (t1, z1) = newest
    v = [(b - a) / (t1 - t0) for a, b in zip(z0, z1)]
    out = []
    for time in message["times"]:
        ahead = time - t1
        # Two noisy positions: variance sigma^2 (1 + 2 (ahead / dt)^2 + 2 ahead / dt).
        k = ahead / (t1 - t0)
        var = sigma * sigma * (1 + 2 * k + 2 * k * k)
        out.append({"mean": [z + vi * ahead for z, vi in zip(z1, v)],
                    "covariance": [[var if r == c else 0.0 for c in range(d)] for r in range(d)]})
    send({"predictions": out})
