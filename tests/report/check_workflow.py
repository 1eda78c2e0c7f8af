"""examples/ci/chaostrack.yml cannot run here: check that it parses as a
GitHub Actions workflow, that the files it runs exist, and that every
chaostrack command in it exists with every option it passes.

usage: check_workflow.py SOURCE_DIR path/to/chaostrack
"""
import os
import re
import shlex
import subprocess
import sys

import yaml


def main():
    source, chaostrack = sys.argv[1], sys.argv[2]
    path = os.path.join(source, "examples", "ci", "chaostrack.yml")
    with open(path) as f:
        workflow = yaml.safe_load(f)
    failures = []
    # PyYAML reads the key `on` as True (YAML 1.1); GitHub reads it as "on".
    if not ({"on", True} & set(workflow)) or "jobs" not in workflow:
        failures.append("not a workflow: needs on and jobs")
    commands = 0
    for job_name, job in workflow.get("jobs", {}).items():
        steps = job.get("steps", [])
        if not steps:
            failures.append(f"job {job_name} has no steps")
        for step in steps:
            if not ("uses" in step) ^ ("run" in step):
                failures.append(f"step {step.get('name')}: needs exactly one of uses and run")
            if "run" not in step:
                continue
            text = step["run"].replace("\\\n", " ")
            for line in text.splitlines():
                line = re.sub(r"\$\{\{[^}]*\}\}", "X", line)
                for command in re.split(r"&&|\|\||;|\|", line):
                    words = shlex.split(command)
                    if not words or words[0] in ("cat", "exit", "echo"):
                        continue
                    program = words[0]
                    if program == "./quickstart":
                        if not os.access(os.path.join(source, "quickstart"), os.X_OK):
                            failures.append("./quickstart is not executable")
                        if words[1] != "run":
                            failures.append(f"./quickstart {words[1]}: only run and test exist")
                        sub, options = "run", words[2:]
                    elif program.endswith("tools/chaostrack"):
                        sub, options = words[1], words[2:]
                    else:
                        failures.append(f"unknown program {program} in: {command.strip()}")
                        continue
                    commands += 1
                    helptext = subprocess.run([chaostrack, sub, "--help"], capture_output=True,
                                              text=True)
                    if helptext.returncode != 0:
                        failures.append(f"chaostrack {sub} does not exist")
                        continue
                    for option in options:
                        if option.startswith("--"):
                            name = option.split("=")[0]
                            if not re.search(rf"(^|\s){re.escape(name)}(\s|$)", helptext.stdout,
                                             re.M):
                                failures.append(f"chaostrack {sub} has no option {name}")
    if commands < 2:
        failures.append(f"only {commands} chaostrack command(s) found")
    for f in failures:
        print("FAIL", f)
    print(f"examples/ci/chaostrack.yml: {commands} commands checked, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
