#!/usr/bin/python3
"""For the protocol tests: writes every message it receives, one JSON line
each, to the file in parameters.log, and answers with the protocol version,
"takes" and "horizons" of its parameters (version 1: none of them). It
predicts the last observation it was given (on time or late) at every time
asked. With parameters.fork it first starts a grandchild that sleeps for
an hour, its pid written to the log as {"grandchild": pid}. Standard
library only."""
import json
import os
import subprocess
import sys

hello = json.loads(sys.stdin.readline())
p = hello["parameters"]
log = open(p["log"], "w")


def record(obj):
    log.write(json.dumps(obj) + "\n")
    log.flush()


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


record(hello)
if p.get("fork"):
    sleeper = subprocess.Popen(["sleep", "3600"], stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    record({"grandchild": sleeper.pid})
answer = {"name": "recorder.py", "version": "1"}
if int(p.get("protocol_version", 1)) >= 2:
    answer["protocol_version"] = int(p["protocol_version"])
    answer["takes"] = p.get("takes", [])
    if "horizons" in p:
        answer["horizons"] = [int(h) for h in p["horizons"]]
send(answer)
last = None
for line in sys.stdin:
    message = json.loads(line)
    record(message)
    if "late" in message:  # no answer: the next request follows
        last = message["late"]["observation"]
        continue
    if message["observation"] is not None:
        last = message["observation"]
    send({"predictions": None if last is None
          else [{"mean": last} for _ in message["times"]]})
