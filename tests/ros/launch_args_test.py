#!/usr/bin/python3
"""Every parameter the nodes read is an argument of the launch files that start them, and each
argument reaches its node's parameter. roslaunch --dump-params resolves the launch files
without starting anything. Usage: launch_args_test.py <package dir> <learner params program>
(the program prints the parameters the learner reads through the table of learner fields,
qrecover/config/learner_fields.hpp: they are not literal in its sources). The launch files'
blocks of learner fields are checked against that table too (launch_fields.py)."""
import os
import re
import subprocess
import sys

import yaml

pkg = os.path.abspath(sys.argv[1])
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import launch_fields  # noqa: E402

learner_fields = [name for name, _ in launch_fields.read_fields(sys.argv[2])]
# The fake Magni's scenario fields (qrecover_sim/scenario.hpp): parameter, flag, JSON key, bounds.
scenario_fields = [line.split("\t") for line in subprocess.run(
    [sys.argv[3]], capture_output=True, text=True, check=True, timeout=60).stdout.splitlines()]


def node_params(*sources):
    """The private parameters the node's sources read (every reader takes pnh and the name)."""
    names = set()
    for source in sources:
        with open(os.path.join(pkg, "src", source)) as f:
            names |= set(re.findall(r'(?:param_or<[^>]*>|_param)\(\s*pnh,\s*"(\w+)"', f.read()))
    return names


learner = node_params("learner_node.cpp", "learner_params.cpp", "magni_robot_io.cpp") | set(learner_fields)
fake = node_params("fake_magni_node.cpp") | {field[0] for field in scenario_fields}
probe = node_params("latency_probe_node.cpp")
assert len(learner_fields) > 30 and len(learner) > 50 and len(fake) > 15 and len(probe) > 8, (
    learner, fake, probe)
assert len(scenario_fields) > 10 and all(len(field) == 4 for field in scenario_fields), scenario_fields
launches = {
    "latency_probe.launch": {"qrecover_latency_probe": probe},
    "magni_learn.launch": {"qrecover_magni_node": learner},
    "sim_learn.launch": {"qrecover_magni_node": learner, "qrecover_fake_magni": fake},
}
# sim_learn.launch: with the fake's localizer (localization_hz given) the learner drives in the
# fake's map_frame over the fake's odometry frame.
derived = {"sim_learn.launch": {("qrecover_magni_node", "odom_frame"): "given_map_frame",
                                ("qrecover_magni_node", "odometry_frame"): "given_odom_frame"}}
env = dict(os.environ, ROS_PACKAGE_PATH=os.path.dirname(pkg))
failures = []
# The generated blocks are what the table says.
if subprocess.run([os.path.join(os.path.dirname(os.path.abspath(__file__)), "launch_fields.py"),
                   "check", pkg, sys.argv[2]]).returncode != 0:
    failures.append("the launch files' blocks of learner fields differ from the table (above)")
for launch, nodes in launches.items():
    names = sorted(set().union(*nodes.values()))
    # A value no default has, per argument; roslaunch drops an undeclared argument silently.
    run = subprocess.run(
        ["roslaunch", "--dump-params", "qrecover_magni", launch] + [f"{n}:=given_{n}" for n in names],
        env=env, capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        failures.append(f"{launch}: roslaunch --dump-params failed: {run.stderr.strip()}")
        continue
    params = yaml.safe_load(run.stdout) or {}
    for node, node_names in nodes.items():
        for name in sorted(node_names):
            got = params.get(f"/{node}/{name}")
            want = derived.get(launch, {}).get((node, name), f"given_{name}")
            if got != want:
                failures.append(f"{launch}: {name}:=given_{name} gives /{node}/{name} = {got!r}")
# docs/magni.md lists every learner field's parameter.
with open(os.path.join(pkg, "..", "..", "docs", "magni.md")) as f:
    docs = f.read()
failures += [f"docs/magni.md does not list the parameter `{n}`" for n in learner_fields
             if f"`{n}`" not in docs]
# docs/simulator.md's table of scenario fields has a row for each with all its names and bounds.
with open(os.path.join(pkg, "..", "..", "docs", "simulator.md")) as f:
    rows = [line for line in f if line.startswith("|")]
for param, flag, json_key, bounds in scenario_fields:
    words = [f"`{param}`", f"`{flag}`", f"`{json_key}`", bounds]
    if not any(all(w in row for w in words) for row in rows):
        failures.append(f"docs/simulator.md has no table row with {', '.join(words)}")
for failure in failures:
    print(failure)
if failures:
    sys.exit(1)
print(f"every argument reaches its node: {len(learner)} learner, {len(fake)} fake Magni and "
      f"{len(probe)} latency probe parameters")
