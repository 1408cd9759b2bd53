#!/usr/bin/env python3
"""Behaviour tests of the robot qrecover-sim simulates: latency, re-adaptation, the shuttle, the
lane, localization and routes. `cli_cases_robot.py QRECOVER_SIM CASE WORKDIR`.

Each case runs the real binary and checks what a user would rely on. Exit 0 = pass.
"""
import csv
import json
import math
import os

from cli_support import check, path, run, run_case


def case_latency():
    """Latency in seconds reaches the simulator and the learner; best handles it."""
    run("train", "--latency-s", "0.1", "--latency-steps", "1", expect=1)  # one or the other
    p = run("experiment", "--config", "optimized", "--config", "best", "--seeds", "40",
            "--max-episodes", "4", "--eval-every", "1", "--latency-s", "0.1", "--json", "--no-pi")
    j = json.loads(p.stdout)
    check(j["scenario"]["latency_s"] == 0.1, "the scenario does not echo latency_s 0.1")
    by_name = {c["name"]: c for c in j["configs"]}
    best, optimized = by_name["best"]["config"], by_name["optimized"]["config"]
    check(best["latency_s"] == 0.1 and best["predict_state"] and best["delay_reward"],
          f"best is not told the simulated latency: {best}")
    check(not optimized["predict_state"] and not optimized["delay_reward"],
          "the seed's optimized learner must not handle latency")
    check(by_name["best"]["learned_fraction"] == 1.0,
          f"best did not learn in every seed at 0.1 s: {by_name['best']['learned_fraction']}")
    told = run("experiment", "--config", "best", "--seeds", "4", "--max-episodes", "1",
               "--latency-s", "0.1", "--known-latency-s", "0.05", "--json", "--no-pi")
    check(json.loads(told.stdout)["configs"][0]["config"]["latency_s"] == 0.05,
          "--known-latency-s does not reach the learner")


def case_readapt():
    """best detects a damage change (bias or motor ratio), re-opens learning and tracks again
    as well as from scratch; the JSON reports the detection delay. With 0.2 s of latency: on an
    ideal robot without it the learned trim alone absorbs a bias change."""
    common = ("experiment", "--config", "best", "--seeds", "100", "--max-episodes", "20",
              "--eval-every", "1", "--json", "--no-pi", "--latency-s", "0.2")

    def best(*args):
        return json.loads(run(*common, *args).stdout)["configs"][0]

    scratch = best("--bias-deg-s", "12")
    change = ("--bias-deg-s", "-10", "--change-at-episode", "8", "--bias-after-deg-s", "12")
    changed = best(*change)
    off = best(*change, "--detect-change", "off")
    check(changed["config"]["change_signal"] == "td-error", f"best does not detect: {changed}")
    d = changed["change_detection"]
    # In its 5 cm lane a seed may absorb the change without a detection (2 of 1000 at this
    # change; docs/results.md): it re-adapts all the same (readapt_episodes below).
    check(d["delay_episodes"]["fraction"] >= 0.98 and d["delay_episodes"]["median"] == 1,
          f"the change is not detected in its first episode: {d}")
    check(changed["readapt_episodes"]["fraction"] == 1.0, f"readapt: {changed['readapt_episodes']}")
    check(0 < d["delay_steps"]["median"] < 100, f"detection delay in steps: {d['delay_steps']}")
    check(changed["readapt_episodes"]["median"] <= 3, f"readapt: {changed['readapt_episodes']}")
    rms = lambda c: c["final_rms_cross_track_m"]["median"]
    check(rms(changed) <= 1.5 * rms(scratch) < rms(off),
          f"re-adapted {rms(changed)} m, from scratch {rms(scratch)} m, undetected {rms(off)} m")
    check("change_detection" not in off, "a learner without a detector reports detections")
    ratio = json.loads(run(*common, "--bias-deg-s", "-10", "--change-at-episode", "8",
                           "--motor-ratio-after", "0.5").stdout)
    check(ratio["scenario"]["motor_ratio_after"] == 0.5
          and ratio["scenario"]["bias_after_deg_s"] == -10,
          f"--motor-ratio-after alone keeps the bias: {ratio['scenario']}")
    check(ratio["configs"][0]["change_detection"]["delay_episodes"]["fraction"] >= 0.98
          and ratio["configs"][0]["readapt_episodes"]["fraction"] == 1.0,
          f"a motor-ratio change is not detected: {ratio['configs'][0]['change_detection']}")
    for args, flag in ((("--motor-ratio-after", "0.8"), "--motor-ratio-after"),
                       (("--reopen-at-change",), "--reopen-at-change"),
                       (("--change-threshold", "1"), "--change-threshold"),
                       (("--reopen-keep-visits", "2"), "--reopen-keep-visits"),
                       (("--detect-change", "bogus"), "--detect-change")):
        p = run("experiment", "--seeds", "1", *args, expect=1)
        check(flag in p.stderr, f"{args}: the error does not name {flag}:\n{p.stderr}")


def case_shuttle():
    """--shuttle: no reset, legs counted, best learns in a mean of <= 2.5 training legs."""
    check("--shuttle" in run("train", "--help").stdout, "train --help lacks --shuttle")
    magni = ["--latency-s", "0.2", "--magni-limits", "--turn-noise-deg-s", "3",
             "--pose-noise-m", "0.005", "--motor-ratio", "0.9"]
    for damage in (["--bias-deg-s", "-10"], ["--bias-deg-s", "20", "--motor-ratio", "0.8"],
                   ["--bias-deg-s", "-20", *magni], ["--bias-deg-s", "15", *magni]):
        p = run("experiment", "--config", "best", "--seeds", "200", "--max-episodes", "10",
                "--eval-every", "1", "--seed", "1", "--shuttle", "--json", *damage)
        j = json.loads(p.stdout)
        check(j["unit"] == "legs" and j["protocol"]["unit"] == "legs", "JSON does not count legs")
        check(j["scenario"]["shuttle"] is True, "scenario does not echo shuttle")
        best = j["configs"][0]
        check(best["learned_fraction"] >= 0.99, f"{damage}: learned {best['learned_fraction']}")
        mean = best["episodes_to_learn"]["mean"]
        check(mean <= 2.5, f"{damage}: best needs a mean of {mean} training legs")
    plain = json.loads(run("experiment", "--seeds", "4", "--max-episodes", "2", "--json").stdout)
    check("unit" not in plain and "shuttle" not in plain["scenario"],
          "the JSON of a run with resets changed")
    table = run("experiment", "--seeds", "4", "--max-episodes", "2", "--shuttle").stdout
    check("legs: mean" in table and "training legs" in table, f"table does not count legs:\n{table}")
    out = run("train", "--config", "best", "--episodes", "4", "--shuttle", "--bias-deg-s", "-20",
              "--latency-s", "0.2").stdout
    check("4 training legs" in out and "5 turns on the spot, 0 timed out" in out,
          f"train --shuttle summary:\n{out}")


def case_lane():
    """The excursion keys, reported and true, per config and for the PI; on the ideal robot with
    0.2 s latency best's 10 cm lane bounds every step, the shuttle's turns too, and without a
    lane the same seeds leave it; on the realistic Magni it bounds the true pose."""
    common = ("experiment", "--config", "best", "--seeds", "20", "--max-episodes", "3",
              "--eval-every", "1", "--seed", "1", "--latency-s", "0.2", "--bias-deg-s", "17",
              "--shuttle", "--json")
    j = json.loads(run(*common, "--lane-half-width-m", "0.1").stdout)
    keys = ("first_training_max_cross_track_m", "training_max_cross_track_m",
            "true_max_cross_track_m")
    for block, name in ((j["configs"][0], "best"), (j["pi_baseline"], "pi_baseline")):
        for key in keys:
            for stat in ("median", "p90", "max"):
                check(stat in block[key], f"{name}.{key} lacks {stat}")
    best = j["configs"][0]
    check(best["config"]["lane_half_width_m"] == 0.1, "the lane does not reach the learner")
    for key in ("max_cross_track_m", "true_max_cross_track_m"):
        check(best[key]["max"] <= 0.0905, f"best left its 10 cm lane: {key} {best[key]}")
    check(best["max_cross_track_m"]["max"] >= best["training_max_cross_track_m"]["max"],
          "the excursion over every episode is below the training one")
    free = json.loads(run(*common, "--lane-half-width-m", "0").stdout)["configs"][0]
    check(free["true_max_cross_track_m"]["max"] > 0.1,
          f"without a lane best stays within 10 cm: {free['true_max_cross_track_m']}")
    check(json.loads(run("experiment", "--config", "best", "--seeds", "1", "--max-episodes", "1",
                         "--json").stdout)["configs"][0]["config"]["lane_half_width_m"] == 0.05,
          "best's default lane is not 5 cm")
    # The realistic Magni (noisy pose and turn, limits, a weak motor): the true pose stays in the
    # lane, turns included (the reported one carries its 5 mm noise on top).
    for bias in ("17", "-20"):
        magni = json.loads(run(
            "experiment", "--config", "best", "--seeds", "200", "--max-episodes", "10",
            "--eval-every", "1", "--seed", "1", "--bias-deg-s", bias, "--shuttle", "--no-pi",
            "--lane-half-width-m", "0.1", "--latency-s", "0.2", "--magni-limits",
            "--turn-noise-deg-s", "3", "--pose-noise-m", "0.005", "--motor-ratio", "0.9",
            "--json").stdout)["configs"][0]
        check(magni["true_max_cross_track_m"]["max"] <= 0.1,
              f"the realistic Magni left its 10 cm lane at bias {bias}: "
              f"{magni['true_max_cross_track_m']}")


def case_lane_latency():
    """A latency told wrong by half a period or a period: best's 5 cm lane keeps the robot far
    nearer the line than no lane (0.38 m told 0.2 s on a robot with none), and best still learns.
    At 2321684, before the lane fitted the latency, these seeds went 5.4-38 m off the line and
    learned in 0-6 % of them where the told latency was a period off. train says what it fitted."""
    for actual, told in (("0", "0.2"), ("0.2", "0.1"), ("0.2", "0")):
        c = json.loads(run(
            "experiment", "--config", "best", "--seeds", "200", "--max-episodes", "4",
            "--eval-every", "1", "--seed", "1", "--bias-deg-s", "-10", "--shuttle",
            "--episode-length", "2", "--pass-window-m", "1", "--no-pi", "--latency-s", actual,
            "--known-latency-s", told, "--json").stdout)["configs"][0]
        # Measured 0.061-0.123 m.
        check(c["max_cross_track_m"]["max"] <= 0.25,
              f"latency {actual} s told {told} s: best left its lane: {c['max_cross_track_m']}")
        # Measured 0.885-1.
        check(c["learned_fraction"] >= 0.75,
              f"latency {actual} s told {told} s: learned {c['learned_fraction']}")
    # train says so once the lane's fit leaves the told latency, and not while it keeps it.
    train = ("train", "--config", "best", "--episodes", "2", "--seed", "1", "--bias-deg-s", "-10",
             "--quiet")
    wrong = run(*train, "--latency-s", "0", "--known-latency-s", "0.2").stdout
    check("the lane fits the commands to a latency of 0.000 s, not the 0.200 s it was told" in wrong
          and "--known-latency-s" in wrong, f"told 0.2 s on a robot with none:\n{wrong}")
    right = run(*train, "--latency-s", "0.2", "--known-latency-s", "0.2").stdout
    check("the lane" not in right, f"told the latency right:\n{right}")


def case_localization():
    """--localization-*: refused naming the flag and value; echoed in the JSON only when on; on
    a flat tyre the true excursion of best and of the PI falls from ~0.7 m to a few cm; the true
    figures (true_learned_fraction, final_true_rms_cross_track_m) say so, and equal the
    reported ones where the odometry is exact."""
    bad = [
        (["train", "--localization-hz", "-1"], "--localization-hz", "-1"),
        (["experiment", "--localization-noise-m", "0.01"], "--localization-noise-m",
         "--localization-hz"),
        (["train", "--localization-blend-s", "0"], "--localization-blend-s", "--localization-hz"),
        (["train", "--localization-hz", "5", "--shuttle"], "--localization-hz", "--shuttle"),
        (["experiment", "--localization-hz", "5", "--period", "0.01", "--localization-latency-s",
          "1"], "--localization-latency-s", "0.63 s"),
        (["train", "--localization-hz", "5", "--localization-yaw-noise-deg", "nan"],
         "--localization-yaw-noise-deg", "nan"),
    ]
    for args, *words in bad:
        p = run(*args, expect=1)
        for word in words:
            check(word in p.stderr, f"{' '.join(args)}: the error lacks {word}:\n{p.stderr}")
    common = ("experiment", "--config", "best", "--seeds", "50", "--max-episodes", "6",
              "--eval-every", "2", "--seed", "1", "--wheel-radius-scale", "0.97", "--json")
    plain = json.loads(run(*common).stdout)
    check(not any(k.startswith("localization") for k in plain["scenario"]),
          "the JSON without localization changed")
    fused = json.loads(run(*common, "--localization-hz", "5").stdout)
    echoed = {k: v for k, v in fused["scenario"].items() if k.startswith("localization")}
    check(echoed == {"localization_hz": 5, "localization_noise_m": 0.02,
                     "localization_yaw_noise_deg": 1, "localization_latency_s": 0.2,
                     "localization_blend_s": 1}, f"localization JSON: {echoed}")
    for block in ("configs", "pi_baseline"):
        before = plain[block][0] if block == "configs" else plain[block]
        after = fused[block][0] if block == "configs" else fused[block]
        was = before["true_max_cross_track_m"]["median"]
        now = after["true_max_cross_track_m"]["median"]
        check(was > 0.5 and now < 0.1, f"{block}: true max {was} m without, {now} m with")
    # The true figures: on the flat tyre best never passes on the floor without localization,
    # and does with it; where the odometry is exact they are the reported ones.
    check(plain["configs"][0]["true_learned_fraction"] == 0.0
          and plain["configs"][0]["learned_fraction"] == 1.0,
          f"without localization: true learned {plain['configs'][0]['true_learned_fraction']}")
    check(fused["configs"][0]["true_learned_fraction"] >= 0.9,
          f"with localization: true learned {fused['configs'][0]['true_learned_fraction']}")
    exact = json.loads(run(*common[:-2], "1", "--turn-noise-deg-s", "3", "--json").stdout)
    for block in (exact["configs"][0], exact["pi_baseline"]):
        check(block["final_true_rms_cross_track_m"] == block["final_rms_cross_track_m"],
              f"exact odometry, yet the true RMS differs: {block}")
    check(exact["configs"][0]["true_learned_fraction"] == exact["configs"][0]["learned_fraction"]
          and exact["configs"][0]["true_episodes_to_learn"] == exact["configs"][0]
          ["episodes_to_learn"], "exact odometry, yet the true episodes to learn differ")
    check(exact["pi_baseline"]["true_pass_fraction"] == exact["pi_baseline"]["pass_fraction"],
          "exact odometry, yet the PI's true pass fraction differs")
    csv_path = path("localized.csv")
    out = run("train", "--config", "best", "--episodes", "2", "--wheel-radius-scale", "0.97",
              "--localization-hz", "5", "--trajectory-csv", csv_path).stdout
    check("summary: 2 training episodes" in out, f"train with localization:\n{out}")
    # The CSV's true position is the floor's. With localization the fused pose stays within a
    # few cm of it; without, the truth curves far off the line while the odometry says straight.
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    gaps = [math.hypot(float(r["x"]) - float(r["true_x"]), float(r["y"]) - float(r["true_y"]))
            for r in rows]
    check(0.001 < max(gaps) < 0.1, f"fused vs true position: at most {max(gaps)} m apart")
    plain_csv = path("odometry_only.csv")
    run("train", "--config", "best", "--episodes", "2", "--wheel-radius-scale", "0.97",
        "--trajectory-csv", plain_csv)
    with open(plain_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    worst = max(abs(float(r["true_y"])) for r in rows)
    check(worst > 0.3, f"without localization the true y reaches only {worst} m")
    # On a route too: the laps go on with the fusion, and the true figures follow the route.
    route = ("experiment", "--config", "best", "--seeds", "20", "--max-episodes", "3",
             "--eval-every", "1", "--seed", "1", "--bias-deg-s", "0", "--wheel-radius-scale",
             "0.97", "--route", "rounded-square", "--json")
    blind = json.loads(run(*route).stdout)["configs"][0]
    seen = json.loads(run(*route, "--localization-hz", "5").stdout)["configs"][0]
    check(blind["learned_fraction"] == 1.0 and blind["true_learned_fraction"] == 0.0,
          f"a flat tyre on the route without localization: {blind['true_learned_fraction']}")
    check(seen["true_learned_fraction"] >= 0.9,
          f"a flat tyre on the route with localization: {seen['true_learned_fraction']}")
    table = run(*common[:-1], "--localization-hz", "5").stdout
    check("localization 5 Hz" in table, f"the summary line does not name it:\n{table}")


def case_routes():
    """--route: laps counted, the route metrics in the JSON, today's keys kept; best learns the
    rounded square and the figure-eight in one lap on the realistic Magni; bad routes refused
    naming the names, or the file and line."""
    magni = ["--latency-s", "0.2", "--magni-limits", "--turn-noise-deg-s", "3",
             "--pose-noise-m", "0.005", "--motor-ratio", "0.9"]
    for route in ("rounded-square", "figure-eight"):
        j = json.loads(run("experiment", "--config", "best", "--seeds", "40", "--max-episodes",
                           "3", "--eval-every", "1", "--seed", "1", "--route", route, "--json",
                           *magni).stdout)
        check(j["unit"] == "laps" and j["scenario"]["route"] == route, "JSON does not count laps")
        best = j["configs"][0]
        for key in ("learned_fraction", "episodes_to_learn", "final_rms_cross_track_m"):
            check(key in best, f"{route}: best lacks {key}")
        check("final_rms_cross_track_m" in j["pi_baseline"], f"{route}: the PI lacks its RMS")
        for block in (best, j["pi_baseline"]):
            for key in ("away_from_corners_max_cross_track_m", "corner_position_error_m",
                        "corner_heading_error_deg"):
                check("max" in block["route"][key], f"{route}: route.{key} lacks max")
        check(best["learned_fraction"] >= 0.95, f"{route}: learned {best['learned_fraction']}")
        check(best["episodes_to_learn"]["mean"] <= 1.5,
              f"{route}: best needs {best['episodes_to_learn']['mean']} laps")
        check(best["route"]["away_from_corners_max_cross_track_m"]["median"] < 0.05,
              f"{route}: {best['route']['away_from_corners_max_cross_track_m']}")
    plain = json.loads(run("experiment", "--seeds", "4", "--max-episodes", "2", "--json").stdout)
    check("unit" not in plain and "route" not in plain["scenario"] and
          "route" not in plain["configs"][0], "the line's JSON changed")
    out = run("train", "--config", "best", "--episodes", "2", "--route", "rounded-square").stdout
    check("2 training laps" in out, f"train --route summary:\n{out}")
    # An open route's episode drives it once: episodes, not laps.
    with open(path("open.csv"), "w") as f:
        f.write("x,y\n0,0\n2,0\n2,2\n")
    out = run("train", "--config", "best", "--episodes", "2", "--route", path("open.csv")).stdout
    check("2 training episodes" in out and "laps" not in out, f"an open route's summary:\n{out}")
    j = json.loads(run("experiment", "--config", "best", "--seeds", "2", "--max-episodes", "1",
                       "--route", path("open.csv"), "--json").stdout)
    check(j["unit"] == "episodes", f"an open route's JSON unit: {j['unit']}")
    # A line's table drives the rounded square's first lap on the realistic Magni, its lane
    # starting from the damage saved with it (lane_damage_rad_s), not from nothing: without it
    # the lane's cold start replaced an action in this seed's lap.
    table = path("line.qtable")
    if os.path.exists(table):
        os.remove(table)
    run("train", "--config", "best", "--seed", "3", "--episodes", "10", "--eval-every", "0",
        "--quiet", "--qtable", table, *magni)
    with open(table) as f:
        check("lane_damage_rad_s: " in f.read(), "the table lacks the lane's damage")
    out = run("train", "--config", "best", "--seed", "3", "--episodes", "1", "--eval-every", "0",
              "--eval-untrained", "--route", "rounded-square", "--qtable", table, *magni).stdout
    first = next(line for line in out.splitlines() if line.startswith("episode    1 evaluate "))
    check(" pass " in first and "lane kept" not in first,
          f"the line's table on the rounded square's first lap:\n{out}")
    bad = run("train", "--route", "nowhere", expect=1).stderr
    check("--route" in bad and "line, square, rounded-square, figure-eight" in bad,
          f"a bad --route does not list the names:\n{bad}")
    with open(path("route.csv"), "w") as f:
        f.write("x,y\n0,0\n4,zero\n")
    bad = run("train", "--route", path("route.csv"), expect=1).stderr
    check("route.csv:3" in bad, f"a bad route file does not name its line:\n{bad}")
    bad = run("train", "--route", "rounded-square", "--shuttle", expect=1).stderr
    check("--shuttle" in bad, f"--shuttle with --route:\n{bad}")
    # The first seed's PI lap, step by step: one lap of the route, its worst the JSON's max.
    pi_csv, pi_json = path("pi.csv"), path("pi.json")
    run("experiment", "--config", "best", "--seeds", "2", "--max-episodes", "1", "--route",
        "rounded-square", "--json-file", pi_json, "--pi-trajectory-csv", pi_csv)
    with open(pi_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    check(rows and all(r["mode"] == "pi" and r["episode"] == "0" for r in rows),
          "the PI CSV holds other rows than the PI's lap")
    check([int(r["step"]) for r in rows] == list(range(len(rows))), "the PI CSV skips steps")
    driven = sum(math.hypot(float(b["x"]) - float(a["x"]), float(b["y"]) - float(a["y"]))
                 for a, b in zip(rows, rows[1:]))
    lap = 12.0 + math.pi
    check(abs(driven - lap) < 0.1, f"the PI CSV drives {driven:.3f} m, not the lap's {lap:.3f}")
    pi_max = max(abs(float(r["cross_track"])) for r in rows)
    with open(pi_json) as f:
        j = json.load(f)
    check(pi_max <= j["pi_baseline"]["first_training_max_cross_track_m"]["max"] + 1e-9,
          f"the PI CSV's worst {pi_max} is past the JSON's")
    bad = run("experiment", "--seeds", "1", "--no-pi", "--pi-trajectory-csv", pi_csv,
              expect=1).stderr
    check("--pi-trajectory-csv" in bad and "--no-pi" in bad, f"--pi-trajectory-csv --no-pi:\n{bad}")


run_case(globals())
