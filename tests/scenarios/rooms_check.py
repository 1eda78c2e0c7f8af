#!/usr/bin/env python3
"""The scenarios library's rooms: data flows one way.

Reads every source and header under scenarios/<room>/ and each room's
CMakeLists.txt, and fails (exit 1, naming the file and line) where a room
includes or links a room at or above its own level, other than itself, or
where a public header does not open by saying which room it belongs to.
Prints the include drawing it found: room -> the rooms it includes.

usage: rooms_check.py PROJECT_SOURCE_DIR
"""
import pathlib
import re
import sys

# Level of each room; a room may use only rooms of a lower level.
LEVELS = {"metrics": 0, "file": 1, "tracks": 2, "run": 3, "sweeps": 4, "experiments": 4,
          "expectations": 5}
TARGETS = {"metrics": "metrics", "scenario_file": "file", "tracks": "tracks", "run": "run",
           "sweeps": "sweeps", "experiments": "experiments", "expectations": "expectations"}
INCLUDE = re.compile(r'#include\s+"chaostrack/(?:scenarios/(\w+)|(metrics))/')
LINK = re.compile(r"chaostrack::(\w+)")


def main(root):
    scenarios = pathlib.Path(root) / "scenarios"
    problems, edges = [], {room: set() for room in LEVELS}
    for room in LEVELS:
        folder = scenarios / room
        if not folder.is_dir():
            problems.append(f"{folder}: the room is missing")
            continue
        for path in sorted(folder.rglob("*.[ch]pp")):
            text = path.read_text()
            for number, line in enumerate(text.splitlines(), 1):
                m = INCLUDE.match(line.strip())
                if not m:
                    continue
                other = m.group(1) or m.group(2)
                if other not in LEVELS:
                    problems.append(f"{path}:{number}: includes an unknown room '{other}'")
                elif other != room:
                    edges[room].add(other)
                    if LEVELS[other] >= LEVELS[room]:
                        problems.append(f"{path}:{number}: the {room} room includes the {other} "
                                        "room, which is not below it")
            if path.suffix == ".hpp" and "/include/" in str(path):
                second = text.splitlines()[1] if text.count("\n") > 1 else ""
                if not re.match(r"// The [\w ]*room\b", second):
                    problems.append(f"{path}:2: a header opens with the line saying its room "
                                    f"('// The <room> room: ...'), not '{second}'")
        cmake = folder / "CMakeLists.txt"
        for number, line in enumerate(cmake.read_text().splitlines(), 1):
            for target in LINK.findall(line):
                other = TARGETS.get(target)
                if other and other != room and LEVELS[other] >= LEVELS[room]:
                    problems.append(f"{cmake}:{number}: the {room} room links chaostrack::{target},"
                                    " which is not below it")
    for room in sorted(LEVELS, key=LEVELS.get):
        print(f"{room:>12} -> {', '.join(sorted(edges[room], key=LEVELS.get)) or '(nothing)'}")
    for p in problems:
        print(p, file=sys.stderr)
    print(f"rooms: {len(problems)} problem(s)" if problems else "rooms: data flows one way")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
