#!/usr/bin/env python3
"""Behaviour tests of the qrecover-sim program, its flags and its files:
`cli_cases.py QRECOVER_SIM CASE WORKDIR`.

Each case runs the real binary and checks what a user would rely on. Exit 0 = pass. The cases of
the simulated robot's behaviour are in cli_cases_robot.py.
"""
import csv
import json
import math
import os
import re
import subprocess
import sys

from cli_support import WORK, check, path, run, run_case


def case_help():
    out = run("--help").stdout
    for sub in ("train", "experiment", "inspect"):
        check(sub in out, f"--help does not list the subcommand {sub}")
    train = run("train", "--help").stdout
    for flag in ("--config", "--episodes", "--seed", "--qtable", "--trajectory-csv",
                 "--bias-deg-s", "--motor-ratio", "--wheel-radius-scale",
                 "--odom-yaw-drift-deg-per-m", "--latency-steps", "--turn-noise-deg-s",
                 "--pose-noise-m", "--magni-limits", "--speed", "--period", "--episode-length",
                 "--random-start", "--change-at-episode", "--bias-after-deg-s",
                 "--motor-ratio-after", "--detect-change", "--change-window-steps",
                 "--change-threshold", "--reopen-keep-visits", "--reopen-keep-values",
                 "--bin-edges-deg", "--actions-deg-s", "--lookahead", "--alpha", "--gamma",
                 "--recovery-steps"):
        check(flag in train, f"train --help does not document {flag}")
    experiment = run("experiment", "--help").stdout
    for flag in ("--config", "--seeds", "--max-episodes", "--eval-every", "--json", "--threads",
                 "--reopen-at-change"):
        check(flag in experiment, f"experiment --help does not document {flag}")
    run("inspect", "--help")


def case_bad_flags():
    bad = [
        (["train", "--alpha", "2"], "--alpha"),
        (["train", "--alpha", "0"], "--alpha"),
        (["train", "--gamma", "-0.1"], "--gamma"),
        (["train", "--bias-deg-s", "nan"], "--bias-deg-s"),
        (["train", "--speed", "abc"], "--speed"),
        (["train", "--motor-ratio", "-1"], "--motor-ratio"),
        (["train", "--period", "0"], "--period"),
        (["train", "--bin-edges-deg", "5,1"], "--bin-edges-deg"),
        (["train", "--bin-edges-deg", "1,x"], "--bin-edges-deg"),
        (["train", "--actions-deg-s", "inf"], "--actions-deg-s"),
        (["train", "--config", "nosuch"], "--config"),
        (["train", "--episodes", "0"], "--episodes"),
        (["train", "--latency-steps", "-1"], "--latency-steps"),
        # The most latency a learner can be told: in seconds, and as periods of --period.
        (["train", "--latency-s", "10.5"], "--latency-s"),
        (["train", "--latency-steps", "51"], "--latency-steps"),
        (["train", "--change-at-episode", "3"], "--change-at-episode"),
        (["train", "--alpha-start", "0.1", "--alpha-end", "0.5"], "--alpha-end"),
        (["train", "--no-such-flag"], "--no-such-flag"),
        (["train", "--trajectory-csv", "/nonexistent-folder/t.csv"], "--trajectory-csv"),
        (["train", "--qtable", WORK], "--qtable"),
        (["train", "--shuttle", "--latency-s", "7"], "--shuttle"),
        (["experiment", "--seeds", "0"], "--seeds"),
        (["experiment", "--eval-every", "0"], "--eval-every"),
        (["experiment", "--config", "basic", "--config", "bogus"], "--config"),
    ]
    for args, flag in bad:
        p = run(*args, expect=1)
        check(flag in p.stderr, f"{' '.join(args)}: the error does not name {flag}:\n{p.stderr}")


def case_train_csv():
    csv_path = path("trajectory.csv")
    p = run("train", "--config", "basic", "--episodes", "4", "--seed", "3", "--eval-untrained",
            "--trajectory-csv", csv_path)
    lines = [l for l in p.stdout.splitlines() if l.startswith("episode ")]
    # 1 untrained evaluation + 4 training episodes + 2 evaluations
    check(len(lines) == 7, f"expected 7 progress lines, got {len(lines)}:\n{p.stdout}")
    check(sum("evaluate" in l for l in lines) == 3, "expected 3 evaluation lines")
    check(all("RMS" in l and "learned" in l for l in lines), "progress lines lack RMS/learned")
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header = ["episode", "mode", "step", "t", "x", "y", "yaw", "state", "action", "reward",
              "cross_track", "guarded", "shielded", "true_x", "true_y"]
    check(rows[0] == header, f"CSV header is {rows[0]}")
    body = rows[1:]
    check(len(body) > 7 * 90, f"CSV has only {len(body)} rows")
    check({r[1] for r in body} == {"train", "evaluate"}, "CSV modes are not train/evaluate")
    check(len({r[0] for r in body}) == 7, "CSV does not hold 7 episodes")
    for r in body:
        check(len(r) == len(header), f"CSV row has {len(r)} fields")
        values = [float(v) for i, v in enumerate(r) if i != 1]
        check(all(v == v for v in values), "CSV holds NaN")
    # The episode ends at the path length: the last x of every episode reaches 4 m.
    last = {}
    for r in body:
        last[r[0]] = float(r[4])
    check(all(x >= 4.0 for x in last.values()), f"episodes do not reach 4 m: {last}")
    # A bias only: the odometry is exact, so the true position is the reported one.
    check(all(r[13] == r[4] and r[14] == r[5] for r in body),
          "the true position differs from an exact odometry's")


def case_experiment_json():
    p = run("experiment", "--config", "basic", "--config", "optimized", "--seeds", "12",
            "--max-episodes", "8", "--json", "--change-at-episode", "4", "--bias-after-deg-s", "5")
    try:
        j = json.loads(p.stdout)  # exactly one JSON value, nothing else on stdout
    except json.JSONDecodeError as e:
        sys.exit(f"FAIL: stdout is not one JSON object: {e}\n{p.stdout[:2000]}")
    check(isinstance(j, dict), "the JSON value is not an object")
    check(p.stderr == "", f"progress on stderr although it is not a terminal:\n{p.stderr}")
    for key in ("scenario", "configs", "pi_baseline", "steps", "wall_seconds", "steps_per_second"):
        check(key in j, f"JSON lacks {key}")
    check([c["name"] for c in j["configs"]] == ["basic", "optimized"], "configs names/order")
    for c in j["configs"]:
        for key in ("seeds", "learned_fraction", "forgot_fraction", "episodes_to_learn",
                    "final_rms_cross_track_m", "readapt_episodes", "curves"):
            check(key in c, f"config {c['name']} lacks {key}")
        for key in ("median", "mean", "p90", "ci95"):
            check(key in c["episodes_to_learn"], f"episodes_to_learn lacks {key}")
        check("median" in c["final_rms_cross_track_m"], "final RMS lacks median")
        check("median" in c["readapt_episodes"], "readapt_episodes lacks median")
        check(c["seeds"] == 12, "seeds")
        check(0.0 <= c["learned_fraction"] <= 1.0, "learned_fraction out of [0, 1]")
        curves = c["curves"]
        check(curves["training_episodes"] == [2, 4, 6, 8], "curve points")
        check(len(curves["pass_rate"]) == 4, "pass_rate length")
    check("median" in j["pi_baseline"]["final_rms_cross_track_m"], "PI baseline median")
    check(j["scenario"]["bias_deg_s"] == -10 and j["scenario"]["change_at_episode"] == 4,
          "scenario echo")
    # 12 seeds x 2 configs x (8 training + 4 evaluations) x ~100 steps, plus 12 PI episodes.
    check(j["steps"] > 12 * 2 * 12 * 90, f"too few steps counted: {j['steps']}")
    check(j["steps_per_second"] > 0, "steps_per_second")
    # Without --json: a table on stdout.
    table = run("experiment", "--seeds", "4", "--max-episodes", "4").stdout
    check("basic" in table and "optimized" in table and "PI baseline" in table, "table rows")


def strip_timing(j):
    for key in ("wall_seconds", "steps_per_second", "cpu_seconds", "steps_per_cpu_second",
                "threads"):
        j.pop(key, None)
    return j


def case_deterministic():
    a = run("train", "--config", "optimized", "--episodes", "6", "--seed", "11",
            "--turn-noise-deg-s", "2", "--random-start", "--trajectory-csv", path("a.csv"))
    b = run("train", "--config", "optimized", "--episodes", "6", "--seed", "11",
            "--turn-noise-deg-s", "2", "--random-start", "--trajectory-csv", path("b.csv"))
    check(a.stdout.replace("a.csv", "") == b.stdout.replace("b.csv", ""),
          "same seed, different train output")
    with open(path("a.csv"), "rb") as fa, open(path("b.csv"), "rb") as fb:
        check(fa.read() == fb.read(), "same seed, different trajectory CSV")
    c = run("train", "--config", "optimized", "--episodes", "6", "--seed", "12",
            "--turn-noise-deg-s", "2", "--random-start")
    check(c.stdout != a.stdout.replace(f" {path('a.csv')}", ""), "a different seed changed nothing")
    args = ["experiment", "--seeds", "9", "--max-episodes", "6", "--json", "--random-start",
            "--turn-noise-deg-s", "1"]
    one = strip_timing(json.loads(run(*args, "--threads", "1").stdout))
    two = strip_timing(json.loads(run(*args, "--threads", "2").stdout))
    three = strip_timing(json.loads(run(*args, "--threads", "3").stdout))
    check(one == two == three, "experiment results depend on --threads")
    # train --run I drives run I of the experiment again: the worst run's excursion, to 0.1 mm.
    flags = ["--config", "best", "--seed", "3", "--turn-noise-deg-s", "2", "--random-start",
             "--eval-every", "1"]
    j = json.loads(run("experiment", "--seeds", "6", "--max-episodes", "3", "--no-pi", "--json",
                       *flags).stdout)
    worst = j["configs"][0]["max_cross_track_m"]
    check(isinstance(worst["max_run"], int) and 0 < worst["max_run"] < 6,
          f"max_run: {worst} (run 0 is train's default: this check needs another --seed)")
    out = run("train", "--episodes", "3", "--run", str(worst["max_run"]), *flags).stdout
    reached = max(float(m) for m in re.findall(r"max\|xt\|\s+([0-9.]+) mm", out))
    check(abs(reached - 1000 * worst["max"]) < 0.051,
          f"train --run {worst['max_run']} reached {reached} mm, the experiment's run "
          f"{1000 * worst['max']:.2f} mm")
    check(f"seed 3 run {worst['max_run']}," in out, "the run named")


def case_qtable():
    table = path("table.qtable")
    if os.path.exists(table):
        os.remove(table)
    run("train", "--config", "optimized", "--episodes", "4", "--seed", "5", "--qtable", table)
    check(os.path.exists(table), "--qtable did not write the file")
    p = run("inspect", table)
    check("optimized" in p.stdout and "training episodes: 4" in p.stdout,
          f"inspect output:\n{p.stdout}")
    p = run("train", "--config", "optimized", "--episodes", "2", "--seed", "5", "--qtable", table)
    check("4 training episodes so far" in p.stdout, f"resume did not load the table:\n{p.stdout}")
    check("summary: 6 training episodes" in p.stdout, f"resume did not continue:\n{p.stdout}")
    # A table learnt under another configuration is refused, and left alone.
    with open(table, "rb") as f:
        before = f.read()
    p = run("train", "--config", "basic", "--episodes", "1", "--qtable", table, expect=1)
    check(table in p.stderr and "config" in p.stderr, f"mismatch error:\n{p.stderr}")
    with open(table, "rb") as f:
        check(f.read() == before, "a refused table was modified")
    # Another speed: refused, naming both, unless told to use the table there.
    p = run("train", "--config", "optimized", "--episodes", "1", "--speed", "0.3", "--qtable",
            table, expect=1)
    check("learnt at 0.2 m/s, the running config drives at 0.3 m/s" in p.stderr,
          f"another speed:\n{p.stderr}")
    with open(table, "rb") as f:
        check(f.read() == before, "a table refused for its speed was modified")
    p = run("train", "--config", "optimized", "--episodes", "1", "--speed", "0.3", "--qtable",
            table, "--use-other-speed")
    check("6 training episodes so far" in p.stdout and
          "learnt at 0.2 m/s and is used at 0.3 m/s" in p.stdout,
          f"--use-other-speed did not go on with the table:\n{p.stdout}")
    p = run("train", "--config", "optimized", "--episodes", "1", "--speed", "0.3", "--qtable",
            table)  # saved at 0.3 m/s: no flag needed any more
    check("7 training episodes so far" in p.stdout and "learnt at" not in p.stdout,
          f"--use-other-speed did not save at the new speed:\n{p.stdout}")


def case_corrupt_qtable():
    table = path("corrupt.qtable")
    if os.path.exists(table):
        os.remove(table)
    run("train", "--config", "basic", "--episodes", "2", "--seed", "2", "--qtable", table)
    with open(table, "rb") as f:
        data = bytearray(f.read())
    # Flip one digit inside a Q row.
    at = data.index(b"\nq 3: ") + 7
    data[at] = ord("7") if data[at] != ord("7") else ord("8")
    with open(table, "wb") as f:
        f.write(data)
    p = run("train", "--config", "basic", "--episodes", "1", "--seed", "2", "--qtable", table,
            expect=1)
    check(table in p.stderr and ("checksum" in p.stderr or "line" in p.stderr),
          f"the corrupt table's error does not name the file and the problem:\n{p.stderr}")
    with open(table, "rb") as f:
        check(f.read() == bytes(data), "the corrupt table was modified")
    p = run("inspect", table, expect=1)
    check(table in p.stderr, f"inspect of a corrupt table:\n{p.stderr}")
    with open(path("garbage.qtable"), "wb") as f:
        f.write(b"\x00\xffnot a table\n")
    run("inspect", path("garbage.qtable"), expect=1)
    run("inspect", path("missing.qtable"), expect=1)


def case_plots():
    """plot_results.py draws the trajectory, the learning curves, the learnt table and a route's
    laps."""
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                          "simulator", "plots", "plot_results.py")
    python = "/usr/bin/python3"  # Debian's, with python3-matplotlib
    table, csv_file, exp = path("best.qtable"), path("t.csv"), path("e.json")
    run("train", "--config", "best", "--episodes", "3", "--seed", "4", "--qtable", table,
        "--trajectory-csv", csv_file)
    run("experiment", "--config", "best", "--seeds", "8", "--max-episodes", "3",
        "--json-file", exp)
    out = path("figures")
    p = subprocess.run([python, script, "--trajectory-csv", csv_file, "--experiment-json", exp,
                        "--qtable", table, "--out", out], capture_output=True, text=True,
                       timeout=300)
    check(p.returncode == 0, f"plot_results.py failed:\n{p.stdout}\n{p.stderr}")
    # A route's laps, with the PI's.
    route_csv, pi_csv = path("route.csv"), path("route_pi.csv")
    run("train", "--config", "best", "--episodes", "1", "--eval-untrained", "--route",
        "rounded-square", "--trajectory-csv", route_csv)
    run("experiment", "--config", "best", "--seeds", "1", "--max-episodes", "1", "--route",
        "rounded-square", "--pi-trajectory-csv", pi_csv)
    p = subprocess.run([python, script, "--route-trajectory-csv", route_csv, "--pi-trajectory-csv",
                        pi_csv, "--out", out], capture_output=True, text=True, timeout=300)
    check(p.returncode == 0, f"plot_results.py --route-trajectory-csv failed:\n{p.stderr}")
    # The true position beside the fused pose: a flat tyre with a localizer.
    flat_csv = path("flat.csv")
    run("train", "--config", "best", "--episodes", "1", "--eval-untrained",
        "--wheel-radius-scale", "0.97", "--localization-hz", "5", "--trajectory-csv", flat_csv)
    p = subprocess.run([python, script, "--trajectory-csv", flat_csv, "--trajectories-name",
                        "true_line.png", "--trajectories-title", "flat tyre", "--out", out],
                       capture_output=True, text=True, timeout=300)
    check(p.returncode == 0 and "true_line.png" in p.stdout,
          f"plot_results.py --trajectories-name failed:\n{p.stderr}")
    for name in ("trajectories.png", "learning_curves.png", "table.png", "route_laps.png",
                 "true_line.png"):
        with open(os.path.join(out, name), "rb") as f:
            check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{name} is not a PNG")
    with open(table) as f:
        lines = f.read().splitlines()
    # The damage it estimates is the turn command that drives this robot straight: for a bias b
    # and a right motor at ratio r on the simulated Magni (wheels 0.33 m apart), at speed v,
    # -(b + (r - 1) v / 0.33 rad/s) * 2 / (r + 1): +14.2 deg/s for -10 deg/s, 0.9, 0.2 m/s.
    table, csv_file = path("weak.qtable"), path("weak.csv")
    run("train", "--config", "best", "--episodes", "4", "--eval-every", "1", "--seed", "4",
        "--bias-deg-s", "-10", "--motor-ratio", "0.9", "--qtable", table, "--trajectory-csv",
        csv_file)
    p = subprocess.run([python, script, "--trajectory-csv", csv_file, "--qtable", table, "--out",
                        out], capture_output=True, text=True, timeout=300)
    m = re.search(r"drives straight with a mean turn command of ([-+0-9.]+) deg/s", p.stdout)
    truth = math.degrees((math.radians(10) + 0.1 * 0.2 / 0.33) * 2 / 1.9)
    check(p.returncode == 0 and m is not None and abs(float(m.group(1)) - truth) < 1.5,
          f"the straight-driving command is not within 1.5 deg/s of {truth:.2f}:\n{p.stdout}")
    bad = path("bad.qtable")
    with open(bad, "w") as f:
        f.write("\n".join(l if not l.startswith("q 3:") else "q 3: 1 x 2" for l in lines) + "\n")
    p = subprocess.run([python, script, "--qtable", bad, "--out", out], capture_output=True,
                       text=True, timeout=300)
    check(p.returncode != 0 and "bad.qtable:" in p.stderr and "malformed" in p.stderr,
          f"a malformed table is not named with its line:\n{p.stderr}")


run_case(globals())
