"""What the behaviour tests of qrecover-sim share (cli_cases.py, cli_cases_robot.py): the
binary, the case and its work folder from the command line, the runner and the check.

  SCRIPT QRECOVER_SIM CASE WORKDIR
"""
import os
import shutil
import subprocess
import sys

BIN, CASE, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(WORK, ignore_errors=True)  # each run starts from nothing a previous one left
os.makedirs(WORK)


def run(*args, expect=0):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=300)
    if expect is not None and (p.returncode == 0) != (expect == 0):
        sys.exit(f"FAIL: {' '.join(args)} exited {p.returncode}, expected "
                 f"{'0' if expect == 0 else 'non-zero'}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def check(cond, message):
    if not cond:
        sys.exit("FAIL: " + message)


def path(name):
    return os.path.join(WORK, name)


def run_case(cases):
    """Runs the case the command line names among `cases` (a module's globals: its case_*)."""
    known = {name[5:]: fn for name, fn in cases.items() if name.startswith("case_")}
    if CASE not in known:
        sys.exit(f"unknown case {CASE}; known: {', '.join(known)}")
    known[CASE]()
    print(f"{CASE}: ok")
