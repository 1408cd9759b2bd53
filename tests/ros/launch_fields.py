#!/usr/bin/python3
"""The launch files' blocks of learner fields, generated from the table of learner fields
(qrecover/config/learner_fields.hpp): roslaunch XML cannot loop over a table, and `name:=value`
on the command line needs each argument declared. `check` fails when a block differs from the
table (ros.launch_arguments runs it); `write` rewrites the blocks (the CMake target
qrecover_launch_fields). Usage: launch_fields.py check|write <package dir> <learner params program>
"""
import os
import subprocess
import sys

BEGIN = "<!-- learner fields: generated from the table of learner fields (launch_fields.py) -->"
END = "<!-- end of learner fields -->"
# Each file's block: the arguments users set, or the node's parameters they reach.
FILES = {
    "launch/magni_learn.launch": "arg",
    "launch/sim_learn.launch": "arg",
    "launch/learner_node.launch.xml": "param",
}
UPDATE = "cmake --build <build> --target qrecover_launch_fields"


def read_fields(program):
    """(parameter, "str" or "-") of every learner field, in the table's order."""
    out = subprocess.run([program], capture_output=True, text=True, check=True, timeout=60)
    return [tuple(line.split()) for line in out.stdout.splitlines() if line.strip()]


def block_lines(kind, fields, indent):
    if kind == "arg":
        return [f'{indent}<arg name="{n}" default=""/>' for n, _ in fields]
    lines = []
    for n, t in fields:
        typed = ' type="str"' if t == "str" else ""
        lines.append(f'{indent}<param name="{n}"{typed} value="$(arg {n})" '
                     f"unless=\"$(eval arg('{n}') == '')\"/>")
    return lines


def render(text, kind, fields, where):
    """`text` with its block rewritten from `fields`; raises ValueError naming `where`."""
    lines = text.split("\n")
    begins = [i for i, line in enumerate(lines) if line.strip() == BEGIN]
    ends = [i for i, line in enumerate(lines) if line.strip() == END]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        raise ValueError(f"{where}: needs one line '{BEGIN}' and, after it, one '{END}'")
    b, e = begins[0], ends[0]
    indent = lines[b][: len(lines[b]) - len(lines[b].lstrip())]
    return "\n".join(lines[: b + 1] + block_lines(kind, fields, indent) + lines[e:])


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("check", "write"):
        sys.exit(__doc__)
    mode, pkg, program = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    fields = read_fields(program)
    failures = []
    for name, kind in FILES.items():
        path = os.path.join(pkg, name)
        with open(path) as f:
            text = f.read()
        try:
            wanted = render(text, kind, fields, name)
        except ValueError as e:
            failures.append(str(e))
            continue
        if mode == "write" and wanted != text:
            with open(path, "w") as f:
                f.write(wanted)
            print(f"wrote {name}")
        elif wanted != text:
            failures.append(f"{name}: the block of learner fields differs from the table; run {UPDATE}")
    for failure in failures:
        print(failure)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
