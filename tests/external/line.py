#!/usr/bin/python3
"""A line through the last two observations, extrapolated to each time the
run sends, over chaostrack.external/1: for the tests, which compute the same
line in-process, so a wrong time sent shows as a wrong prediction. Nothing
until two observations have arrived. Standard library only."""
import json
import sys


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


hello = json.loads(sys.stdin.readline())
assert hello["protocol"] == "chaostrack.external" and hello["version"] == 1
send({"name": "line.py", "version": "1"})
seen = []  # (t, observation) of the last two observations
for line in sys.stdin:
    request = json.loads(line)
    if request["observation"] is not None:
        seen = (seen + [(request["t"], request["observation"])])[-2:]
    if len(seen) < 2:
        send({"predictions": None})
        continue
    (ta, a), (tb, b) = seen
    send({"predictions": [{"mean": [bv + (bv - av) / (tb - ta) * (time - tb) for av, bv in zip(a, b)]}
                          for time in request["times"]]})
