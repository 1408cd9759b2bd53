#!/usr/bin/env python3
"""Regenerates the results section of docs/performance.md from benchmark JSON.

Usage: report.py BENCHMARKS_JSON EXPERIMENT_JSON BUILD_DIR DOC

Only the text between the markers `<!-- results:begin -->` and `<!-- results:end -->` is
rewritten; the prose around it is kept. The document is replaced atomically.
"""

import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

BEGIN = "<!-- results:begin -->"
END = "<!-- results:end -->"
STEP_TARGET = 1.15


def fail(message):
    sys.exit(f"report.py: {message}")


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"cannot read {path}: {e}")


def medians(bench):
    """name -> {cpu, real, verified, counters} from the *_median aggregates."""
    out = {}
    errors = []
    cv = {}
    for b in bench["benchmarks"]:
        if b.get("error_occurred"):
            errors.append(f"{b['name']}: {b.get('error_message', '?')}")
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "cv":
            cv[b["run_name"]] = b["cpu_time"]
        if b.get("run_type") != "aggregate" or b.get("aggregate_name") != "median":
            continue
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
        out[b["run_name"]] = {
            "family": b.get("family_index", len(out)),
            "cpu": b["cpu_time"] * scale,
            "real": b["real_time"] * scale,
            "verified": b.get("verified", 0) == 1,
            "counters": b,
        }
    if errors:
        fail("benchmarks failed their checks:\n  " + "\n  ".join(errors))
    for name, r in out.items():
        r["cv"] = cv.get(name)
    if not out:
        fail("no median aggregates in the benchmark JSON (run with --benchmark_repetitions=5)")
    return out


def raw_partner(name):
    """BM_LibraryStep/10x9/uniform[/dynamic] -> BM_RawStep/10x9/uniform."""
    if not name.startswith("BM_Library"):
        return None
    partner = "BM_Raw" + name[len("BM_Library"):]
    return re.sub(r"/(fixed|dynamic)$", "", partner)


def held_to_target(name, results):
    """Step pairs with the 1.15 target: fixed sizes, and run-time sizes where the table is
    too large for a fixed-size one (no fixed-size library row of that name)."""
    if not name.startswith("BM_LibraryStep") or raw_partner(name) not in results:
        return False
    return not name.endswith("/dynamic") or name[: -len("/dynamic")] not in results


def group_of(name):
    if name.startswith(("BM_RawStep", "BM_LibraryStep")):
        return "step"
    if name.startswith(("BM_Sim", "BM_Trainer")):
        return "simulator"
    return "component"


def fmt_ns(value):
    return f"{value:.2f}" if value < 100 else f"{value:.0f}"


def table(rows, results):
    lines = [
        "| benchmark | median CPU ns | CPU cv | median wall ns | library / raw (CPU) | verified |",
        "| --- | ---: | ---: | ---: | ---: | :---: |",
    ]
    for name in rows:
        r = results[name]
        partner = raw_partner(name)
        ratio = ""
        if partner in results:
            value = r["cpu"] / results[partner]["cpu"]
            ratio = f"{value:.2f}"
            if held_to_target(name, results):
                ratio += " ✓" if value <= STEP_TARGET else " ✗"
        spread = f"{100 * r['cv']:.1f} %" if r["cv"] is not None else ""
        lines.append(
            f"| `{name}` | {fmt_ns(r['cpu'])} | {spread} | {fmt_ns(r['real'])} | {ratio} | "
            f"{'yes' if r['verified'] else 'NO'} |"
        )
    return "\n".join(lines)


def command_output(args):
    try:
        return subprocess.run(args, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return ""


def machine(bench, build_dir):
    lscpu = command_output(["lscpu"])
    fields = dict(
        (k.strip(), v.strip()) for k, v in (l.split(":", 1) for l in lscpu.splitlines() if ":" in l)
    )
    cache = {}
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt"), encoding="utf-8") as f:
            for line in f:
                m = re.match(r"^([A-Z_]+):[A-Z]+=(.*)$", line.strip())
                if m:
                    cache[m.group(1)] = m.group(2)
    except OSError:
        pass
    compiler = cache.get("CMAKE_CXX_COMPILER", "c++")
    version = command_output([compiler, "--version"]).splitlines()[:1]
    flags = ""
    try:
        with open(os.path.join(build_dir, "compile_commands.json"), encoding="utf-8") as f:
            for entry in json.load(f):
                if entry["file"].endswith("benchmarks/bench_step.cpp"):
                    words = shlex.split(entry["command"])
                    flags = " ".join(
                        w for w in words[1:] if w.startswith(("-O", "-std", "-W", "-m", "-f", "-D"))
                    )
    except (OSError, json.JSONDecodeError, KeyError):
        pass
    ctx = bench.get("context", {})
    return "\n".join(
        [
            f"- CPU: {fields.get('Model name', '?')}, {fields.get('CPU(s)', '?')} logical CPUs "
            f"({fields.get('Core(s) per socket', '?')} cores per socket, "
            f"{fields.get('Thread(s) per core', '?')} thread per core), "
            f"{ctx.get('mhz_per_cpu', '?')} MHz as Google Benchmark reads it",
            f"- Compiler: {version[0] if version else compiler}",
            f"- Flags (bench_step.cpp): `{flags or '?'}`",
            f"- Google Benchmark {ctx.get('library_version', '1.7.1')} "
            f"(Debian's libbenchmark-dev, itself built as "
            f"{ctx.get('library_build_type', '?')}; it only times our code), "
            f"run at {ctx.get('date', '?')}, load average at start "
            f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}",
        ]
    )


def load_lines(results_dir):
    """`uptime` before and after the run, as run.sh recorded them."""
    try:
        with open(os.path.join(results_dir, "uptime.txt"), encoding="utf-8") as f:
            lines = [l.strip() for l in f if l.strip()]
    except OSError:
        return ""
    return "\n".join(f"- `uptime` {l}" for l in lines) + "\n"


def experiment_section(exp):
    if exp is None:
        return "The experiment runner was not run.\n"
    configs = ", ".join(c.get("name", "?") for c in exp.get("configs", []))
    return (
        "| runner | steps | threads | wall s | steps / s (wall) | CPU s | steps / CPU s |\n"
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n"
        f"| `qrecover-sim experiment` ({configs}) | {exp['steps']} | {exp['threads']} | "
        f"{exp['wall_seconds']:.3f} | {exp['steps_per_second'] / 1e6:.2f} M | "
        f"{exp['cpu_seconds']:.3f} | {exp['steps_per_cpu_second'] / 1e6:.2f} M |\n"
    )


def main():
    if len(sys.argv) != 5:
        fail("usage: report.py BENCHMARKS_JSON EXPERIMENT_JSON BUILD_DIR DOC")
    bench_path, exp_path, build_dir, doc_path = sys.argv[1:]
    bench = load_json(bench_path)
    exp = load_json(exp_path) if os.path.exists(exp_path) else None
    results = medians(bench)
    unverified = [n for n, r in results.items() if not r["verified"]]
    if unverified:
        fail("benchmarks without verified=1: " + ", ".join(unverified))

    # Registration order (family_index) keeps each raw benchmark next to its library partners,
    # whatever order the repetitions ran in.
    order = sorted(results, key=lambda n: results[n]["family"])
    groups = {g: [n for n in order if group_of(n) == g] for g in ("step", "component", "simulator")}
    worst = max(
        (
            results[n]["cpu"] / results[raw_partner(n)]["cpu"]
            for n in groups["step"]
            if held_to_target(n, results)
        ),
        default=float("nan"),
    )

    sim_lines = ""
    for name in groups["simulator"]:
        c = results[name]["counters"]
        if "time_per_step" in c:
            sim_lines += (
                f"- `{name}`: {c['time_per_step'] * 1e9:.0f} ns per training step "
                f"({c['steps_per_episode']:.0f} steps per episode)\n"
            )

    body = "\n".join(
        [
            BEGIN,
            "<!-- generated by benchmarks/report.py from "
            f"{os.path.relpath(bench_path, os.path.dirname(doc_path))}; do not edit by hand -->",
            "",
            "### Machine",
            "",
            machine(bench, build_dir),
            load_lines(os.path.dirname(os.path.abspath(bench_path))),
            "### Full learning step",
            "",
            f"Worst LibraryStep / RawStep ratio in this run: **{worst:.2f}** "
            f"(target ≤ {STEP_TARGET}; fixed sizes, and run-time sizes for a table too large "
            "for fixed ones; the marked rows).",
            "",
            table(groups["step"], results),
            "",
            "### Components",
            "",
            table(groups["component"], results),
            "",
            "### Simulator and trainer",
            "",
            table(groups["simulator"], results),
            "",
            sim_lines,
            "### Experiment runner",
            "",
            experiment_section(exp),
            END,
        ]
    )

    try:
        with open(doc_path, encoding="utf-8") as f:
            doc = f.read()
    except OSError as e:
        fail(f"cannot read {doc_path}: {e}")
    if BEGIN not in doc or END not in doc:
        fail(f"{doc_path} lacks the markers {BEGIN} ... {END}")
    start = doc.index(BEGIN)
    end = doc.index(END) + len(END)
    new_doc = doc[:start] + body + doc[end:]
    directory = os.path.dirname(os.path.abspath(doc_path))
    with tempfile.NamedTemporaryFile("w", encoding="utf-8", dir=directory, delete=False) as tmp:
        tmp.write(new_doc)
        tmp_name = tmp.name
    os.chmod(tmp_name, 0o644)
    os.replace(tmp_name, doc_path)
    print(f"report.py: wrote {doc_path} (worst step ratio {worst:.2f})")


if __name__ == "__main__":
    main()
