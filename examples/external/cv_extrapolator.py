#!/usr/bin/python3
"""A constant-velocity extrapolator over chaostrack.external, version 2
(standard library only): the velocity from the two newest observations by
time, each horizon x + v (time - t), and a covariance growing with the
horizon from the parameter `sigma` (m). It takes late measurements: one
that arrives late still counts if it is among the two newest. The
protocol: scenarios/README.md. The arithmetic is the class below, which
examples/python/cv_extrapolator_in_process.py runs in-process: the same
metrics, bit for bit."""
import json
import sys


class CvExtrapolator:
    def __init__(self, sigma):
        self.sigma = sigma
        self.newest = []  # the two newest (t, position) by time

    def observe(self, t, z):
        self.newest = sorted(self.newest + [(t, list(z))])[-2:]

    def predict(self, times):
        """[(mean, variance per axis)] at each time, or None with fewer than two."""
        if len(self.newest) < 2:
            return None
        (t0, z0), (t1, z1) = self.newest
        v = [(b - a) / (t1 - t0) for a, b in zip(z0, z1)]
        out = []
        for time in times:
            ahead = time - t1
            # Two noisy positions: variance sigma^2 (1 + 2 (ahead / dt)^2 + 2 ahead / dt).
            k = ahead / (t1 - t0)
            out.append(([z + vi * ahead for z, vi in zip(z1, v)],
                        self.sigma * self.sigma * (1 + 2 * k + 2 * k * k)))
        return out


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()  # one line per answer, at once


def main():
    hello = json.loads(sys.stdin.readline())
    if hello.get("protocol") != "chaostrack.external" or 2 not in hello.get("versions", [1]):
        send({"error": "this predictor speaks chaostrack.external version 2"})
        return
    d = hello["dimension"]
    model = CvExtrapolator(float(hello["parameters"].get("sigma", 1.0)))
    send({"name": "cv_extrapolator.py", "version": "2", "protocol_version": 2, "takes": ["late"]})
    for line in sys.stdin:
        message = json.loads(line)
        if "late" in message:  # before the next request; no answer
            model.observe(message["late"]["t"], message["late"]["observation"])
            continue
        if message["observation"] is not None:
            model.observe(message["t"], message["observation"])
        predicted = model.predict(message["times"])
        send({"predictions": None if predicted is None else [
            {"mean": mean, "covariance": [[var if r == c else 0.0 for c in range(d)]
                                          for r in range(d)]} for mean, var in predicted]})


if __name__ == "__main__":
    main()
